"""Cells that flip between two runs of the same sweep (e.g. on two MuJoCo versions).

Compares two sweep CSVs of ``scalegrasp sweep objects|torque-map|spcm`` cell by cell and prints
the number of successes in each, the cells whose ``success`` differs (with both outcomes), how
many cells changed outcome class (e.g. ``fingertip`` -> ``dropped``, success unchanged), and
whether the two files are identical apart from the wall-clock column. Used for the table in
docs/robot-reproduction.md, "MuJoCo version sensitivity".

Usage: python bench/sweep_flips.py A.csv B.csv [--label-a 4.0.1 --label-b 4.2.0]
"""

from __future__ import annotations

import argparse
import sys

import pandas as pd

# Columns that identify a cell, per sweep kind (the first kind whose columns are all present).
KEYS: tuple[tuple[str, ...], ...] = (
    ("strategy", "shape", "surface", "d_obj"),
    ("tau1_norm", "tau2_norm"),
    ("k_theta_Nm_per_rad", "delta_theta_p_deg"),
)
VOLATILE = ("wall_s",)


def _read(path: str) -> pd.DataFrame:
    return pd.read_csv(path, comment="#")


def _success(series: pd.Series) -> pd.Series:
    return series.astype(str).str.lower().isin(("true", "1", "1.0"))


def compare(a: pd.DataFrame, b: pd.DataFrame) -> tuple[tuple[str, ...], pd.DataFrame]:
    """Merge two sweeps on their cell key.

    Returns:
        The key columns and one row per cell with ``success_a``, ``success_b``, ``outcome_a``,
        ``outcome_b``.

    Raises:
        ValueError: the files are not the same kind of sweep or do not have the same cells.
    """
    key = next((k for k in KEYS if all(c in a.columns and c in b.columns for c in k)), None)
    if key is None:
        raise ValueError(f"no common cell key among {KEYS}")
    m = a.merge(b, on=list(key), how="outer", suffixes=("_a", "_b"), indicator=True)
    if (m["_merge"] != "both").any():
        raise ValueError(f"the sweeps have different cells: {int((m['_merge'] != 'both').sum())}")
    m["success_a"], m["success_b"] = _success(m["success_a"]), _success(m["success_b"])
    return key, m


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--label-a", default="A")
    ap.add_argument("--label-b", default="B")
    args = ap.parse_args(argv)
    a, b = _read(args.a), _read(args.b)
    try:
        key, m = compare(a, b)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    keep = [c for c in a.columns if c not in VOLATILE]
    same = a[keep].reset_index(drop=True).equals(b[keep].reset_index(drop=True))
    flips = m[m["success_a"] != m["success_b"]]
    moved = int((m["outcome_a"] != m["outcome_b"]).sum())
    print(f"{args.label_a}: {int(m['success_a'].sum())}/{len(m)}  "
          f"{args.label_b}: {int(m['success_b'].sum())}/{len(m)}  "
          f"flips: {len(flips)}  outcome changed: {moved}  "
          f"identical (without {', '.join(VOLATILE)}): {same}")
    for _, r in flips.iterrows():
        cell = ", ".join(f"{k}={r[k]}" for k in key)
        print(f"  {cell}: {args.label_a} {r['outcome_a']} ({r['success_a']}) -> "
              f"{args.label_b} {r['outcome_b']} ({r['success_b']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
