"""Shape x size x surface sweeps (Fig. 5.1 / 5.5) on a tiny grid."""

import pytest

from robot.exceptions import InvalidCommand
from robot.sweeps.objects import SURFACE_MU, objects_sweep, plot_objects


def test_dam_grasps_a_circle_but_not_a_triangle_and_the_ggs_fixes_the_rectangle(tmp_path):
    calls = []

    def serial(fn, tasks):
        calls.append(len(tasks))
        return [fn(t) for t in tasks]

    dam = objects_sweep("dam", shapes=("circle", "triangle"), d_obj=(3.2,),
                        surfaces=("paper",), map_fn=serial)
    assert calls == [2]
    assert list(dam.columns[:4]) == ["strategy", "shape", "surface", "mu"]
    by = dam.set_index("shape")
    assert by.loc["circle", "success"] and not by.loc["triangle", "success"]
    assert by.loc["circle", "d_obj"] == 3.2 and by.loc["circle", "h_object_mm"] == 32.0
    assert by.loc["circle", "mu"] == pytest.approx(SURFACE_MU["paper"])
    ggs = objects_sweep("ggs", shapes=("rectangle",), d_obj=(3.2,), surfaces=("paper",))
    assert ggs.loc[0, "chosen"] == "dam_rotating" and bool(ggs.loc[0, "success"])
    png = plot_objects(dam, tmp_path / "fig.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_arguments():
    with pytest.raises(InvalidCommand, match="sweep strategy"):
        objects_sweep("sliding")
    with pytest.raises(InvalidCommand, match="surface"):
        objects_sweep("dam", surfaces=("glass",))
    with pytest.raises(InvalidCommand, match="shape"):
        objects_sweep("dam", shapes=("blob",))
