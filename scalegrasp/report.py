"""The ``scalegrasp demo`` report: ``DIR/index.html`` built from the artefacts the demo wrote.

:class:`Layout` fixes where every artefact lives under ``DIR`` (the demo writes there, the report
reads there). :func:`build_report` writes a self-contained page (relative links only) with one
section per stage of the path: human observation, transfer, robot, comparison, run info. Every
figure is followed by the table behind it (and a link to its CSV); a section whose artefacts are
missing says so instead of failing. The demo's own figures and tables are in
:mod:`scalegrasp.report_figures`.
"""

from __future__ import annotations

import html
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from scalegrasp_common.io import write_text


@dataclass(frozen=True)
class Layout:
    """The demo's output folder and the fixed place of every artefact in it."""

    root: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "root", Path(self.root))

    def __getattr__(self, name: str) -> Path:
        try:
            rel = _PATHS[name]
        except KeyError:
            raise AttributeError(name) from None
        return self.root / rel

    def rel(self, path: Path, /) -> str:
        """``path`` relative to the root, as a URL path (for links in index.html)."""
        return Path(path).relative_to(self.root).as_posix()


_PATHS: dict[str, str] = {
    "data": "data",
    "manifest": "data/manifest.csv",
    "truth": "data/truth",
    "synth_stamp": "data/demo_synth.json",
    "analysis": "analysis",
    "trials_csv": "analysis/trials.csv",
    "map_png": "human/map.png",
    "map_csv": "human/map.csv",
    "trial_png": "human/trial.png",
    "accuracy_csv": "human/accuracy_trials.csv",
    "confusion_csv": "human/confusion.csv",
    "accuracy_summary_csv": "human/accuracy_summary.csv",
    "strategy_json": "transfer/strategy.json",
    "strategy_csv": "transfer/strategy_changes.csv",
    "guideline_png": "transfer/guideline_map.png",
    "guideline_csv": "transfer/guideline_regions.csv",
    "spcm_png": "transfer/spcm_map.png",
    "spcm_csv": "transfer/spcm_map.csv",
    "spcm_summary_csv": "transfer/spcm_summary.csv",
    "plans_dir": "transfer/plans",
    "plans_csv": "transfer/plans.csv",
    "results_dir": "robot/results",
    "results_csv": "robot/results.csv",
    "success_png": "robot/success_map.png",
    "success_summary_csv": "robot/success_summary.csv",
    "video": "robot/grasp.mp4",
    "frames_dir": "robot/frames",
    "frames_csv": "robot/frames.csv",
    "frames_png": "robot/frames.png",
    "compare_dir": "compare",
    "comparison_csv": "compare/comparison.csv",
    "comparison_summary_csv": "compare/summary.csv",
    "comparison_png": "compare/comparison.png",
    "run_json": "run.json",
    "index": "index.html",
}

_STYLE = (
    "body{font-family:system-ui,sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;"
    "line-height:1.45;color:#222}h1{margin-bottom:0.2em}h2{border-bottom:2px solid #ddd;"
    "padding-bottom:0.2em;margin-top:2em}h3{margin-top:1.4em}"
    "img{max-width:100%;border:1px solid #ddd;margin:0.4em 0}"
    "table{border-collapse:collapse;font-size:0.82em;margin:0.4em 0}"
    "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#f3f3f3}"
    ".scroll{max-height:26em;overflow:auto;display:inline-block;max-width:100%}"
    ".missing{background:#fff6e0;border-left:4px solid #f0b000;padding:0.5em 1em}"
    ".csv{font-size:0.85em}figure{margin:0.8em 0}figcaption{font-size:0.9em;color:#444}"
    "pre{background:#f7f7f7;padding:0.6em;overflow:auto;font-size:0.8em}"
    ".frames img{width:24%;min-width:220px}"
)


def _esc(text: Any) -> str:
    return html.escape(str(text))


def read_csv_or_none(path: Path, /) -> pd.DataFrame | None:
    """The CSV at ``path``, or None when it is missing or unreadable."""
    try:
        return pd.read_csv(path)
    except (OSError, ValueError):
        return None


