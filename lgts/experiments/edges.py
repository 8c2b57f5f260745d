r"""Where a run's interactions went: one row per edge of its graph (``lgts report --edges``).

The paper's table says whether a run reached the goal; this says why not. For every run
that :func:`lgts.experiments.aggregate.collect` finds, :func:`edge_table` gives one
:class:`EdgeRow` per edge the run has:

- the edges of ``result.json`` (the graph's edges in the graph's order, with the
  teacher's status: ``learned``, ``discarded``, ``active`` or ``inactive``, the
  interactions the edge took and where it was learned);
- then the tasks that only ``curves.csv`` names (a single-policy curriculum's sub-tasks,
  TSCL's, by the name in its ``edge`` column: ``src -> dst`` for the oracle graph's edge
  tasks, the node or ``target`` for the appendix set): status ``trained``. Such a run's
  one edge of ``result.json``, start to goal, has no teacher steps of its own; its
  episodes are those of the tasks that end at the goal;

with the teacher steps spent on each (rows of ``curves.csv``, and their share of the
run's), its training episodes and successes and the chains run to bring its episodes to
its source (``stats.json``'s ``edges``, or its ``tasks`` for a single-policy run's
sub-tasks), and its last and best training success rate (``curves.csv``).
:func:`render_edges` writes the rows as Markdown, CSV or LaTeX (booktabs), one table per
run.

Examples:
    >>> rows = [{"interactions": 100, "src": "s", "dst": "k", "success_rate": 0.5,
    ...          "edge_interactions": 100},
    ...         {"interactions": 300, "src": "s", "dst": "k", "success_rate": 0.9,
    ...          "edge_interactions": 300}]
    >>> result = {"edges": [{"src": "s", "dst": "k", "status": "learned",
    ...                      "interactions": 300, "converged_at": 300}]}
    >>> run = Run(Path("."), "x", "lgts", "llm", "llm", 0, result, curves=rows)
    >>> row, = edge_rows(run)
    >>> row.status, row.interactions, row.teacher_steps, row.last_success, row.peak_success
    ('learned', 300, 2, 0.9, 0.9)

Imports neither torch nor stable-baselines3.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path  # noqa: F401  (the examples use it)
from typing import Any, NamedTuple

from lgts.errors import InputError
from lgts.experiments.aggregate import Collection, Run, relative_name
from lgts.experiments.tables import unfinished_note
from lgts.graphs.subgoal import edge_name
from lgts.rl.integrity import reading
from lgts.rl.names import APPROACHES
from lgts.rl.rundir import RESULT_FILE, STATS_FILE
from lgts.validate import check_int

#: The teacher's states of an edge in ``result.json``.
STATUSES = ("learned", "discarded", "active", "inactive")
#: The status of a task that only ``curves.csv`` names.
TRAINED = "trained"
HEADER = ("edge", "status", "interactions", "teacher steps", "episodes", "successes",
          "chains (failed)", "last success", "best success", "learned at")


class _Counts(NamedTuple):
    """An edge's or a task's episode counts in ``stats.json``."""

    episodes: int
    successes: int
    chain_attempts: int | None = None
    chain_failures: int | None = None


@dataclass(frozen=True)
class EdgeRow:
    """One edge of one run.

    Attributes:
        src: the edge's source node.
        dst: its target node.
        status: the teacher's status (:data:`STATUSES`), or :data:`TRAINED` for a task
            only the learning curves name.
        interactions: environment interactions spent on it.
        interaction_share: ``interactions`` over the run's (None: a run of none).
        teacher_steps: teacher steps spent on it (rows of ``curves.csv``).
        step_share: ``teacher_steps`` over all the run's teacher steps (None: no steps).
        episodes: training episodes on it (``stats.json``; None when not recorded).
        successes: those that reached its target.
        chain_attempts: chains of learned policies run to bring an episode to the edge's
            source (``stats.json``; None when not recorded).
        chain_failures: those that did not get there.
        last_success: its success rate at its last teacher step (None: never trained).
        peak_success: its best success rate at any teacher step.
        learned_at: the run's interactions when it was learned (None: not learned).
        task: the name ``curves.csv`` gives a task that is not an edge of ``result.json``
            (a TSCL sub-task; None for the edges).
    """

    src: str
    dst: str
    status: str
    interactions: int
    interaction_share: float | None
    teacher_steps: int
    step_share: float | None
    episodes: int | None
    successes: int | None
    chain_attempts: int | None
    chain_failures: int | None
    last_success: float | None
    peak_success: float | None
    learned_at: int | None
    task: str | None = None

    @property
    def name(self) -> str:
        """``src -> dst``, or the task's own name where it has another (``target``)."""
        return self.task or edge_name((self.src, self.dst))


