"""The ``scalegrasp demo`` report: ``DIR/index.html`` built from the artefacts the demo wrote.

:class:`Layout` fixes where every artefact lives under ``DIR`` (the demo writes there, the report
reads there). :func:`build_report` writes a self-contained page (relative links only): a
headline (what was grasped, strategy transfer vs the baselines, the versions that produced it), a
legend of I_a, I_b, L_gap and the outcome labels, then one section per stage of the path: human
observation, transfer, robot, comparison, run info. Every figure is followed by the table behind
it (and a link to its CSV); tables longer than :data:`COLLAPSE_ROWS` rows are collapsed in a
``<details>`` element. I_a, I_b and L_gap are shown as "— (outcome)" where the object did not end
between the fingers (:mod:`scalegrasp.outcomes`). A section whose artefacts are missing says so
instead of failing. The demo's own figures and tables are in :mod:`scalegrasp.report_figures`.
"""

from __future__ import annotations

import html
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from scalegrasp.outcomes import (
    INDEX_LEGEND,
    OUTCOME_MEANING,
    STATUS_MEANING,
    index_text,
)
from scalegrasp_common.io import write_text

#: Tables with more rows than this are collapsed (``<details>``).
COLLAPSE_ROWS = 12
#: Columns that hold the envelope indices (shown as "—" when the object is not held).
INDEX_COLUMNS: tuple[str, ...] = ("I_a", "I_b", "L_gap_mm")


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
    ".headline{background:#eef6ee;border-left:4px solid #3a3;padding:0.6em 1em}"
    ".headline li{margin:0.2em 0}dl.legend dt{font-weight:600;margin-top:0.4em}"
    "dl.legend dd{margin-left:1.5em}details{margin:0.4em 0}summary{cursor:pointer}"
    "video{max-width:100%;border:1px solid #ddd}"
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
        """Add the table (from ``frame`` or the CSV at ``path``) with a link to its CSV; collapsed
        when it has more than :data:`COLLAPSE_ROWS` rows. Returns the frame, or None if missing."""
        df = read_csv_or_none(path) if frame is None else frame
        if df is None:
            self.missing(f"{what} ({self.layout.rel(path)} was not produced)")
            return None
        shown = display_frame(df.head(max_rows))
        more = f" (first {max_rows} of {len(df)} rows)" if len(df) > max_rows else ""
        body = shown.to_html(index=False, na_rep="", float_format=_float, border=0,
                             escape=True)
        link = self.link(path) if Path(path).is_file() else ""
        if len(df) > COLLAPSE_ROWS:
            self.add(f"<details><summary>{_esc(what)}: {len(df)} rows{more} (click to show)"
                     f"</summary>", f'<div class="csv">CSV: {link}</div>',
                     f'<div class="scroll">{body}</div></details>')
        else:
            self.add(f'<div class="csv">{_esc(what)}{more}: {link}</div>',
                     f'<div class="scroll">{body}</div>')
        return df

    def html(self) -> str:
        return "\n".join(self.parts)


def display_frame(df: pd.DataFrame, /) -> pd.DataFrame:
    """``df`` as shown: with an ``outcome`` column, I_a / I_b / L_gap_mm become "— (outcome)"
    where the object did not end between the fingers, and are kept (as text) where it did."""
    cols = [c for c in INDEX_COLUMNS if c in df.columns]
    if "outcome" not in df.columns or not cols:
        return df
    out = df.copy()
    for c in cols:
        out[c] = [index_text(v, o, fmt=".4g") for v, o in zip(df[c], df["outcome"], strict=True)]
    return out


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
    page.add("<p>" + _esc(
        f"{len(trials)} synthetic recordings (side view, round markers on the index finger, "
        f"thumb and the object's end face; {trials.get('subject', pd.Series()).nunique()} "
        f"subjects) were analysed by the video pipeline: {n_ok} ok, "
        f"{len(trials) - n_ok} with an error. Per-trial outputs: ")
        + f"{page.link(lay.trials_csv)} and one folder per trial beside it.</p>")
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
                "(the thesis' boundaries).", what="guide-line map")
    page.table(lay.guideline_csv, what="regions of the map (with the derived strategy's "
               "boundaries when it moved one)")
    page.add("<h3>SPCM lift map (Fig. 4.7)</h3>")
    spcm = info.get("spcm") or {}
    if spcm:
        page.p(f"k_theta x delta_theta_p lift map of the SPCM for a cylinder of "
               f"H = {spcm.get('h_object_mm', float('nan')):g} mm, m_B = "
               f"{spcm.get('mass_kg', float('nan')):g} kg on paper and on rubber: the region "
               "where the SPCM lifts the object by the sufficient condition (eq. 4.5-4.17) and "
               "by the contact stiffness model (eq. 4.18-4.36), as the figure's legend marks "
               "them; the marks are the parameters the plans chose for this cylinder"
               + (" (" + "; ".join(
                   f"{m['label']}: k_theta = {m['k_theta_Nm_per_rad']:.3g} N m/rad, "
                   f"delta_theta_p = {m['delta_theta_p_deg']:g} deg"
                   for m in spcm.get("marks", [])) + ")" if spcm.get("marks") else "")
               + ".")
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
    page.table(lay.results_csv, what="every simulated grasp (I_a, I_b, L_gap_mm: see the "
               "legend; empty in the CSV where the object is not held)")
    page.add("<h3>Frames of one simulated grasp</h3>")
    render = info.get("render") or {}
    if render.get("status") != "ok":
        page.missing(f"rendered frames ({render.get('message') or 'rendering was not run'})")
        return
    page.p(f"Object {render.get('object')} (a successful grasp of the table above, recorded "
           f"by the side camera while it was simulated; H.264 video, "
           f"{info.get('video_fps', 20):g} frames per simulated second): frames at the start "
           f"of each phase.")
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


