"""``scalegrasp demo [--out DIR]``: the human-observation path end to end on synthetic recordings.

1. synthesise ``--trials`` recordings with ground truth (``DIR/data/``);
2. analyse them (``DIR/analysis/trials.csv`` and one folder per trial; unchanged trials are reused
   when the demo is run again);
3. draw the grasp-pattern classification map (``DIR/map.png``, ``DIR/map.csv``);
4. draw the Fig. 3.2-style panels of one trial, a DAM trial if there is one (``DIR/trial.png``);
5. write ``DIR/index.html`` linking all of it.
"""

from __future__ import annotations

import argparse
import html
import os
import sys
from pathlib import Path
from typing import Any

NAME = "demo"
HELP = "synthesise recordings, analyse them, draw the classification map and one trial's panels"

_TABLE_COLUMNS = ("trial_id", "status", "pattern", "true_pattern", "d_h", "T_a_s",
                  "initial_adjustment", "object_shape", "surface", "subject", "error")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("scalegrasp-demo"), metavar="DIR",
                        help="output folder (default ./scalegrasp-demo)")
    parser.add_argument("--trials", type=int, default=24, metavar="N",
                        help="number of synthetic trials (default 24)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="random seed of the synthetic set (default 0)")
    parser.add_argument("--workers", type=int, default=2, metavar="W",
                        help="worker processes for the analysis (default 2)")


def _step(i: int, n: int, text: str) -> None:
    print(f"[{i}/{n}] {text}", file=sys.stderr, flush=True)


def pick_trial(rows: tuple[dict[str, Any], ...]) -> dict[str, Any] | None:
    """The first ok row whose pattern is ``dam``, else the first ok row, else None."""
    ok = [r for r in rows if r["status"] == "ok"]
    dam = [r for r in ok if r["pattern"] == "dam"]
    return (dam or ok or [None])[0]


def _fmt(v: Any) -> str:
    if v is None or (isinstance(v, float) and v != v):
        return ""
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def index_html(out: Path, *, manifest: Path, trials_csv: Path, map_png: Path | None,
               map_csv: Path | None, trial_png: Path | None, rows: tuple[dict[str, Any], ...],
               summary: str) -> str:
    """A simple page linking the demo's figures and tables (paths relative to ``out``)."""

    def rel(p: Path) -> str:
        return html.escape(Path(os.path.relpath(p.absolute(), out.absolute())).as_posix())

    parts = [
        "<!doctype html>", '<html lang="en"><head><meta charset="utf-8">',
        "<title>scalegrasp demo</title>",
        "<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
        "img{max-width:100%;border:1px solid #ddd}table{border-collapse:collapse;font-size:0.85em}"
        "td,th{border:1px solid #ccc;padding:2px 6px}tr.error{background:#fee}</style>",
        "</head><body>", "<h1>scalegrasp demo: human grasp observation</h1>",
        f"<p>{html.escape(summary)}</p>", "<ul>",
        f'<li>synthetic recordings: <a href="{rel(manifest)}">{rel(manifest)}</a></li>',
        f'<li>per-trial results: <a href="{rel(trials_csv)}">{rel(trials_csv)}</a> '
        f"(one folder per trial beside it)</li>",
    ]
    if map_csv is not None:
        parts.append(f'<li>pattern counts: <a href="{rel(map_csv)}">{rel(map_csv)}</a></li>')
    parts.append("</ul>")
    if map_png is not None:
        parts += ["<h2>Grasp pattern classification map (Fig. 2.3)</h2>",
                  f'<a href="{rel(map_png)}"><img src="{rel(map_png)}" alt="map"></a>']
    if trial_png is not None:
        parts += ["<h2>One trial (Fig. 3.2 panels)</h2>",
                  f'<a href="{rel(trial_png)}"><img src="{rel(trial_png)}" alt="trial"></a>']
    cols = [c for c in _TABLE_COLUMNS if any(c in r for r in rows)]
    parts += ["<h2>Trials</h2>", "<table><tr>"
              + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>"]
    for r in rows:
        cls = ' class="error"' if r["status"] != "ok" else ""
        parts.append(f"<tr{cls}>" + "".join(f"<td>{html.escape(_fmt(r.get(c)))}</td>"
                                            for c in cols) + "</tr>")
    parts += ["</table>", "</body></html>", ""]
    return "\n".join(parts)


def run(args: argparse.Namespace) -> int:
    from humanobs.io import write_text
    from humanobs.pipeline import AnalyzeOptions
    from humanobs.plots import plot_trial
    from humanobs.synth import synthesize
    from scalegrasp.commands.analyze import analyze_manifest, report_errors
    from scalegrasp.commands.map import make_map
    from scalegrasp.errors import ScalegraspError

    if args.trials < 1:
        raise ScalegraspError(f"--trials must be >= 1, got {args.trials}")
    if args.workers < 1:
        raise ScalegraspError(f"--workers must be >= 1, got {args.workers}")
    out: Path = args.out
    if out.exists() and not out.is_dir():
        raise ScalegraspError(f"--out {out}: exists and is not a folder")
    n = 4
    _step(1, n, f"synthesising {args.trials} recordings (seed {args.seed}) in {out / 'data'}")
    from tqdm import tqdm

    with tqdm(total=args.trials, desc="synth", unit="trial", file=sys.stderr) as bar:
        manifest = Path(synthesize(out / "data", n_trials=args.trials, seed=args.seed,
                                   progress=lambda done, total: bar.update(done - bar.n)))
    _step(2, n, f"analysing them with {args.workers} worker(s) into {out / 'analysis'}")
    summary = analyze_manifest(manifest, out / "analysis", AnalyzeOptions(),
                               workers=args.workers, resume=True)
    report_errors(summary.rows)
    print(summary.line())
    map_png = map_csv = trial_png = None
    if summary.n_ok:
        _step(3, n, "drawing the grasp-pattern classification map")
        m = make_map(summary.trials_csv, out / "map.png", out / "map.csv")
        map_png, map_csv = m.figure, m.counts_csv
        print(m.line())
        chosen = pick_trial(summary.rows)
        assert chosen is not None
        _step(4, n, f"drawing the panels of trial {chosen['trial_id']} "
                    f"(pattern {chosen['pattern']})")
        trial_png = out / "trial.png"
        plot_trial(out / "analysis" / chosen["trial_id"], trial_png)
        print(f"plot-trial: {chosen['trial_id']} -> {trial_png}")
    else:
        _step(3, n, "no trial was analysed without error: no map or trial figure")
    agree = [r for r in summary.rows if r["status"] == "ok" and r.get("true_pattern")]
    text = summary.line()
    if agree:
        hits = sum(r["pattern"] == r["true_pattern"] for r in agree)
        text += f"; pattern equals the synthetic ground truth in {hits}/{len(agree)} ok trials"
    index = out / "index.html"
    write_text(index, index_html(out, manifest=manifest, trials_csv=summary.trials_csv,
                                 map_png=map_png, map_csv=map_csv, trial_png=trial_png,
                                 rows=summary.rows, summary=text))
    print(f"demo: done; open {index} (figures and tables in {out})")
    return 0