class _Page:
    """Accumulates the HTML of the report (links relative to ``layout.root``)."""

    def __init__(self, layout: Layout) -> None:
        self.layout = layout
        self.parts: list[str] = []

    def add(self, *parts: str) -> None:
        self.parts.extend(parts)

    def p(self, text: str) -> None:
        self.add(f"<p>{_esc(text)}</p>")

    def missing(self, text: str) -> None:
        self.add(f'<p class="missing">Not available: {_esc(text)}</p>')

    def link(self, path: Path, text: str | None = None) -> str:
        rel = _esc(self.layout.rel(path))
        return f'<a href="{rel}">{_esc(text or self.layout.rel(path))}</a>'

    def figure(self, path: Path, caption: str, *, what: str) -> bool:
        if not Path(path).is_file():
            self.missing(f"{what} ({self.layout.rel(path)} was not produced)")
            return False
        rel = _esc(self.layout.rel(path))
        self.add(f'<figure><a href="{rel}"><img src="{rel}" alt="{_esc(what)}"></a>'
                 f"<figcaption>{_esc(caption)}</figcaption></figure>")
        return True

    def table(self, path: Path, *, what: str, max_rows: int = 60,
              frame: pd.DataFrame | None = None) -> pd.DataFrame | None:
        df = read_csv_or_none(path) if frame is None else frame
        if df is None:
            self.missing(f"{what} ({self.layout.rel(path)} was not produced)")
            return None
        shown = df.head(max_rows)
        more = f" (first {max_rows} of {len(df)} rows)" if len(df) > max_rows else ""
        body = shown.to_html(index=False, na_rep="", float_format=_float, border=0,
                             escape=True)
        link = self.link(path) if Path(path).is_file() else ""
        self.add(f'<div class="csv">{_esc(what)}{more}: {link}</div>',
                 f'<div class="scroll">{body}</div>')
        return df

    def html(self) -> str:
        return "\n".join(self.parts)


def _float(v: float) -> str:
    if not math.isfinite(v):
        return ""
    return f"{v:.4g}"


def _human(page: _Page, lay: Layout, info: dict[str, Any]) -> None:
    page.add("<h2>1. Human observation</h2>")
    trials = read_csv_or_none(lay.trials_csv)
    if trials is None:
        page.missing("the analysis did not run")
        return
    n_ok = int((trials["status"] == "ok").sum())
    page.p(f"{len(trials)} synthetic recordings (side view, round markers on the index finger, "
           f"thumb and the object's end face; {trials.get('subject', pd.Series()).nunique()} "
           f"subjects) were analysed by the video pipeline: {n_ok} ok, "
           f"{len(trials) - n_ok} with an error. Per-trial outputs: "
           f"{page.link(lay.trials_csv)} and one folder per trial beside it.")
    page.add("<h3>Grasp-pattern classification map (Fig. 2.3)</h3>")
    page.figure(lay.map_png, "Number of subjects per grasp pattern for each object (bars at the "
                "object's mean d_h = circumference / hand span).", what="classification map")
    page.table(lay.map_csv, what="counts behind the map")
    chosen = info.get("trial_id")
    page.add("<h3>One trial (Fig. 3.2 panels)</h3>")
    if chosen:
        page.p(f"Trial {chosen} (detected pattern {info.get('trial_pattern')}): joint angles, "
               f"tip angles and the object's pose over time; T_a is marked where detected.")
    page.figure(lay.trial_png, "Fig. 3.2-style panels of one analysed trial.", what="trial panels")
    page.add("<h3>Accuracy of the analysis against the synthetic ground truth</h3>")
    page.p("The recordings are synthetic, so the true grasp pattern and the true onset time T_a "
           "of the sudden rise (DAM trials) are known for every trial.")
    page.table(lay.accuracy_summary_csv, what="summary")
    page.table(lay.confusion_csv, what="pattern confusion (rows: true, columns: detected)")
    page.table(lay.accuracy_csv, what="per trial", max_rows=40)


