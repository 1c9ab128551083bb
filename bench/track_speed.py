"""Benchmark: marker tracking speed and memory against decoding, on synthetic recordings.

On the same content, prints decode-only frames/s, analyze frames/s (``humanobs.pipeline.
analyze_trial``: tracking + kinematics + events + outputs; ``track_markers`` on ``iter_frames`` when
the pipeline is not there), track-only frames/s (frames decoded beforehand, in memory) and the
ratios, for a short video and a 10x longer one (same motion, slowed down; the long one amortises
the per-trial fixed costs), plus the peak resident memory of decode-only and analyze runs in fresh
subprocesses (``/proc/self/status`` VmHWM, else ``resource.getrusage``), so a memory that grows
with the video's length shows.

Usage::

    python bench/track_speed.py [--duration 4] [--scale 10] [--out DIR]

Targets (issue 2): analyze >= 0.6 x decode-only frames/s on 640x480; peak memory flat in video
length. On a machine shared with other work, both rates drop; the ratio is what counts.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from statistics import median

_CHILD = r"""
import resource, sys, time
from pathlib import Path
mode, root, trial = sys.argv[1], Path(sys.argv[2]), sys.argv[3]
from humanobs.video import iter_frames, probe_video
video = next((root / "videos").glob(trial + ".*"))
t0 = time.perf_counter()
if mode == "decode":
    n = sum(1 for _ in iter_frames(video))
else:
    from humanobs.manifest import read_manifest
    from humanobs.pipeline import AnalyzeOptions, analyze_trial
    spec = [s for s in read_manifest(root / (trial + ".csv")) if s.trial_id == trial][0]
    row = analyze_trial(spec, root / "analysis", AnalyzeOptions())
    assert row["status"] == "ok", row["error"]
    n = probe_video(video).n_frames
dt = time.perf_counter() - t0
# getrusage's ru_maxrss survives exec (Linux keeps the parent's high-water mark across
# fork + exec), so prefer this process's own VmHWM when /proc has it.
peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
try:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            peak_kib = int(line.split()[1])
except OSError:
    pass
print(n, dt, peak_kib)
"""


def _make_trial(root: Path, trial: str, duration_s: float, time_scale: float) -> None:
    import pandas as pd

    from humanobs.synth import TrialParams, write_trial

    params = TrialParams(pattern="dam", shape="circle", surface="rubber", circumference_mm=40.0,
                         hand_span_mm=180.0, noise_sigma=4.0, codec="MJPG", seed=3,
                         duration_s=duration_s, time_scale=time_scale)
    row = write_trial(params, root, trial)
    pd.DataFrame([row]).to_csv(root / f"{trial}.csv", index=False)


def _decode_fps(video: Path) -> tuple[int, float]:
    from humanobs.video import iter_frames

    t0 = time.perf_counter()
    n = sum(1 for _ in iter_frames(video))
    return n, n / (time.perf_counter() - t0)


def _analyze_fps(root: Path, trial: str) -> tuple[float, str]:
    try:
        from humanobs.manifest import read_manifest
        from humanobs.pipeline import AnalyzeOptions, analyze_trial
    except ImportError:
        analyze_trial = None
    video = next((root / "videos").glob(trial + ".*"))
    from humanobs.video import probe_video

    n = probe_video(video).n_frames
    t0 = time.perf_counter()
    if analyze_trial is not None:
        spec = [s for s in read_manifest(root / f"{trial}.csv") if s.trial_id == trial][0]
        row = analyze_trial(spec, root / "analysis", AnalyzeOptions())
        if row["status"] != "ok":
            raise SystemExit(f"analyze failed: {row['error']}")
        how = "analyze_trial"
    else:
        _track(root, trial, video)
        how = "track_markers(iter_frames)"
    return n / (time.perf_counter() - t0), how


def _track(root: Path, trial: str, video: Path, frames=None) -> None:
    from humanobs import DEFAULT_MARKER_SET
    from humanobs.markers import read_markers_init, track_markers
    from humanobs.video import iter_frames, probe_video

    info = probe_video(video)
    init = read_markers_init(root / "init" / f"{trial}.csv", DEFAULT_MARKER_SET)
    track_markers(iter_frames(video) if frames is None else frames, init, fps=info.fps,
                  width_px=info.width_px, height_px=info.height_px)


def _track_only_fps(root: Path, trial: str) -> float:
    from humanobs.video import iter_frames

    video = next((root / "videos").glob(trial + ".*"))
    frames = list(iter_frames(video))
    t0 = time.perf_counter()
    _track(root, trial, video, frames)
    return len(frames) / (time.perf_counter() - t0)


def _child(mode: str, root: Path, trial: str) -> tuple[int, float, int]:
    out = subprocess.run([sys.executable, "-c", _CHILD, mode, str(root), trial],
                         capture_output=True, text=True, check=True)
    n, dt, rss = out.stdout.split()
    return int(n), float(dt), int(rss)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0, help="motion length [s]")
    parser.add_argument("--scale", type=float, default=10.0, help="length factor of the long one")
    parser.add_argument("--out", type=Path, default=None, help="keep the videos here")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved measurement rounds")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = args.out or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        trials = {"short": 1.0, "long": args.scale}
        for trial, scale in trials.items():
            if not (root / f"{trial}.csv").exists():
                _make_trial(root, trial, args.duration, scale)
        for trial in trials:
            video = next((root / "videos").glob(f"{trial}.*"))
            _decode_fps(video)  # warm-up (imports, file cache)
            _analyze_fps(root, trial)
            # Interleaved rounds: each ratio compares a decode and an analyze run made one after
            # the other, so a load change on the machine hits both; the median is reported.
            decode, analyze, ratio = [], [], []
            for _ in range(args.rounds):
                n, d = _decode_fps(video)
                a, how = _analyze_fps(root, trial)
                decode.append(d)
                analyze.append(a)
                ratio.append(a / d)
            track = _track_only_fps(root, trial) if trial == "short" else float("nan")
            print(f"{trial} video: {n} frames 640x480 MJPG, 10 markers "
                  f"(median of {args.rounds} interleaved rounds)")
            print(f"  decode-only                   {median(decode):8.0f} frames/s")
            print(f"  analyze ({how})       {median(analyze):8.0f} frames/s   analyze/decode = "
                  f"{median(ratio):.2f} (rounds {min(ratio):.2f}-{max(ratio):.2f}; "
                  "target >= 0.6)")
            if trial == "short":
                print(f"  track-only (frames in memory) {track:8.0f} frames/s   "
                      f"track/decode = {track / median(decode):.2f}")
        print("peak memory (peak RSS of a fresh process):")
        for trial in trials:
            nd, _, rss_d = _child("decode", root, trial)
            _, dt, rss_a = _child("analyze", root, trial)
            print(f"  {trial:5s} {nd:6d} frames: decode-only {rss_d / 1024:7.1f} MiB   "
                  f"analyze {rss_a / 1024:7.1f} MiB   ({nd / dt:.0f} frames/s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
