"""Grasp-pattern accuracy, T_a, initial adjustment and kinematic accuracy on synthetic data.

Synthesizes a set with :func:`humanobs.synth.synthesize` (or reuses ``--data``), analyses every
trial from its video (``humanobs.pipeline.analyze_trial``: tracking -> kinematics -> events) and
also runs the event analysis on the exact truth kinematics, then prints per noise level:

* pattern accuracy (video and truth kinematics) and the confusion matrix (rows = truth);
* T_a error in frames on the DAM trials;
* initial-adjustment detection rate (true-positive rate and false-positive rate);
* joint-angle RMS [deg] and object-position RMS [mm] of the tracked kinematics against the truth.

Usage::

    python bench/pattern_accuracy.py --n-trials 40 --seed 0 [--out DIR] [--data DIR] [--truth-only]
        [--reuse] [--extra-dam N]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from humanobs.events import analyze_events
from humanobs.markerset import DEFAULT_MARKER_SET
from humanobs.patterns import PATTERNS

ANGLES = DEFAULT_MARKER_SET.angle_columns


def _truth(data: Path, trial_id: str) -> tuple[pd.DataFrame, dict]:
    d = data / "truth" / trial_id
    kin = pd.read_csv(d / "kinematics.csv")
    ev = json.loads((d / "events.json").read_text(encoding="utf-8"))
    return kin, ev


def _kin_errors(kin: pd.DataFrame, truth: pd.DataFrame) -> dict[str, float]:
    n = min(len(kin), len(truth))
    k, t = kin.iloc[:n], truth.iloc[:n]
    ang = np.concatenate([(k[c] - t[c]).to_numpy(float) for c in ANGLES])
    pos = np.hypot((k["pB_x_mm"] - t["pB_x_mm"]).to_numpy(float),
                   (k["pB_y_mm"] - t["pB_y_mm"]).to_numpy(float))
    return {
        "angle_rms_deg": float(np.sqrt(np.nanmean(ang**2))),
        "pos_rms_mm": float(np.sqrt(np.nanmean(pos**2))),
        "angle_nan_frac": float(np.mean(~np.isfinite(ang))),
    }


def evaluate(data: Path, out: Path, *, truth_only: bool, reuse: bool = False) -> pd.DataFrame:
    """One row per trial: truth, predictions from truth kinematics and (unless truth_only) video."""
    man = pd.read_csv(data / "manifest.csv")
    rows = []
    if not truth_only:
        from humanobs.manifest import TrialSpec, read_manifest
        from humanobs.pipeline import AnalyzeOptions, analyze_trial

        specs = {s.trial_id: s for s in read_manifest(data / "manifest.csv")
                 if isinstance(s, TrialSpec)}
    for _, r in man.iterrows():
        tid = str(r["trial_id"])
        kin_t, ev_t = _truth(data, tid)
        row = {
            "trial_id": tid, "noise_sigma": float(r["noise_sigma"]),
            "shape": r["object_shape"], "fps": 1.0 / float(np.median(np.diff(kin_t["time_s"]))),
            "true_pattern": ev_t["pattern"], "true_T_a_s": ev_t.get("T_a_s"),
            "true_ia": bool(ev_t["initial_adjustment"]),
        }
        res = analyze_events(kin_t, object_shape=r["object_shape"],
                             object_circumference_mm=float(r["object_circumference_mm"]))
        row.update(truthkin_pattern=res.pattern, truthkin_T_a_s=res.T_a_s,
                   truthkin_ia=res.initial_adjustment)
        stored = out / tid / "kinematics.csv"
        if not truth_only and reuse and stored.is_file():
            # re-run only the event analysis on the stored tracked kinematics
            kin_v = pd.read_csv(stored)
            ev = analyze_events(kin_v, object_shape=r["object_shape"],
                                object_circumference_mm=float(r["object_circumference_mm"]))
            row.update(status="ok", error=None, video_pattern=ev.pattern, video_T_a_s=ev.T_a_s,
                       video_ia=ev.initial_adjustment, **_kin_errors(kin_v, kin_t))
        elif not truth_only:
            got = analyze_trial(specs[tid], out, AnalyzeOptions())
            row.update(status=got["status"], error=got.get("error"), video_pattern=got["pattern"],
                       video_T_a_s=got["T_a_s"], video_ia=got["initial_adjustment"])
            if got["status"] == "ok":
                row.update(_kin_errors(pd.read_csv(stored), kin_t))
        rows.append(row)
        print(f"{tid}: truth {row['true_pattern']:<10} truth-kin {row['truthkin_pattern']:<10}"
              + ("" if truth_only else f" video {row.get('video_pattern')}"), file=sys.stderr)
    return pd.DataFrame(rows)


def report(df: pd.DataFrame, source: str) -> None:
    """Print accuracy, confusion, T_a errors and initial-adjustment rates for one source."""
    pred = f"{source}_pattern"
    if pred not in df:
        return
    print(f"\n=== source: {source} kinematics ===")
    for sigma, g in df.groupby("noise_sigma"):
        ok = g[pred] == g["true_pattern"]
        dam = g[(g["true_pattern"] == "dam") & g[f"{source}_T_a_s"].notna()]
        err = ((dam[f"{source}_T_a_s"] - dam["true_T_a_s"]) * dam["fps"]).abs()
        n_dam = int((g["true_pattern"] == "dam").sum())
        ia_t, ia_f = g[g["true_ia"]], g[~g["true_ia"]]
        tpr = ia_t[f"{source}_ia"].mean() if len(ia_t) else float("nan")
        fpr = ia_f[f"{source}_ia"].mean() if len(ia_f) else float("nan")
        line = (f"noise {sigma:g}: accuracy {ok.mean():.3f} ({int(ok.sum())}/{len(g)}); "
                f"T_a |err| frames: max {err.max() if len(err) else float('nan'):.2f}, "
                f"mean {err.mean() if len(err) else float('nan'):.2f}, within 1 frame "
                f"{int((err <= 1).sum())}/{n_dam}; IA TPR {tpr:.2f} ({len(ia_t)}), FPR {fpr:.2f}")
        if source == "video" and "angle_rms_deg" in g:
            line += (f"; joint angle RMS {g['angle_rms_deg'].mean():.2f} deg (worst "
                     f"{g['angle_rms_deg'].max():.2f}), object pos RMS {g['pos_rms_mm'].mean():.3f}"
                     f" mm (worst {g['pos_rms_mm'].max():.3f})")
        print(line)
    got = df[pred].fillna("error").replace("", "error")
    cols = [*PATTERNS, "error"]
    cm = pd.crosstab(pd.Categorical(df["true_pattern"], PATTERNS), pd.Categorical(got, cols),
                     rownames=["truth"], colnames=["predicted"], dropna=False)
    print("confusion matrix (all noise levels):")
    print(cm.to_string())
    wrong = df[got != df["true_pattern"]]
    if len(wrong):
        print("misclassified:", ", ".join(f"{t} ({a}->{b})" for t, a, b in
                                         zip(wrong["trial_id"], wrong["true_pattern"],
                                             got[wrong.index], strict=True)))


def synthesize_dam(out_dir: Path, n: int, *, seed: int) -> Path:
    """A set of ``n`` extra DAM trials (small cylinders, noise levels cycled) for T_a statistics."""
    from scalegrasp_common.io import write_csv
    from humanobs.synth import MANIFEST_COLUMNS, TrialParams, write_trial

    rng = np.random.default_rng([seed, 77])
    rows = []
    for k in range(n):
        params = TrialParams(
            pattern="dam", shape="circle", surface=str(rng.choice(["paper", "rubber"])),
            circumference_mm=float(rng.choice([52.5, 70.0])),
            hand_span_mm=float(rng.uniform(150.0, 199.0)), noise_sigma=float((0, 2, 4, 6)[k % 4]),
            codec=("MJPG", "mp4v")[(k // 4) % 2], duration_s=float(rng.uniform(3.2, 4.8)),
            seed=int(rng.integers(2**31)), occlusion=k % 3 == 1,
        )
        rows.append(write_trial(params, out_dir, f"dam_{k:03d}"))
    manifest = out_dir / "manifest.csv"
    write_csv(manifest, pd.DataFrame(rows, columns=list(MANIFEST_COLUMNS)))
    return manifest


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-trials", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--data", type=Path, help="existing synthetic set (skip synthesis)")
    ap.add_argument("--out", type=Path, help="working folder (default: a temporary one)")
    ap.add_argument("--truth-only", action="store_true", help="only the truth kinematics (fast)")
    ap.add_argument("--reuse", action="store_true",
                    help="reuse tracked kinematics already in --out (re-run only the events)")
    ap.add_argument("--extra-dam", type=int, default=0,
                    help="also synthesize and analyse this many extra DAM trials (T_a statistics)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        work = args.out or Path(tmp)
        data = args.data
        if data is None:
            from humanobs.synth import synthesize

            data = work / "synth"
            if not (args.reuse and (data / "manifest.csv").is_file()):
                synthesize(data, n_trials=args.n_trials, seed=args.seed,
                           noise_levels=(0, 2, 4, 6))
        df = evaluate(data, work / "analysis", truth_only=args.truth_only, reuse=args.reuse)
        report(df, "truthkin")
        report(df, "video")
        if args.extra_dam:
            dam_dir = work / "synth_dam"
            if not (args.reuse and (dam_dir / "manifest.csv").is_file()):
                synthesize_dam(dam_dir, args.extra_dam, seed=args.seed)
            dam = evaluate(dam_dir, work / "analysis_dam", truth_only=args.truth_only,
                           reuse=args.reuse)
            print("\n##### extra DAM trials #####")
            report(dam, "truthkin")
            report(dam, "video")
            df = pd.concat([df, dam], ignore_index=True)
        if args.out:
            df.to_csv(args.out / "pattern_accuracy.csv", index=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
