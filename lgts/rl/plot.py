"""Per-edge learning curves of a run, like Figure 2 of the LgTS paper.

One line per trained edge: the success rate (or average return) its policy reported
at each teacher step, against the run's total interactions; a dashed vertical line
in the edge's colour where it converged. Drawn with matplotlib's Agg canvas directly,
so no GUI backend is needed and pyplot's global state is left alone.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from lgts.errors import InputError
from lgts.io import read_json, write_output

if TYPE_CHECKING:
    from lgts.graphs.subgoal import Edge

#: What :func:`plot_curves` can draw: curves.csv column -> axis label.
METRICS = {"success_rate": "success rate", "average_return": "average return", "q": "teacher Q"}
#: The image formats (file suffixes) :func:`plot_curves` writes.
IMAGE_FORMATS = ("png", "pdf", "svg")
#: The longest title :func:`plot_curves` draws: a longer one runs off the figure, and
#: laying out 100,000 characters took matplotlib 18 s.
MAX_TITLE = 200


def plot_curves(
    directory: str | os.PathLike[str],
    output: str | os.PathLike[str],
    *,
    metric: str = "success_rate",
    title: str | None = None,
    dpi: int = 120,
) -> Path:
    """Draw the learning curves of the run in ``directory`` to an image file.

    Args:
        directory: a run directory (``curves.csv``, and ``result.json`` or the last
            checkpoint for the convergence points).
        output: the image file; its suffix picks the format (``.png``, ``.pdf``, ``.svg``);
            ``-`` writes a PNG to standard output.
        metric: a key of :data:`METRICS`.
        title: the figure title (default: approach, environment and seed).
        dpi: resolution of raster formats.

    Returns:
        The path written.

    Raises:
        InputError: unknown metric, a title over :data:`MAX_TITLE` characters, or no
            curves in the directory.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from lgts.errors import UnknownNameError
    from lgts.graphs.subgoal import edge_name
    from lgts.rl.rundir import read_curves, read_run

    if metric not in METRICS:
        raise UnknownNameError("metric", metric, METRICS)
    if title is not None and len(title) > MAX_TITLE:
        raise InputError(f"the title has {len(title):,} characters; a figure title has at "
                         f"most {MAX_TITLE}")
    suffix = Path(output).suffix.lstrip(".").lower() or "png"
    if suffix not in IMAGE_FORMATS:
        raise UnknownNameError("image format", suffix, IMAGE_FORMATS,
                               where=f"{os.fspath(output)}")
    directory = Path(directory)
    config, graph = read_run(directory)
    rows = read_curves(directory)
    if not rows:
        raise InputError(f"{directory}: curves.csv has no rows yet")
    converged, status = _convergence(directory)
    by_edge: dict[Edge, list[dict[str, Any]]] = {}
    for row in rows:
        by_edge.setdefault((row["src"], row["dst"]), []).append(row)

    figure = Figure(figsize=(9, 5), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    colours = [f"C{i % 10}" for i in range(len(graph.edges))]
    for index, edge in enumerate(graph.edges):
        points = by_edge.get(edge)
        if not points:
            continue
        colour = colours[index]
        label = edge_name(edge)
        if edge in status:
            label += f" ({status[edge]})"
        axes.plot([p["interactions"] for p in points], [p[metric] for p in points],
                  color=colour, linewidth=1.4, label=label)
        at = converged.get(edge)
        if at is not None:
            axes.axvline(at, color=colour, linestyle="--", linewidth=1.0)
    axes.set_xlabel("interactions")
    axes.set_ylabel(METRICS[metric])
    if metric == "success_rate":
        axes.set_ylim(-0.02, 1.02)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize="small", loc="best")
    axes.set_title(title if title is not None else
                   f"{config.approach} on {config.env}, seed {config.seed}")
    buffer = io.BytesIO()
    figure.savefig(buffer, format=suffix, dpi=dpi)
    write_output(buffer.getvalue(), output)  # "-": standard output
    return Path(output)


def _convergence(directory: Path) -> tuple[dict[Edge, int], dict[Edge, str]]:
    """Edge -> interactions at convergence, and edge -> status, from the result or checkpoint."""
    from lgts.rl.integrity import reading
    from lgts.rl.rundir import CHECKPOINT_DIR, RESULT_FILE, STATE_FILE

    result_path = directory / RESULT_FILE
    if result_path.is_file():
        result = read_json(result_path)
        with reading(result_path, "result file"):
            converged = {(e["src"], e["dst"]): int(e["converged_at"]) for e in result["edges"]
                         if e.get("converged_at") is not None}
            status = {(e["src"], e["dst"]): str(e["status"]) for e in result["edges"]}
        return converged, status
    state_path = directory / CHECKPOINT_DIR / STATE_FILE
    if state_path.is_file():
        state = read_json(state_path)
        with reading(state_path, "checkpoint"):
            teacher = state["teacher"]
            converged = {(s, d): int(n) for s, d, n in teacher["converged_at"]}
            edges = [(str(e[0]), str(e[1])) for e in teacher["graph"]["edges"]]
            return converged, dict(zip(edges, teacher["status"]))
    return {}, {}
