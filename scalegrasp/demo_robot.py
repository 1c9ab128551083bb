"""The robot stages of ``scalegrasp demo``: replay every plan, render one grasp, compare.

Replays go through :func:`scalegrasp.batch.run_tasks` with the picklable :func:`replay_task`.
A result is stored in ``DIR/robot/results/<object>.json`` with a key over the plan, the time limit
and the robot/transfer sources, and reused by the next run when the key is unchanged. The rendered
grasp is replayed once more with a video (after the sweep, so that only a grasp known to succeed
is rendered) and a few frames are kept (:mod:`scalegrasp.report_figures`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

MAX_SIM_S = 60.0
RENDER_OBJECT = ("circle", 2.4, "paper")


def replay_task(task: dict[str, Any], /) -> dict[str, Any]:
    """Replay one plan (picklable task); with ``video`` also render it (falls back to no video
    when no OpenGL backend works: ``render`` then holds the reason)."""
    from robot.render import prepare_gl

    prepare_gl()  # before mujoco is imported in a fresh worker
    from robot.exceptions import RenderError
    from robot.replay import ReplayOptions, replay
    from transfer.plan import Plan

    plan = Plan.from_dict(task["plan"])
    options = ReplayOptions(max_sim_s=float(task["max_sim_s"]))
    if task.get("video"):
        try:
            return {"result": replay(plan, options=options, video_path=task["video"]),
                    "render": "ok"}
        except RenderError as exc:
            return {"result": replay(plan, options=options), "render": str(exc)}
    return {"result": replay(plan, options=options), "render": None}


def _source_hash() -> str:
    """Hash of the robot and transfer sources (a change invalidates stored simulation results)."""
    import hashlib

    import robot
    import transfer

    h = hashlib.sha256()
    for pkg in (robot, transfer):
        root = Path(pkg.__file__).parent
        for f in sorted(root.rglob("*.py")):
            h.update(f.relative_to(root).as_posix().encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _cell_key(plan: dict[str, Any], max_sim_s: float, src: str) -> str:
    import hashlib
    import json

    text = json.dumps({"plan": plan, "max_sim_s": max_sim_s, "src": src}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _load_cached(path: Path, key: str) -> dict[str, Any] | None:
    import json

    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data.get("result") if data.get("key") == key else None


def simulate_objects(lay: Any, objects: list[dict[str, Any]], plans: dict[str, dict[str, Any]],
              workers: int, render: bool, info: dict[str, Any], row: dict[str, Any]) -> None:
    import pandas as pd

    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp_common.io import write_csv, write_json
    from scalegrasp.report_figures import plot_success_map, success_summary

    src = _source_hash()
    results: dict[str, dict[str, Any]] = {}
    keys: dict[str, str] = {}
    tasks: list[dict[str, Any]] = []
    for obj in objects:
        plan = plans.get(obj["id"])
        if plan is None:
            continue
        keys[obj["id"]] = key = _cell_key(plan, MAX_SIM_S, src)
        cached = _load_cached(lay.results_dir / f"{obj['id']}.json", key)
        if cached is not None:
            results[obj["id"]] = dict(cached, reused=1)
        else:
            tasks.append({"id": obj["id"], "plan": plan, "max_sim_s": MAX_SIM_S, "key": key})
    out = run_tasks(replay_task, tasks, workers=workers, desc="simulate") if tasks else []
    for task, res in zip(tasks, out, strict=True):
        if isinstance(res, TaskError):
            results[task["id"]] = {"status": "error", "message": str(res), "reused": 0}
            continue
        results[task["id"]] = dict(res["result"], reused=0)
        write_json(lay.results_dir / f"{task['id']}.json", {"key": task["key"],
                                                            "result": res["result"]})
    rows = []
    for obj in objects:
        r = results.get(obj["id"])
        plan = plans.get(obj["id"])
        base = {k: obj[k] for k in ("id", "shape", "surface", "mu", "d_obj", "h_object_mm")}
        if plan is None or r is None:
            rows.append(base | {"status": "error", "success": 0, "error": "no plan"})
            continue
        rows.append(base | {
            "d_robot": round(plan["d_robot"], 4),
            "planned": plan["strategies"][0]["name"] if plan["strategies"] else "",
            "executed": r.get("strategy") or "", "attempts": len(r.get("attempts", [])),
            "success": int(bool(r.get("success"))), "outcome": r.get("outcome", ""),
            "status": r.get("status", "error"), "lifted": int(bool(r.get("lifted"))),
            "I_a": r.get("I_a"), "I_b": r.get("I_b"), "sim_time_s": r.get("sim_time_s"),
            "wall_s": r.get("wall_s"), "reused": r.get("reused", 0),
            "error": r.get("message", "") if r.get("status") == "error" else "",
        })
    frame = pd.DataFrame(rows)
    write_csv(lay.results_csv, frame)
    write_csv(lay.success_summary_csv, success_summary(frame))
    plot_success_map(frame, lay.success_png)
    n_ok = int(frame["success"].sum())
    n_reused = int(frame.get("reused", pd.Series(dtype=int)).fillna(0).sum())
    row["note"] = f"{n_ok}/{len(frame)} grasps succeeded; {n_reused} reused"
    print(f"simulate: {row['note']}; {int((frame['status'] == 'error').sum())} error(s)")
    info["render"] = {"status": "skipped", "object": "",
                      "message": "rendering is off (--quick or --no-render)"}
    if render:
        _render(lay, frame, plans, keys, results, info)


def render_choice(frame: Any, /) -> str | None:
    """The object to render: :data:`RENDER_OBJECT` if it succeeded, else the first successful
    DAM grasp, else the first success, else None."""
    ok = frame[frame["success"] == 1]
    first = "{}-d{:g}-{}".format(*RENDER_OBJECT)
    if first in set(ok["id"]):
        return first
    dam = ok[ok["executed"].astype(str).str.startswith("dam")]
    pick = dam if len(dam) else ok
    return str(pick["id"].iloc[0]) if len(pick) else None


def _render(lay: Any, frame: Any, plans: dict[str, Any], keys: dict[str, str],
            results: dict[str, Any], info: dict[str, Any]) -> None:
    """Replay one successful grasp again with a video (same plan, deterministic) and keep
    frames at its phase starts."""
    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp_common.io import write_json

    oid = render_choice(frame)
    if oid is None:
        info["render"] = {"status": "skipped", "object": "", "message": "no grasp succeeded"}
        return
    stamp = lay.root / "robot" / "render.json"
    cached = _load_cached(stamp, keys[oid])
    if cached is not None and lay.video.is_file():
        result = cached
        info["render"] = {"status": "ok", "object": oid, "message": "reused"}
    else:
        lay.video.parent.mkdir(parents=True, exist_ok=True)
        task = {"id": oid, "plan": plans[oid], "max_sim_s": MAX_SIM_S, "key": keys[oid],
                "video": str(lay.video)}
        (res,) = run_tasks(replay_task, [task], workers=1, desc="render")
        if isinstance(res, TaskError) or res["render"] != "ok":
            why = str(res) if isinstance(res, TaskError) else res["render"]
            info["render"] = {"status": "unavailable", "object": oid,
                              "message": f"rendering is not available here: {why}"}
            return
        result = res["result"]
        write_json(stamp, {"key": keys[oid], "result": result})
        info["render"] = {"status": "ok", "object": oid, "message": ""}
    sweep = results.get(oid) or {}
    if (bool(result.get("success")), result.get("strategy")) != (
            bool(sweep.get("success")), sweep.get("strategy")):
        info["render"]["message"] = (
            f"the rendered run ended differently from the sweep's run of the same plan "
            f"({result.get('strategy')}, success {bool(result.get('success'))} vs "
            f"{sweep.get('strategy')}, success {bool(sweep.get('success'))})")
    _frames(lay, result, info["render"])


def _frames(lay: Any, result: dict[str, Any], render_info: dict[str, Any]) -> None:
    from scalegrasp_common.io import write_csv
    from scalegrasp.report_figures import extract_frames, frame_times, plot_frames

    marks = frame_times(result.get("phases", []), float(result.get("sim_time_s", 0.0)))
    frames = extract_frames(lay.video, marks, lay.frames_dir, root=lay.root)
    write_csv(lay.frames_csv, frames)
    ok = "success" if result.get("success") else "failure"
    plot_frames(frames, lay.root, lay.frames_png,
                title=f"{render_info['object']}: {result.get('strategy')} ({ok})")


def compare_stage(lay: Any, workers: int, info: dict[str, Any], row: dict[str, Any]) -> None:
    import importlib.util

    if importlib.util.find_spec("scalegrasp.compare") is None:
        info["compare"] = {"status": "skipped", "message": "scalegrasp.compare is not installed"}
        row["status"], row["note"] = "skipped", info["compare"]["message"]
        return
    import hashlib

    from scalegrasp.compare import compare
    from scalegrasp_common.io import write_json

    info["compare"] = {"status": "error", "message": "the comparison failed (see run info)"}
    h = hashlib.sha256(lay.trials_csv.read_bytes())
    h.update((_source_hash() + str(_file_hash("scalegrasp.compare", "scalegrasp.retarget")))
             .encode())
    key = h.hexdigest()[:20]
    stamp = lay.compare_dir / "demo_stamp.json"
    outputs = (lay.comparison_csv, lay.comparison_summary_csv, lay.comparison_png)
    if _load_cached(stamp, key) is not None and all(p.is_file() for p in outputs):
        import pandas as pd

        n = len(pd.read_csv(lay.comparison_csv))
        row["status"], row["note"] = "reused", f"{n} runs (unchanged inputs)"
        info["compare"] = {"status": "ok", "message": "", "runs": n}
        return
    res = compare(lay.analysis, lay.compare_dir, workers=workers, max_trials_per_class=1,
                  progress=True)
    write_json(stamp, {"key": key, "result": {"runs": len(res.comparison)}})
    info["compare"] = {"status": "ok", "message": "", "runs": len(res.comparison)}
    row["note"] = f"{len(res.comparison)} runs"


def _file_hash(*modules: str) -> str:
    import hashlib
    import importlib.util

    h = hashlib.sha256()
    for name in modules:
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.origin:
            h.update(Path(spec.origin).read_bytes())
    return h.hexdigest()[:16]