def _strategy(page: _Page, lay: Layout) -> None:
    page.add("<h3>Strategy derived from the observation</h3>")
    if not lay.strategy_json.is_file():
        page.missing("no derived strategy (scalegrasp.derive is not installed or failed; see "
                     "Run info): the plans use the thesis defaults")
        return
    try:
        data = json.loads(lay.strategy_json.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        page.missing(f"{lay.rel(lay.strategy_json)} is unreadable ({exc})")
        return
    page.p("The robot plans below are made with this strategy (transfer.observed."
           "ObservedStrategy): each field is either read from the human data ('observed') or "
           f"kept at the thesis default. File: {lay.rel(lay.strategy_json)}.")
    page.add(f"<p>{page.link(lay.strategy_json)}</p>")
    page.table(lay.strategy_csv, what="fields, thesis defaults and derived values")
    notes = data.get("notes") or []
    if notes:
        page.add("<ul>" + "".join(f"<li>{_esc(n)}</li>" for n in notes) + "</ul>")
    evidence = data.get("evidence")
    if evidence:
        page.add("<details><summary>evidence (counts and statistics)</summary><pre>"
                 + _esc(json.dumps(evidence, indent=2)) + "</pre></details>")


def _transfer(page: _Page, lay: Layout, info: dict[str, Any]) -> None:
    page.add("<h2>2. Transfer to the robot hand</h2>")
    _strategy(page, lay)
    page.add("<h3>Guide-line map (Fig. 2.11)</h3>")
    page.figure(lay.guideline_png, "Strategy groups of the thesis hand over d_robot = L_o / L_r "
                "(derived strategy applied when available).", what="guide-line map")
    page.table(lay.guideline_csv, what="regions of the map")
    page.add("<h3>SPCM lift map (Fig. 4.7)</h3>")
    spcm = info.get("spcm") or {}
    if spcm:
        page.p(f"k_theta x delta_theta_p lift map of the SPCM for a cylinder of "
               f"H = {spcm.get('h_object_mm', float('nan')):g} mm, m_B = "
               f"{spcm.get('mass_kg', float('nan')):g} kg on paper and on rubber (hatched: "
               "sufficient condition, outline: contact stiffness model); stars mark the "
               "parameters the plans chose for these objects.")
    page.figure(lay.spcm_png, "SPCM lift map.", what="SPCM lift map")
    page.table(lay.spcm_summary_csv, what="summary per map")
    if lay.spcm_csv.is_file():
        page.add(f'<div class="csv">every cell: {page.link(lay.spcm_csv)}</div>')
    page.add("<h3>Plans for the robot objects</h3>")
    page.p("One plan per object (four cross-sections, several sizes d_obj = H_object / D_tip, "
           "paper and rubber): guide-line group, strategy sequence (GGS choice first, then the "
           "flow-diagram fallbacks), SPCM parameters. Plan files: "
           f"{lay.rel(lay.plans_dir)}/.")
    page.table(lay.plans_csv, what="plans")


def _robot(page: _Page, lay: Layout, info: dict[str, Any]) -> None:
    page.add("<h2>3. Robot: simulated grasps</h2>")
    page.p("Each plan is replayed on the MuJoCo model of the thesis hand: the GGS choice first, "
           "then the strategy flow diagram on the sensors when it fails; success = enveloping "
           "grasp held after the table is lowered (eq. 2.1-2.4).")
    page.figure(lay.success_png, "Simulated success over shape x size x surface (Fig. 5.5 "
                "style; O = success, X = failure; label = strategy that ran last).",
                what="success map")
    page.table(lay.success_summary_csv, what="success rate per shape and surface")
    page.table(lay.results_csv, what="every simulated grasp")
    page.add("<h3>Frames of one simulated grasp</h3>")
    render = info.get("render") or {}
    if render.get("status") != "ok":
        page.missing(f"rendered frames ({render.get('message') or 'rendering was not run'})")
        return
    page.p(f"Object {render.get('object')} (a successful grasp of the table above, replayed "
           f"with the side camera recording): frames at the start of each phase.")
    if render.get("message") and render.get("message") != "reused":
        page.add(f'<p class="missing">Note: {_esc(render["message"])}</p>')
    page.add(f"<p>{page.link(lay.video, 'grasp.mp4')}</p>")
    frames = read_csv_or_none(lay.frames_csv)
    if frames is not None and "file" in frames.columns:
        imgs = "".join(
            f'<img src="{_esc(lay.rel(lay.root / f))}" alt="{_esc(label)}" title="{_esc(label)}">'
            for f, label in zip(frames["file"], frames["label"], strict=True))
        page.add(f'<div class="frames">{imgs}</div>')
    page.figure(lay.frames_png, "Contact sheet of the frames above.", what="frames")
    page.table(lay.frames_csv, what="frames")


def _compare(page: _Page, lay: Layout, info: dict[str, Any]) -> None:
    page.add("<h2>4. Master-slave vs strategy transfer</h2>")
    cmp_info = info.get("compare") or {}
    if cmp_info.get("status") != "ok":
        page.missing(f"the comparison ({cmp_info.get('message') or 'not run'})")
        return
    page.p("Master-slave: the robot replays the human's observed motion pattern on each object; "
           "strategy transfer: the robot follows the plan made from the derived strategy.")
    page.figure(lay.comparison_png, "Success of master-slave vs strategy transfer.",
                what="comparison figure")
    page.table(lay.comparison_summary_csv, what="summary")
    page.table(lay.comparison_csv, what="every comparison run")


def _run_info(page: _Page, lay: Layout, info: dict[str, Any]) -> None:
    page.add("<h2>5. Run info</h2>")
    keys = ("command", "seed", "trials", "quick", "workers", "total_wall_s", "started")
    rows = "".join(f"<tr><th>{_esc(k)}</th><td>{_esc(_fmt(info.get(k)))}</td></tr>"
                   for k in keys if k in info)
    page.add(f"<table>{rows}</table>")
    stages = info.get("stages") or []
    if stages:
        frame = pd.DataFrame(stages)
        page.table(lay.run_json, what="wall time per stage [s]", frame=frame)
    versions = info.get("versions") or {}
    if versions:
        page.add("<h3>Versions</h3>", "<table>" + "".join(
            f"<tr><th>{_esc(k)}</th><td>{_esc(v)}</td></tr>" for k, v in versions.items())
            + "</table>")


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.1f}" if math.isfinite(v) else ""
    return "" if v is None else str(v)