@dataclass(frozen=True)
class RunEdges:
    """The edge rows of one run.

    Attributes:
        run: the run.
        name: its folder, relative to the folder the report reads.
        rows: one per edge.
    """

    run: Run
    name: str
    rows: list[EdgeRow]


@dataclass(frozen=True)
class SettingEdges:
    """The runs of one setting, ordered by approach (as in the paper's table) and seed.

    Attributes:
        setting: the setting's name.
        runs: its finished runs.
        unfinished: the run directories of its jobs that have not finished.
    """

    setting: str
    runs: list[RunEdges]
    unfinished: list[str] = field(default_factory=list)


def edge_table(collection: Collection) -> list[SettingEdges]:
    """The edge rows of every run of ``collection``, per setting.

    Raises:
        DamagedRunFile: a run's ``result.json`` or ``stats.json`` has a malformed edge.
    """
    known = list(APPROACHES)
    out = []
    for setting in collection.settings:
        runs = sorted(setting.runs, key=lambda r: (
            known.index(r.approach) if r.approach in known else len(known), r.approach,
            r.seed, str(r.directory)))
        out.append(SettingEdges(setting.name, [
            RunEdges(r, relative_name(r.directory, collection.root), edge_rows(r)) for r in runs],
            list(setting.unfinished)))
    return out


def edge_rows(run: Run) -> list[EdgeRow]:
    """One row per edge of ``run`` (see the module docstring)."""
    steps: dict[str, list[dict[str, Any]]] = {}  # task name -> its rows of curves.csv
    for row in run.curves:
        steps.setdefault(_task_name(row), []).append(row)
    total = len(run.curves)
    run_spent = int(run.result.get("interactions") or 0)
    counts = _episodes(run)
    rows = []
    seen = set()
    for edge in _result_edges(run):
        key = (edge["src"], edge["dst"])
        name = edge_name(key)
        seen.add(name)
        rows.append(_row(key, edge["status"], int(edge["interactions"]), steps.get(name, []),
                         total, run_spent, counts.get(key), edge.get("converged_at")))
    tasks = _tasks(run)
    for name, trained in steps.items():
        if name not in seen:
            key = (trained[0]["src"], trained[0]["dst"])
            spent = int(trained[-1].get("edge_interactions", 0))
            rows.append(_row(key, TRAINED, spent, trained, total, run_spent, tasks.get(name),
                             None, task=name))
    return rows


def _task_name(row: dict[str, Any]) -> str:
    """The task a row of ``curves.csv`` trained: its ``edge`` column, else ``src -> dst``."""
    name = row.get("edge")
    return name if isinstance(name, str) and name else edge_name((row["src"], row["dst"]))


def _row(key: tuple[str, str], status: str, interactions: int, steps: Sequence[dict[str, Any]],
         total: int, spent: int, counts: _Counts | None, learned_at: int | None,
         task: str | None = None) -> EdgeRow:
    rates = [float(s["success_rate"]) for s in steps]
    return EdgeRow(task=task,
        src=key[0], dst=key[1], status=status, interactions=interactions,
        interaction_share=interactions / spent if spent else None,
        teacher_steps=len(steps), step_share=len(steps) / total if total else None,
        episodes=None if counts is None else counts.episodes,
        successes=None if counts is None else counts.successes,
        chain_attempts=None if counts is None else counts.chain_attempts,
        chain_failures=None if counts is None else counts.chain_failures,
        last_success=rates[-1] if rates else None, peak_success=max(rates) if rates else None,
        learned_at=learned_at)


