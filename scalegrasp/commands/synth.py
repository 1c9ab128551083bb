"""``scalegrasp synth OUTDIR``: render synthetic recordings with ground truth."""

from __future__ import annotations

import argparse

NAME = "synth"
HELP = "render synthetic grasp recordings (videos, manifest, ground truth) into OUTDIR"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("outdir", metavar="OUTDIR", help="output folder (created)")
    parser.add_argument("--trials", type=int, default=40, metavar="N",
                        help="number of trials (>= 10 covers every pattern)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="random seed; the same seed gives identical files")
    parser.add_argument("--noise", type=float, nargs="+", default=[0.0, 2.0, 4.0, 6.0],
                        metavar="SIGMA",
                        help="pixel-noise sigmas cycled over the trials")


def run(args: argparse.Namespace) -> int:
    import sys

    from tqdm import tqdm

    from humanobs.synth import synthesize

    with tqdm(total=args.trials, unit="trial", file=sys.stderr, desc="synth") as bar:
        def progress(done: int, total: int) -> None:
            bar.update(done - bar.n)

        manifest = synthesize(args.outdir, n_trials=args.trials, seed=args.seed,
                              noise_levels=tuple(args.noise), progress=progress)
    print(manifest)
    return 0