def build_report(layout: Layout, info: dict[str, Any], /) -> Path:
    """Write ``layout.index`` (atomically) from the artefacts under ``layout.root``.

    Args:
        layout: The demo's folder.
        info: Run information (``run.json``): seed, trials, stages (name, status, wall_s, note),
            versions, the chosen trial, SPCM/render/compare status.

    Returns:
        The path of index.html.
    """
    page = _Page(layout)
    total = info.get("total_wall_s")
    page.add(
        "<!doctype html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        "<title>scalegrasp demo report</title>", f"<style>{_STYLE}</style>", "</head><body>",
        "<h1>scalegrasp: from observed human grasps to a robot grasp strategy</h1>",
        f"<p>Demo run on synthetic recordings (seed {_esc(info.get('seed'))}, "
        f"{_esc(info.get('trials'))} trials{', quick mode' if info.get('quick') else ''}"
        + (f", {total:.0f} s wall" if isinstance(total, (int, float)) else "") + "). "
        "Sections: 1 human observation, 2 transfer, 3 robot, 4 comparison, 5 run info. "
        "Every figure links to its full-size image and is followed by the table behind it.</p>",
    )
    _human(page, layout, info)
    _transfer(page, layout, info)
    _robot(page, layout, info)
    _compare(page, layout, info)
    _run_info(page, layout, info)
    page.add("</body></html>", "")
    write_text(layout.index, page.html())
    return layout.index
