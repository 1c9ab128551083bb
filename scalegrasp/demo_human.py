"""The human-observation stages of ``scalegrasp demo``: synthetic recordings and their figures.

* :func:`synthesize_stage`: ``--trials`` synthetic recordings with ground truth in ``DIR/data/``,
  reused when the seed, the count and the scalegrasp version are unchanged;
* :func:`human_figures`: the classification map, one trial's Fig. 3.2 panels and the accuracy of
  the analysis against the ground truth (:func:`scalegrasp.report_figures.accuracy_tables`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def pick_trial(rows: tuple[dict[str, Any], ...]) -> dict[str, Any] | None:
    """The first ok row whose pattern is ``dam``, else the first ok row, else None."""
    ok = [r for r in rows if r["status"] == "ok"]
    dam = [r for r in ok if r["pattern"] == "dam"]
    return (dam or ok or [None])[0]


def synthesize_stage(lay: Any, n_trials: int, seed: int, row: dict[str, Any]) -> Path:
    """The manifest of the synthetic set (made, or reused when its stamp matches).

    Rendered in this process: OpenCV and numpy already keep both cores busy, and two worker
    processes measured slower (46 s vs 29 s wall for 24 trials on 2 shared cores).
    """
    import json
    import sys

    from humanobs.synth import synthesize
    from scalegrasp import __version__
    from scalegrasp_common.io import write_json

    stamp = {"n_trials": n_trials, "seed": seed, "version": __version__}
    try:
        old = json.loads(lay.synth_stamp.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        old = None
    if old == stamp and lay.manifest.is_file():
        import pandas as pd

        videos = pd.read_csv(lay.manifest)["video"]
        if all((lay.data / v).is_file() for v in videos):
            row["status"], row["note"] = "reused", "same seed and trial count"
            return lay.manifest
    from tqdm import tqdm

    with tqdm(total=n_trials, desc="synth", unit="trial", file=sys.stderr) as bar:
        manifest = Path(synthesize(lay.data, n_trials=n_trials, seed=seed,
                                   progress=lambda done, total: bar.update(done - bar.n)))
    write_json(lay.synth_stamp, stamp)
    return manifest


def human_figures(lay: Any, rows: tuple[dict[str, Any], ...], info: dict[str, Any]) -> None:
    """Map, trial panels and accuracy tables; ``info`` gets the chosen trial."""
    import pandas as pd

    from humanobs.plots import plot_trial
    from scalegrasp.commands.map import make_map
    from scalegrasp.report_figures import accuracy_tables
    from scalegrasp_common.io import write_csv

    print(make_map(lay.trials_csv, lay.map_png, lay.map_csv).line())
    chosen = pick_trial(rows)
    if chosen is not None:
        plot_trial(lay.analysis / chosen["trial_id"], lay.trial_png)
        info.update(trial_id=chosen["trial_id"], trial_pattern=chosen["pattern"])
    per, confusion, summary = accuracy_tables(pd.read_csv(lay.trials_csv), lay.truth)
    write_csv(lay.accuracy_csv, per)
    write_csv(lay.confusion_csv, confusion)
    write_csv(lay.accuracy_summary_csv, summary)
    s = summary.iloc[0]
    info["accuracy"] = {"pattern_accuracy": float(s["pattern_accuracy"]),
                        "n_ok": int(s["n_ok"])}
    print(f"accuracy: pattern {s['pattern_accuracy']:.0%} of {int(s['n_ok'])} ok trials; T_a "
          f"mean abs error {s['T_a_mae_s']:.3f} s over {int(s['T_a_detected'])} of "
          f"{int(s['n_dam_true'])} DAM trials")
