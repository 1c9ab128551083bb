"""Paths of the real marker files copied into tests/data/realdata (see its README for licences)."""

from __future__ import annotations

from pathlib import Path

REAL = Path(__file__).resolve().parents[1] / "data" / "realdata"
SHARED = Path("/work/shared/realdata")  # the full collection, when present (not in CI)

DLC_CSVS = sorted((REAL / "sleap").glob("*.csv")) + [
    REAL / "deeplabcut/CollectedData_Mackenzie.csv"
]
C3DS = [
    REAL / "pyomeca/markers_points.c3d",
    REAL / "kineticstoolkit/walkingOptiTrack.c3d",
    REAL / "kineticstoolkit/sample_static.c3d",
]
