"""``lgts plot``: per-edge learning curves of a training run (the paper's Figure 2).

matplotlib (Agg canvas) is imported inside ``_run``.
"""

from __future__ import annotations

import argparse
from typing import Any

_METRICS = ("success_rate", "average_return", "q")


def register(sub: Any) -> None:
    """Add the ``plot`` sub-command."""
    p = sub.add_parser(
        "plot",
        help="draw the per-edge learning curves of a training run",
        description=(
            "Draw each trained edge's success rate against the run's interactions from "
            "DIR/curves.csv, with a dashed line where the edge converged."
        ),
    )
    p.add_argument("directory", metavar="DIR", help="a run directory of lgts train")
    p.add_argument("-o", "--output", metavar="FILE", default=None,
                   help="the image (.png, .pdf or .svg; default DIR/curves.png)")
    p.add_argument("--metric", choices=_METRICS, default="success_rate",
                   help="what to draw")
    p.add_argument("--title", default=None, help="the figure title (at most 200 characters)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from lgts.rl.plot import plot_curves

    output = args.output if args.output is not None else Path(args.directory) / "curves.png"
    path = plot_curves(args.directory, output, metric=args.metric, title=args.title)
    if str(output) != "-":
        print(f"wrote {path}")
    return 0
