"""``scalegrasp spcm-map``: k_theta x delta_theta_p lift maps of the SPCM (dissertation Fig. 4.7,
4.9,
4.12) for one or more friction angles and object diameters.

Defaults are the thesis' simulation model (Sec. 4.2.4): the thesis hand (``--hand`` takes another
preset or a hand TOML, as the other commands do), a cylinder of 0.04 kg,
``K_P = diag(100, 100, 100)`` N/mm. The k_theta axis is geometric (log-spaced) over
``--k-theta-range``, the delta_theta_p axis linear. The CSV has one row per grid cell with
``k_theta_Nm_per_rad, delta_theta_p_deg, sufficient, csm`` (0/1), plus ``alpha_deg, h_object_mm``
when several values are given (every combination of the two lists is computed); beside it
``<csv>.provenance.json`` records the versions that wrote it.

Prints one line, e.g. ``spcm-map: 1 map(s) of 100x100, hand thesis; sufficient cells 1063, CSM
cells 2156 -> lift.png, lift.csv``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from scalegrasp.cli import int_at_least
from scalegrasp.commands.model import add_hand_argument

NAME = "spcm-map"
HELP = "k_theta x delta_theta_p lift map of the SPCM (sufficient condition and CSM, Fig. 4.7/4.12)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--alpha-deg",
        type=float,
        nargs="+",
        default=[5.0],
        metavar="A",
        help="friction angle(s) alpha [deg]",
    )
    parser.add_argument(
        "--h-object-mm",
        type=float,
        nargs="+",
        default=[20.0],
        metavar="H",
        help="object diameter(s) H_object [mm]",
    )
    parser.add_argument("--mass-kg", type=float, default=0.04, help="object mass m_B [kg]")
    add_hand_argument(parser)
    kp = parser.add_mutually_exclusive_group()
    kp.add_argument(
        "--kp-N-per-mm",
        type=float,
        default=None,
        metavar="K",
        help="isotropic contact stiffness K_P = K I [N/mm] (default: 100)",
    )
    kp.add_argument(
        "--kp-matrix",
        type=Path,
        default=None,
        metavar="FILE",
        help="3x3 contact stiffness [N/mm] in a CSV or whitespace-separated text file",
    )
    parser.add_argument(
        "--k-theta-range",
        type=float,
        nargs=2,
        default=[0.2, 20.0],
        metavar=("LO", "HI"),
        help="k_theta range [N m/rad] (log axis)",
    )
    parser.add_argument(
        "--delta-theta-p-range",
        type=float,
        nargs=2,
        default=[0.0, 60.0],
        metavar=("LO", "HI"),
        help="delta_theta_p range [deg]",
    )
    parser.add_argument(
        "--grid", type=int_at_least(2), default=100, metavar="N",
        help="grid points per axis (>= 2)"
    )
    parser.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="MAP.png",
        help="output figure (.png, .pdf or .svg)",
    )
    parser.add_argument(
        "--csv",
        type=Path,
        default=None,
        metavar="MAP.csv",
        help="output table (default: --out with suffix .csv)",
    )


def read_kp_matrix(path: Path, /):
    """Read a 3x3 matrix from a CSV or whitespace-separated text file.

    Raises:
        ScalegraspError: the file is missing or does not hold a finite 3x3 matrix of numbers.
    """
    import numpy as np

    from scalegrasp.errors import ScalegraspError

    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ScalegraspError(
            f"--kp-matrix {path}: cannot read the file ({exc.strerror})"
        ) from None
    rows = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        fields = [f for f in line.replace(",", " ").replace(";", " ").split() if f]
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            raise ScalegraspError(
                f"--kp-matrix {path}: non-numeric entry in line {line!r}; expected 3 numbers a row"
            ) from None
    if len(rows) != 3 or any(len(r) != 3 for r in rows):
        raise ScalegraspError(
            f"--kp-matrix {path}: expected a 3x3 matrix (3 rows of 3 numbers), "
            f"got rows of lengths {[len(r) for r in rows]}"
        )
    kp = np.array(rows, dtype=float)
    if not np.all(np.isfinite(kp)):
        raise ScalegraspError(f"--kp-matrix {path}: entries must be finite")
    return kp


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from scalegrasp.errors import ScalegraspError
    from scalegrasp_common.io import write_csv, write_with
    from scalegrasp_common.provenance import write_sidecar
    from transfer.column import Circle, Column
    from transfer.exceptions import TransferError
    from transfer.liftmap import kp_matrix, lift_map
    from transfer.presets import hand_from_arg
    from transfer.spcm_plots import default_label, plot_lift_maps

    k_lo, k_hi = args.k_theta_range
    if not (0 < k_lo < k_hi):
        raise ScalegraspError(f"--k-theta-range needs 0 < LO < HI, got {k_lo} {k_hi}")
    d_lo, d_hi = args.delta_theta_p_range
    if not d_lo < d_hi:
        raise ScalegraspError(f"--delta-theta-p-range needs LO < HI, got {d_lo} {d_hi}")
    if args.kp_matrix is not None:
        kp_given = read_kp_matrix(args.kp_matrix)
    else:
        kp_given = args.kp_N_per_mm if args.kp_N_per_mm is not None else 100.0
    k_grid = np.geomspace(k_lo, k_hi, args.grid)
    d_grid = np.linspace(d_lo, d_hi, args.grid)
    hand = hand_from_arg(args.hand)
    maps, frames = [], []
    several = len(args.alpha_deg) > 1 or len(args.h_object_mm) > 1
    for h_mm in args.h_object_mm:
        for alpha in args.alpha_deg:
            column = Column(Circle(h_mm), alpha_deg=alpha, mass_kg=args.mass_kg)
            try:
                kp = kp_matrix(kp_given, column)
            except TransferError as exc:
                where = f"--kp-matrix {args.kp_matrix}" if args.kp_matrix else "--kp-N-per-mm"
                raise ScalegraspError(f"{where}: {exc}") from None
            lm = lift_map(hand, column, k_grid, d_grid, kp_N_per_mm=kp)
            maps.append(lm)
            frame = lm.to_frame()
            if several:
                frame.insert(0, "h_object_mm", h_mm)
                frame.insert(0, "alpha_deg", alpha)
            frames.append(frame)
    import pandas as pd

    table = pd.concat(frames, ignore_index=True)
    csv_path = args.csv if args.csv is not None else args.out.with_suffix(".csv")
    varying = [n for n, v in (("alpha", args.alpha_deg), ("h", args.h_object_mm)) if len(v) > 1]
    labels = [default_label(m, varying or ("alpha", "h")) for m in maps]
    if args.kp_matrix:
        kp_text = f"K_P from {args.kp_matrix}"
    else:
        kp_text = f"K_P = {kp_given:g} I N/mm"
    title = (
        f"SPCM lift map, m_B = {args.mass_kg:g} kg, {kp_text} "
        "(hatched: sufficient condition; thin: CSM)"
    )

    def draw(tmp: Path) -> None:
        import matplotlib.pyplot as plt

        fig = plot_lift_maps(maps, tmp, labels=labels, title=title)
        plt.close(fig)

    write_csv(csv_path, table)
    write_sidecar(csv_path, command="scalegrasp spcm-map")
    write_with(args.out, draw)
    n_suff = int(table["sufficient"].sum())
    n_csm = int(table["csm"].sum())
    print(
        f"spcm-map: {len(maps)} map(s) of {args.grid}x{args.grid}, hand {hand.name}; "
        f"sufficient cells {n_suff}, "
        f"CSM cells {n_csm} -> {args.out}, {csv_path}"
    )
    return 0
