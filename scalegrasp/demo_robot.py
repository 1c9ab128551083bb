"""The robot stages of ``scalegrasp demo``: replay every plan, render one grasp, compare.

Replays go through :func:`scalegrasp.batch.run_tasks` with the picklable :func:`replay_task`.
A result is stored in ``DIR/robot/results/<object>.json`` with a key over the plan, the time limit
and the robot/transfer sources, and reused by the next run when the key is unchanged.

The video (``DIR/robot/grasp.mp4``, H.264) is rendered *during* the sweep's run of
:data:`RENDER_OBJECT` (the first task, so it overlaps the other replays): rendering observes the
simulation and does not change it, so that run is the sweep's result for the object. Only when
that object does not succeed is another successful grasp replayed again with a video after the
sweep (same plan, deterministic). A few frames are kept (:mod:`scalegrasp.report_figures`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from scalegrasp.demo_transfer import object_id

MAX_SIM_S = 60.0
RENDER_OBJECT = ("circle", 2.4, "paper")
#: Video settings of the demo (:func:`robot.render.video_settings`): 20 frames per simulated
#: second is smooth enough for the slow grasp motions and a third cheaper than 30.
VIDEO = {"fps": 20.0, "width_px": 640, "height_px": 480}


def replay_task(task: dict[str, Any], /) -> dict[str, Any]:
    """Replay one plan (picklable task); with ``video`` also render it (falls back to no video
    when no OpenGL backend works: ``render`` then holds the reason)."""
    from robot.render import prepare_gl

    prepare_gl()  # before mujoco is imported in a fresh worker
    from robot.exceptions import RenderError
    from robot.render import video_settings
    from robot.replay import ReplayOptions, replay
    from transfer.plan import Plan

    plan = Plan.from_dict(task["plan"])
    options = ReplayOptions(max_sim_s=float(task["max_sim_s"]))
    if task.get("video"):
        try:
            with video_settings(**VIDEO, progress=True,
                                progress_position=int(task.get("bar_position", 0))):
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


def render_id() -> str:
    """The id of :data:`RENDER_OBJECT` (``circle-d2.4-paper``)."""
    return object_id(*RENDER_OBJECT)


def simulate_objects(lay: Any, objects: list[dict[str, Any]], plans: dict[str, dict[str, Any]],
                     workers: int, render: bool, info: dict[str, Any], row: dict[str, Any]
                     ) -> None:
    """Replay every plan (reusing stored results), render one grasp, write the robot tables."""
    import pandas as pd

    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp.report_figures import plot_success_map, success_summary
    from scalegrasp_common.io import write_csv, write_json

    src = _source_hash()
    results: dict[str, dict[str, Any]] = {}
    keys: dict[str, str] = {}
    tasks: list[dict[str, Any]] = []
    info["render"] = {"status": "skipped", "object": "",
                      "message": "rendering is off (--quick or --no-render)"}
    info["video_fps"] = VIDEO["fps"]
    want = render_id() if render and render_id() in plans else None
    stamp = lay.root / "robot" / "render.json"
    for obj in objects:
        plan = plans.get(obj["id"])
        if plan is None:
            continue
        keys[obj["id"]] = key = _cell_key(plan, MAX_SIM_S, src)
        cached = _load_cached(lay.results_dir / f"{obj['id']}.json", key)
        if cached is not None:
            video_ok = lay.video.is_file() and _load_cached(stamp, _video_key(key)) is not None
            if obj["id"] != want or not cached.get("success") or video_ok:
                results[obj["id"]] = dict(cached, reused=1)
                if obj["id"] == want and cached.get("success"):
                    info["render"] = {"status": "ok", "object": want, "message": "reused"}
                continue
        task = {"id": obj["id"], "plan": plan, "max_sim_s": MAX_SIM_S, "key": key}
        if obj["id"] == want:
            lay.video.parent.mkdir(parents=True, exist_ok=True)
            tasks.insert(0, task | {"video": str(lay.video), "bar_position": 1})
        else:
            tasks.append(task)
    out = run_tasks(replay_task, tasks, workers=workers, desc="simulate") if tasks else []
    for task, res in zip(tasks, out, strict=True):
        if isinstance(res, TaskError):
            results[task["id"]] = {"status": "error", "message": str(res), "reused": 0}
            continue
        results[task["id"]] = dict(res["result"], reused=0)
        write_json(lay.results_dir / f"{task['id']}.json", {"key": task["key"],
                                                            "result": res["result"]})
        if task.get("video"):
            _after_render(lay, task, res, stamp, info)
    frame = pd.DataFrame([_result_row(obj, plans.get(obj["id"]), results.get(obj["id"]))
                          for obj in objects])
    write_csv(lay.results_csv, frame)
    write_csv(lay.success_summary_csv, success_summary(frame))
    plot_success_map(frame, lay.success_png)
    n_ok = int(frame["success"].sum())
    n_reused = int(frame.get("reused", pd.Series(dtype=int)).fillna(0).sum())
    row["note"] = f"{n_ok}/{len(frame)} grasps succeeded; {n_reused} reused"
    print(f"simulate: {row['note']}; {int((frame['status'] == 'error').sum())} error(s)")
    if not render:
        return
    rendered = info["render"]
    if rendered["status"] == "ok" and results.get(want, {}).get("success"):
        _frames(lay, results[want], rendered)
    elif rendered["status"] != "unavailable":
        _render_again(lay, frame, plans, keys, results, info)


def _after_render(lay: Any, task: dict[str, Any], res: dict[str, Any], stamp: Path,
                  info: dict[str, Any]) -> None:
    from scalegrasp_common.io import write_json

    if res["render"] != "ok":
        lay.video.unlink(missing_ok=True)
        info["render"] = {"status": "unavailable", "object": task["id"],
                          "message": f"rendering is not available here: {res['render']}"}
        return
    write_json(stamp, {"key": _video_key(task["key"]), "result": res["result"]})
    info["render"] = {"status": "ok", "object": task["id"], "message": ""}


def _video_key(key: str) -> str:
    """The render stamp's key: the result's key and the video settings."""
    return f"{key}:{VIDEO['fps']:g}fps:{VIDEO['width_px']}x{VIDEO['height_px']}:h264"


def _result_row(obj: dict[str, Any], plan: dict[str, Any] | None, r: dict[str, Any] | None
                ) -> dict[str, Any]:
    """One row of ``robot/results.csv``. I_a, I_b and L_gap_mm are left empty unless the object
    ended between the fingers (:data:`scalegrasp.outcomes.HELD_OUTCOMES`): for a dropped object
    they measure the distance to where it lies."""
    from scalegrasp.outcomes import held

    base = {k: obj[k] for k in ("id", "shape", "surface", "mu", "d_obj", "h_object_mm")}
    if plan is None or r is None:
        return base | {"status": "error", "success": 0, "error": "no plan"}
    outcome = r.get("outcome", "")
    indices = {k: (r.get(k) if held(outcome) else None) for k in ("I_a", "I_b", "L_gap_mm")}
    return base | {
        "d_robot": round(plan["d_robot"], 4),
        "planned": plan["strategies"][0]["name"] if plan["strategies"] else "",
        "executed": r.get("strategy") or "", "attempts": len(r.get("attempts", [])),
        "success": int(bool(r.get("success"))), "outcome": outcome,
        "status": r.get("status", "error"), "lifted": int(bool(r.get("lifted"))),
        **indices, "sim_time_s": r.get("sim_time_s"),
        "wall_s": r.get("wall_s"), "reused": r.get("reused", 0),
        "error": r.get("message", "") if r.get("status") == "error" else "",
    }


def render_choice(frame: Any, /) -> str | None:
    """The object to render: :data:`RENDER_OBJECT` if it succeeded, else the first successful
    DAM grasp, else the first success, else None."""
    ok = frame[frame["success"] == 1]
    first = render_id()
    if first in set(ok["id"]):
        return first
    dam = ok[ok["executed"].astype(str).str.startswith("dam")]
    pick = dam if len(dam) else ok
    return str(pick["id"].iloc[0]) if len(pick) else None


def _render_again(lay: Any, frame: Any, plans: dict[str, Any], keys: dict[str, str],
                  results: dict[str, Any], info: dict[str, Any]) -> None:
    """Replay one successful grasp again with a video (same plan, deterministic) and keep
    frames at its phase starts (when :data:`RENDER_OBJECT` did not succeed in the sweep)."""
    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp_common.io import write_json

    oid = render_choice(frame)
    if oid is None:
        info["render"] = {"status": "skipped", "object": "", "message": "no grasp succeeded"}
        return
    stamp = lay.root / "robot" / "render.json"
    cached = _load_cached(stamp, _video_key(keys[oid]))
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
        write_json(stamp, {"key": _video_key(keys[oid]), "result": result})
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
    h.update((_source_hash() + str(_file_hash("scalegrasp.compare", "scalegrasp.retarget",
                                                   "scalegrasp.retarget_position")))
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
