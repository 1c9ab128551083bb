"""A small hand-made trial (markers.csv + kinematics.csv frames) for the exporter tests."""

from __future__ import annotations

import numpy as np
import pandas as pd

NAMES = ("wrist", "tip", "obj")
FPS = 50.0
N_FRAMES = 6
HIDDEN = {(2, "tip"), (3, "tip"), (5, "obj")}
"""(frame, marker) pairs with visible = 0."""


def px(frame: int, j: int) -> tuple[float, float]:
    """Image position [px] of marker j at a frame (arbitrary, distinct, non-integer)."""
    return 100.5 + 10.25 * j + 1.125 * frame, 200.75 - 7.5 * j + 0.3125 * frame


def mm(frame: int, j: int) -> tuple[float, float]:
    """Table-frame position [mm] of marker j (independent of px: the writer must take these)."""
    return 40.123456 + 3.5 * j - 0.25 * frame, 12.654321 + 2.0 * j + 0.75 * frame


def angle_b(frame: int) -> float:
    """theta_B_deg at a frame; NaN at frame 4."""
    return float("nan") if frame == 4 else -170.0 + 11.5 * frame


def markers_frame(*, likelihood: bool = False) -> pd.DataFrame:
    rows = []
    for f in range(N_FRAMES):
        for j, m in enumerate(NAMES):
            vis = (f, m) not in HIDDEN
            x, y = px(f, j) if vis else (np.nan, np.nan)
            row = {"frame": f, "time_s": f / FPS, "marker": m, "x_px": x, "y_px": y,
                   "visible": int(vis)}
            if likelihood:
                row["likelihood"] = (0.9 - 0.1 * j) if vis else 0.05
            rows.append(row)
    return pd.DataFrame(rows)


def kinematics_frame() -> pd.DataFrame:
    rows = []
    for f in range(N_FRAMES):
        row = {"frame": f, "time_s": f / FPS, "theta_1": 5.0 + f, "theta_B_deg": angle_b(f),
               "pB_x_mm": 1.0, "pB_y_mm": 2.0, "interpolated": 0, "n_interpolated": 0}
        for j, m in enumerate(NAMES):
            row[f"{m}_x_mm"], row[f"{m}_y_mm"] = mm(f, j)  # finite even where hidden (gap fill)
        rows.append(row)
    return pd.DataFrame(rows)
