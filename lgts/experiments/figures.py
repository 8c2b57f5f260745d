"""Figures of a report: success against interactions per approach, and sweeps along an axis.

- :func:`success_figure`: for one setting, the chained success estimate
  (:func:`lgts.experiments.aggregate.success_curve`) against interactions, one line per
  approach (the mean over its runs) with a band of one standard deviation: the paper's
  Figure 2 across approaches.
- :func:`axis_figure`: when the settings lie on an axis (the n of the prompt, the grid
  size), interactions and success (mean ± SD) against the axis value, per approach.

Matplotlib draws off-screen (``FigureCanvasAgg``); no display is needed.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lgts.experiments.aggregate import SettingSummary, success_curve

#: Points of the common interactions grid the runs' step curves are sampled on.
GRID_POINTS = 200
#: The file name of the axis figure in a report folder.
AXIS_FILE = "axis.png"


def success_file(setting: str) -> str:
    """The file name of a setting's success figure in a report folder.

    Examples:
        >>> success_file("LgTS-DoorKey-v0 size=7")
        'success-LgTS-DoorKey-v0_size_7.png'
    """
    slug = re.sub(r"[^A-Za-z0-9_.-]+", "_", setting).strip("_") or "setting"
    return f"success-{slug}.png"


def success_figure(summary: SettingSummary, output: str | os.PathLike[str], *,
                   dpi: int = 120) -> Path:
    """Draw the success-against-interactions figure of one setting; return the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6.4, 4.0))
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    runs = summary.setting.runs
    top = max((max((x for x, _ in success_curve(r)), default=0) for r in runs), default=0)
    grid = np.linspace(0, max(top, 1), GRID_POINTS)
    for row in summary.rows:
        curves = [success_curve(r) for r in runs if r.approach == row.approach]
        values = np.array([sample(curve, grid) for curve in curves])
        mean = values.mean(axis=0)
        line = ax.plot(grid, mean, label=f"{row.approach} ({len(curves)} runs)")[0]
        if len(curves) > 1:
            sd = values.std(axis=0, ddof=1)
            ax.fill_between(grid, np.clip(mean - sd, 0, 1), np.clip(mean + sd, 0, 1),
                            color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set_xlabel("interactions")
    ax.set_ylabel("success (chained estimate)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(summary.setting.name)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    figure.tight_layout()
    return _save(figure, Path(output), dpi)


def axis_figure(summaries: Sequence[SettingSummary], axis: str,
                output: str | os.PathLike[str], *, dpi: int = 120) -> Path | None:
    """Interactions and success against the settings' axis values, per approach.

    Returns:
        The path written, or None when fewer than two settings have an axis value.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    points = [(float(s.setting.axis), s) for s in summaries if s.setting.axis is not None]
    if len(points) < 2:
        return None
    points.sort(key=lambda point: point[0])
    approaches: list[str] = []
    for _, s in points:
        for row in s.rows:
            if row.approach not in approaches:
                approaches.append(row.approach)
    figure = Figure(figsize=(9.6, 3.8))
    FigureCanvasAgg(figure)
    left, right = figure.subplots(1, 2)
    for approach in approaches:
        xs, inter, inter_sd, succ, succ_sd = [], [], [], [], []
        for axis_value, s in points:
            found = next((r for r in s.rows if r.approach == approach), None)
            if found is None or found.interactions.mean is None:
                continue
            xs.append(axis_value)
            inter.append(found.interactions.mean)
            inter_sd.append(found.interactions.sd or 0.0)
            succ.append(found.success.mean or 0.0)
            succ_sd.append(found.success.sd or 0.0)
        left.errorbar(xs, inter, yerr=inter_sd, marker="o", capsize=3, label=approach)
        # a rate's band stops at 0 and 1 (the SD of two seeds at 0.02 and 0.99 is 0.69)
        below = [min(sd, m) for m, sd in zip(succ, succ_sd)]
        above = [min(sd, 1.0 - m) for m, sd in zip(succ, succ_sd)]
        right.errorbar(xs, succ, yerr=[below, above], marker="o", capsize=3, label=approach)
    left.set_xlabel(axis)
    left.set_ylabel("interactions (mean ± SD)")
    right.set_xlabel(axis)
    right.set_ylabel("success (mean ± SD, cut at 0 and 1)")
    right.set_ylim(-0.02, 1.05)
    for ax in (left, right):
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    figure.tight_layout()
    return _save(figure, Path(output), dpi)


def _save(figure: Any, output: Path, dpi: int) -> Path:
    """Write ``figure`` to ``output`` atomically (its format from the file's suffix)."""
    import io

    from lgts.io import atomic_write

    buffer = io.BytesIO()
    figure.savefig(buffer, dpi=dpi, format=output.suffix.lstrip(".").lower() or "png")
    output.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(output, buffer.getvalue())
    return output


def sample(curve: Sequence[tuple[int, float]], grid: np.ndarray) -> np.ndarray:
    """A step curve's values on ``grid``: the last point at or before each x (held after).

    Examples:
        >>> sample([(0, 0.0), (10, 0.5)], np.array([0, 5, 10, 20])).tolist()
        [0.0, 0.0, 0.5, 0.5]
    """
    xs = np.array([x for x, _ in curve], dtype=float)
    ys = np.array([y for _, y in curve], dtype=float)
    index = np.searchsorted(xs, grid, side="right") - 1
    return ys[np.clip(index, 0, len(ys) - 1)]