def _truthy(v: Any) -> bool:
    if isinstance(v, str):
        return v.strip().lower() in ("1", "true", "yes")
    try:
        return bool(v) and not (isinstance(v, float) and math.isnan(v))
    except (TypeError, ValueError):
        return False


def method_counts(runs: pd.DataFrame, /) -> pd.DataFrame | None:
    """Successes per method of ``compare/comparison.csv`` (whatever else its columns are).

    Success is the ``success`` column, else ``outcome == "enveloped"``. Returns columns method,
    n, n_success and one count column per outcome label (``outcome_label`` if the CSV has it,
    else ``outcome``); None without a ``method`` column.
    """
    if "method" not in runs.columns or runs.empty:
        return None
    if "success" in runs.columns:
        ok = runs["success"].map(_truthy)
    elif "outcome" in runs.columns:
        ok = runs["outcome"].astype(str).eq("enveloped")
    else:
        return None
    table = pd.DataFrame({"method": runs["method"].astype(str), "ok": ok.astype(int)})
    out = table.groupby("method", sort=False)["ok"].agg(n="size", n_success="sum").reset_index()
    label = next((c for c in ("outcome_label", "outcome") if c in runs.columns), None)
    if label is not None:
        counts = pd.crosstab(runs["method"].astype(str),
                             runs[label].fillna("").astype(str).replace("", "(none)"))
        out = out.merge(counts.reset_index().rename(columns={"row_0": "method"}), on="method",
                        how="left")
    return out


def _compare(page: _Page, lay: Layout, info: dict[str, Any]) -> None:
    page.add("<h2>4. Strategy transfer vs the baselines</h2>")
    cmp_info = info.get("compare") or {}
    if cmp_info.get("status") != "ok":
        page.missing(f"the comparison ({cmp_info.get('message') or 'not run'})")
        return
    page.p("Each analysed trial's object is grasped by every method of scalegrasp.compare: the "
           "baselines replay the human's observed motion on the robot (master-slave: joint "
           "copy or retargeting of the fingertip positions); strategy transfer follows the "
           "plan made from the derived strategy. Outcome labels as in the legend above.")
    page.figure(lay.comparison_png, "Success per method (scalegrasp.compare).",
                what="comparison figure")
    runs = read_csv_or_none(lay.comparison_csv)
    counts = method_counts(runs) if runs is not None else None
    if counts is not None:
        page.table(lay.comparison_csv, what="successes and outcomes per method", frame=counts)
    page.table(lay.comparison_summary_csv, what="summary")
    if runs is not None and "why" in runs.columns:
        page.p("The 'why' column of every run says why it ended as it did.")
    page.table(lay.comparison_csv, what="every comparison run", max_rows=200)
    shown = {lay.comparison_csv.name, lay.comparison_summary_csv.name}
    for extra in sorted(Path(lay.compare_dir).glob("*.csv")):
        if extra.name not in shown:
            page.table(extra, what=extra.stem.replace("_", " "))


def _versions(info: dict[str, Any]) -> dict[str, Any]:
    prov = info.get("provenance") or {}
    return dict(prov.get("versions") or info.get("versions") or {})


def _run_info(page: _Page, lay: Layout, info: dict[str, Any]) -> None:
    page.add("<h2>5. Run info</h2>")
    keys = ("command", "seed", "trials", "quick", "workers", "total_wall_s", "total_cpu_s",
            "started")
    rows = "".join(f"<tr><th>{_esc(k)}</th><td>{_esc(_fmt(info.get(k)))}</td></tr>"
                   for k in keys if k in info)
    page.add(f"<table>{rows}</table>")
    stages = info.get("stages") or []
    if stages:
        frame = pd.DataFrame(stages)
        page.table(lay.run_json, what="wall and CPU time per stage [s] (CPU: this process and "
                   "its finished worker processes)", frame=frame)
    versions = _versions(info)
    if versions:
        page.add("<h3>Versions that produced this report</h3>", "<table>" + "".join(
            f"<tr><th>{_esc(k)}</th><td>{_esc(v)}</td></tr>" for k, v in versions.items())
            + "</table>")