def _result_edges(run: Run) -> list[dict[str, Any]]:
    """The ``edges`` of ``result.json``, checked (an error names the file)."""
    edges = run.result.get("edges") or []
    with reading(run.directory / RESULT_FILE, "result file"):
        if not isinstance(edges, list):
            raise InputError(f"'edges' must be a list of edges, got {type(edges).__name__}")
        for i, edge in enumerate(edges):
            where = f"edges[{i}]"
            if not isinstance(edge, dict):
                raise InputError(f"{where} must be a JSON object, got {type(edge).__name__}")
            for key in ("src", "dst"):
                if not isinstance(edge.get(key), str):
                    raise InputError(f"{where}: {key!r} must be a node name, "
                                     f"got {edge.get(key)!r}")
            if edge.get("status") not in STATUSES:
                raise InputError(f"{where}: 'status' must be one of {', '.join(STATUSES)}, "
                                 f"got {edge.get('status')!r}")
            check_int(f"{where}: interactions", edge.get("interactions"), low=0)
            if edge.get("converged_at") is not None:
                check_int(f"{where}: converged_at", edge["converged_at"], low=0)
    return edges


def _episodes(run: Run) -> dict[tuple[str, str], _Counts]:
    """Edge -> its episode and chain counts in ``stats.json`` (an error names the file)."""
    edges = run.stats.get("edges") or []
    out = {}
    with reading(run.directory / STATS_FILE, "stats file"):
        if not isinstance(edges, list):
            raise InputError(f"'edges' must be a list of edges, got {type(edges).__name__}")
        for i, edge in enumerate(edges):
            where = f"edges[{i}]"
            if not isinstance(edge, dict) or not isinstance(edge.get("src"), str) \
                    or not isinstance(edge.get("dst"), str):
                raise InputError(f"{where} must be an edge (an object with 'src' and 'dst')")
            out[(edge["src"], edge["dst"])] = _counts(edge, where)
    return out


def _tasks(run: Run) -> dict[str, _Counts]:
    """Task name -> its episode counts in a single-policy run's ``stats.json``."""
    tasks = run.stats.get("tasks") or []
    out = {}
    with reading(run.directory / STATS_FILE, "stats file"):
        if not isinstance(tasks, list):
            raise InputError(f"'tasks' must be a list of tasks, got {type(tasks).__name__}")
        for i, task in enumerate(tasks):
            where = f"tasks[{i}]"
            if not isinstance(task, dict) or not isinstance(task.get("task"), str):
                raise InputError(f"{where} must be a task (an object with a name 'task')")
            out[task["task"]] = _counts(task, where)
    return out


def _counts(entry: dict[str, Any], where: str) -> _Counts:
    """The checked episode counts of one edge or task of ``stats.json``."""
    episodes = check_int(f"{where}: episodes", entry.get("episodes"), low=0)
    successes = check_int(f"{where}: successes", entry.get("successes"), low=0, high=episodes)
    if entry.get("chain_attempts") is None:
        return _Counts(episodes, successes)
    attempts = check_int(f"{where}: chain_attempts", entry["chain_attempts"], low=0)
    failures = check_int(f"{where}: chain_failures", entry.get("chain_failures"), low=0,
                         high=attempts)
    return _Counts(episodes, successes, attempts, failures)


def _heading(entry: RunEdges) -> str:
    """``lgts seed 0 (search_rescue/lgts-llm-seed0): 3,003,911 interactions, budget spent``."""
    run = entry.run
    spent = int(run.result["interactions"])
    outcome = "goal reached" if run.result.get("converged") else "budget spent"
    steps = len(run.curves)
    return (f"{run.approach} seed {run.seed} ({entry.name}): {spent:,} interactions, {outcome}"
            f", {steps:,} teacher step{'s' if steps != 1 else ''}")


