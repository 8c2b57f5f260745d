"""``lgts report``: the paper's tables and figures from a sweep's run directories.

Reads ``sweep.json``, ``run.json``, ``result.json``, ``curves.csv`` and ``stats.json``
(:mod:`lgts.experiments.aggregate`); never imports torch or stable-baselines3.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

#: File suffixes of the formats.
SUFFIX = {"md": "md", "csv": "csv", "latex": "tex"}


def register(sub: Any) -> None:
    """Add the ``report`` sub-command."""
    p = sub.add_parser(
        "report",
        help="tables and figures of the runs under a folder (a sweep's output)",
        description=(
            "For every setting of the runs under DIR: approach, interactions, success and "
            "spec success (mean ± SD over the trials), and the graph edit distance of "
            "the LLM graphs to the oracle graph; with -o, PNG figures of success against "
            "interactions per approach (and against the sweep's axis, when it has one). "
            "With --edges, instead: one table per run of where its interactions went, "
            "edge by edge (status, interactions, teacher steps, episodes, successes, "
            "last and best training success, where it was learned)."
        ),
        epilog="Exit status: 0 done, 2 bad input (no runs under DIR, too).",
    )
    p.add_argument("dir", metavar="DIR", help="a sweep's output folder, or any folder of runs")
    p.add_argument("-o", "--output", metavar="OUT", default=None,
                   help="write OUT/report.{md,csv,tex} and the figures OUT/*.png "
                        "(default: print the table only)")
    p.add_argument("--edges", action="store_true",
                   help="the per-edge table of every run instead of the paper's table "
                        "(with -o: OUT/edges.{md,csv,tex}, no figures); DIR may be one run's "
                        "folder")
    p.add_argument("--format", choices=tuple(SUFFIX), default="md",
                   help="md (default: Markdown that renders on a code host), csv or latex "
                        "(booktabs)")
    from lgts.cli._common import timeout_option

    p.add_argument("--ged-timeout", type=timeout_option(), default=10.0, metavar="S",
                   help="time limit of each graph edit distance (default 10 s)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from lgts.cli._common import write_output
    from lgts.experiments.aggregate import collect, summarise
    from lgts.experiments.tables import render

    if args.output is not None and Path(args.output).exists() and not Path(args.output).is_dir():
        from lgts.errors import OutputError

        raise OutputError(f"{args.output}: not a folder (-o names the folder that gets "
                          "report.md and the figures, or edges.md)")
    collection = collect(args.dir)
    title = f"lgts report {args.dir}"
    if args.edges:
        return _edges(collection, args, title)
    summaries = summarise(collection, ged_timeout=args.ged_timeout)
    if args.output is None:
        write_output(render(summaries, args.format, title=title), None)
        return 0
    from lgts.experiments.figures import AXIS_FILE, axis_figure, success_figure, success_file

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    figures: dict[str, list[str]] = {}
    for summary in summaries:
        if not summary.setting.runs:
            continue
        name = success_file(summary.setting.name)
        success_figure(summary, out / name)
        figures.setdefault(summary.setting.name, []).append(name)
    if collection.axis:
        path = axis_figure(summaries, collection.axis, out / AXIS_FILE)
        if path is not None:
            figures[""] = [path.name]
    text = render(summaries, args.format, figures=figures, title=title)
    report = out / f"report.{SUFFIX[args.format]}"
    write_output(text, str(report))
    names = [report.name] + [f for files in figures.values() for f in files]
    print(f"wrote {', '.join(str(out / n) for n in names)}")
    return 0


def _edges(collection: Any, args: argparse.Namespace, title: str) -> int:
    """``--edges``: the per-edge table of every run, printed or written to OUT/edges.*."""
    from lgts.cli._common import write_output
    from lgts.experiments.edges import edge_table, render_edges

    text = render_edges(edge_table(collection), args.format, title=f"{title} --edges")
    if args.output is None:
        write_output(text, None)
        return 0
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"edges.{SUFFIX[args.format]}"
    write_output(text, str(path))
    print(f"wrote {path}")
    return 0