def headline_items(lay: Layout, info: dict[str, Any], /) -> list[str]:
    """The headline's bullet points (plain text): what was grasped, transfer vs baselines,
    versions."""
    items: list[str] = []
    results = read_csv_or_none(lay.results_csv)
    if results is not None and len(results) and "success" in results.columns:
        ok = results["success"].map(_truthy)
        per = [f"{shape} {int(ok[results['shape'] == shape].sum())}/"
               f"{int((results['shape'] == shape).sum())}"
               for shape in dict.fromkeys(results["shape"])]
        fails = results.loc[~ok, "outcome"].fillna("error").astype(str).replace("", "error")
        why = ", ".join(f"{n} {label}" for label, n in fails.value_counts().items())
        items.append(
            f"Strategy transfer grasped {int(ok.sum())} of {len(results)} simulated objects "
            f"(per shape: {', '.join(per)}; sizes d_obj "
            f"{', '.join(f'{d:g}' for d in sorted(set(results['d_obj'])))}, paper and rubber)"
            + (f"; the failures: {why}." if why else "."))
    else:
        items.append("No simulated grasp results (see section 3).")
    render = info.get("render") or {}
    if render.get("status") == "ok":
        items.append(f"Video of one grasp ({render.get('object')}): {lay.rel(lay.video)}.")
    runs = read_csv_or_none(lay.comparison_csv)
    counts = method_counts(runs) if runs is not None else None
    if counts is not None:
        parts = [f"{m} {int(s)}/{int(n)}" for m, n, s in
                 zip(counts["method"], counts["n"], counts["n_success"], strict=True)]
        items.append("On the objects of the analysed human trials: " + ", ".join(parts)
                     + " grasps succeeded (section 4 says why each fails).")
    elif (info.get("compare") or {}).get("status") != "ok":
        items.append("The comparison with the baselines did not run (section 4).")
    acc = info.get("accuracy") or {}
    if acc:
        items.append(f"The video analysis found the true grasp pattern in "
                     f"{acc.get('pattern_accuracy', float('nan')):.0%} of "
                     f"{acc.get('n_ok')} analysed synthetic trials.")
    v = _versions(info)
    if v:
        items.append("Produced by scalegrasp {} with MuJoCo {}, numpy {}, OpenCV {} (Python {})."
                     .format(*(v.get(k) or "?" for k in ("scalegrasp", "mujoco", "numpy",
                                                          "opencv", "python"))))
    return items


def _headline(page: _Page, lay: Layout, info: dict[str, Any]) -> None:
    page.add('<div class="headline"><ul>'
             + "".join(f"<li>{_esc(t)}</li>" for t in headline_items(lay, info))
             + "</ul></div>")
    render = info.get("render") or {}
    if render.get("status") == "ok" and lay.video.is_file():
        rel = _esc(lay.rel(lay.video))
        page.add(f'<p><video controls muted preload="metadata" width="640" src="{rel}">'
                 f'</video><br><a href="{rel}">grasp.mp4</a> (H.264)</p>')


def _legend(page: _Page) -> None:
    page.add("<h2>How to read the results</h2>",
             "<p>Success = the enveloping-grasp condition (eq. 2.1: I_a &le; I_ae, "
             "I_b &le; I_be, L_gap &lt; H_object) holds and the object is held after the "
             "table is lowered.</p>", '<dl class="legend">')
    for name, text in INDEX_LEGEND.items():
        page.add(f"<dt>{_esc(name)}</dt><dd>{_esc(text)}</dd>")
    page.add("<dt>outcome labels</dt><dd><ul>" + "".join(
        f"<li><b>{_esc(k)}</b>: {_esc(v)}</li>" for k, v in OUTCOME_MEANING.items())
        + "</ul>I_a, I_b and L_gap describe a hand around the object, so they are shown as "
        "&ldquo;&mdash; (outcome)&rdquo; when the object is not between the fingers "
        "(dropped, on_table): there they measure the distance to where it lies.</dd>")
    page.add("<dt>status</dt><dd><ul>" + "".join(
        f"<li><b>{_esc(k)}</b>: {_esc(v)}</li>" for k, v in STATUS_MEANING.items())
        + "</ul></dd></dl>")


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
        "Every figure links to its full-size image (a PDF with the same name is beside each "
        "PNG) and is followed by the table behind it; long tables are collapsed.</p>",
    )
    _headline(page, layout, info)
    _legend(page)
    _human(page, layout, info)
    _transfer(page, layout, info)
    _robot(page, layout, info)
    _compare(page, layout, info)
    _run_info(page, layout, info)
    page.add("</body></html>", "")
    write_text(layout.index, page.html())
    return layout.index