def render_edges(table: Sequence[SettingEdges], fmt: str, *, title: str = "") -> str:
    """The edge rows in format ``fmt`` (``md``, ``csv`` or ``latex``).

    Raises:
        UnknownNameError: an unknown format.
    """
    if fmt == "md":
        return _markdown(table, title)
    if fmt == "csv":
        return _csv(table)
    if fmt == "latex":
        return _latex(table, title)
    from lgts.errors import UnknownNameError
    from lgts.experiments.tables import FORMATS

    raise UnknownNameError("format", fmt, FORMATS)


def _cells(row: EdgeRow) -> list[str]:
    chains = "–" if row.chain_attempts is None else \
        f"{row.chain_attempts:,} ({_count(row.chain_failures)})"
    return [row.status, f"{row.interactions:,}{_share(row.interaction_share)}",
            f"{row.teacher_steps:,}{_share(row.step_share)}",
            _count(row.episodes), _count(row.successes), chains, _rate(row.last_success),
            _rate(row.peak_success), _count(row.learned_at)]


def _markdown(table: Sequence[SettingEdges], title: str) -> str:
    lines = [f"# {title}", ""] if title else []
    for setting in table:
        lines += [f"## {setting.setting}", ""]
        if not setting.runs:
            lines += ["No finished run.", ""]
        if setting.unfinished:
            lines += [unfinished_note(setting.unfinished), ""]
        for entry in setting.runs:
            lines += [f"### {_heading(entry)}", "", "| " + " | ".join(HEADER) + " |",
                      "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
            for row in entry.rows:
                name = row.name.replace("|", "\\|")
                lines.append("| " + " | ".join([f"`{name}`", *_cells(row)]) + " |")
            lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def _csv(table: Sequence[SettingEdges]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["setting", "run", "approach", "graph", "seed", "converged",
                     "run_interactions", "src", "dst", "task", "status", "interactions",
                     "interaction_share", "teacher_steps", "step_share", "episodes",
                     "successes", "chain_attempts", "chain_failures", "last_success",
                     "peak_success", "learned_at"])
    for setting in table:
        for entry in setting.runs:
            run = entry.run
            for row in entry.rows:
                writer.writerow([
                    setting.setting, entry.name, run.approach, run.graph_name, run.seed,
                    bool(run.result.get("converged")), run.result["interactions"],
                    row.src, row.dst, row.name, row.status, row.interactions,
                    _plain(row.interaction_share), row.teacher_steps,
                    _plain(row.step_share), _plain(row.episodes), _plain(row.successes),
                    _plain(row.chain_attempts), _plain(row.chain_failures),
                    _plain(row.last_success), _plain(row.peak_success), _plain(row.learned_at),
                ])
    return buffer.getvalue()


def _latex(table: Sequence[SettingEdges], title: str) -> str:
    from lgts.experiments.tables import tex_escape

    lines = [f"% {title}"] if title else []
    lines.append("% generated by lgts report --edges; needs \\usepackage{booktabs}")
    for setting in table:
        if setting.unfinished:
            lines.append(f"% {setting.setting}: {unfinished_note(setting.unfinished)}")
        for entry in setting.runs:
            lines += [
                "\\begin{table}[t]",
                "\\centering",
                f"\\caption{{{tex_escape(setting.setting)}: {tex_escape(_heading(entry))}}}",
                "\\begin{tabular}{llrrrrrrrr}",
                "\\toprule",
                " & ".join(h.capitalize() for h in HEADER) + " \\\\",
                "\\midrule",
            ]
            for row in entry.rows:
                cells = [tex_escape(row.name), *(tex_escape(c) for c in _cells(row))]
                lines.append(" & ".join(cells) + " \\\\")
            lines += ["\\bottomrule", "\\end{tabular}", "\\end{table}", ""]
    return "\n".join(lines)


def _share(value: float | None) -> str:
    return "" if value is None else f" ({value:.0%})"


def _count(value: int | None) -> str:
    return "–" if value is None else f"{value:,}"


def _rate(value: float | None) -> str:
    return "–" if value is None else f"{value:.2f}"


def _plain(value: float | int | None) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(round(value, 6))
    return str(value)
