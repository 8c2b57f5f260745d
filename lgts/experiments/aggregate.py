"""Reading run directories back: per setting and approach, the paper's figures of merit.

:func:`collect` finds the runs under a folder: the jobs of every ``sweep.json`` below it
(written by ``lgts experiment``; their settings, axis values and oracle graphs come from
it), and any other run directory (a folder holding ``result.json``), grouped by
environment and keywords (those that differ from the environment's defaults: a run made
with ``size=10`` groups with one made without keywords where 10 is the default); a run
directory without ``result.json`` (still training, or stopped) is listed as not finished
in its setting, as a sweep's unfinished jobs are. It reads only ``run.json``,
``result.json``, ``curves.csv`` and ``stats.json``, so committed results without models
are enough; ``spec_success_rate`` is optional in ``result.json`` and reported where
present.

:func:`summarise` gives, for every setting, one :class:`ApproachSummary` per approach
(interactions, success and spec success as mean and sample standard deviation over the
trials, a trial being one finished run; Welch's t-test of each approach's interactions
against LgTS's) and the graph edit distance between each LLM graph used and the oracle
graph (:class:`GEDSummary`). :func:`success_curve` turns a
run's learning curves into the chained success estimate against interactions.

Imports neither torch nor stable-baselines3.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lgts.envs import non_default_kwargs
from lgts.errors import InputError
from lgts.io import read_json
from lgts.rl.integrity import DamagedRunFile, reading
from lgts.rl.names import APPROACHES, LLM_GRAPH_APPROACHES, SPEC_GRAPH_APPROACHES
from lgts.rl.rundir import (
    CURVES_FILE,
    RESULT_FILE,
    RUN_FILE,
    RUN_FORMAT,
    STATS_FILE,
    read_curves,
)
from lgts.validate import check_float, check_int

SWEEP_FILE = "sweep.json"
REFERENCE = "lgts"
"""The approach the others' interactions are tested against (Welch's t-test)."""


@dataclass
class Run:
    """One finished run, as read from its directory.

    Attributes:
        directory: the run directory.
        setting: the setting it belongs to.
        approach: its approach.
        graph_name: the short name of its graph.
        graph_kind: ``llm`` or ``oracle``.
        seed: its seed.
        result: ``result.json``.
        stats: ``stats.json`` (empty when absent).
        graph: the graph's JSON (from ``run.json``), when known.
        curves: the rows of ``curves.csv`` (empty when absent): interactions, src,
            dst, success_rate and edge_interactions of each teacher step.
    """

    directory: Path
    setting: str
    approach: str
    graph_name: str
    graph_kind: str
    seed: int
    result: dict[str, Any]
    stats: dict[str, Any] = field(default_factory=dict)
    graph: dict[str, Any] | None = None
    curves: list[dict[str, Any]] = field(default_factory=list)


@dataclass
class SettingRuns:
    """The runs of one setting.

    Attributes:
        name: the setting's name.
        env: the environment id.
        env_kwargs: its keywords.
        axis: the setting's value on its sweep's axis, if any.
        oracle_graph: the oracle graph's JSON, when known.
        runs: the finished runs.
        unfinished: the run directories of jobs that have not finished (or failed).
    """

    name: str
    env: str = ""
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    axis: float | int | None = None
    oracle_graph: dict[str, Any] | None = None
    runs: list[Run] = field(default_factory=list)
    unfinished: list[str] = field(default_factory=list)


@dataclass
class Collection:
    """Everything :func:`collect` found.

    Attributes:
        root: the folder searched.
        settings: the settings, in the order found.
        axis: the axis name (the first sweep's that has one).
        wall_s: the wall-clock seconds of all runs together (``stats.json``).
    """

    root: Path
    settings: list[SettingRuns]
    axis: str | None = None
    wall_s: float = 0.0


@dataclass(frozen=True)
class Stat:
    """A mean and a sample standard deviation over ``n`` values (SD None when n < 2).

    Examples:
        >>> Stat.of([1.0, 2.0, 3.0])
        Stat(mean=2.0, sd=1.0, n=3)
    """

    mean: float | None
    sd: float | None
    n: int

    @classmethod
    def of(cls, values: Iterable[float]) -> Stat:
        """The statistics of ``values``."""
        items = [float(v) for v in values]
        n = len(items)
        if n == 0:
            return cls(None, None, 0)
        mean = sum(items) / n
        sd = math.sqrt(sum((v - mean) ** 2 for v in items) / (n - 1)) if n > 1 else None
        return cls(mean, sd, n)


@dataclass(frozen=True)
class ApproachSummary:
    """One row of the paper's table.

    Attributes:
        approach: the approach.
        interactions: interactions to the goal (the budget spent when it was not reached).
        success: ``success_rate`` of the chained evaluation.
        spec_success: ``spec_success_rate``, over the runs that report it.
        trials: finished runs.
        reached: runs that reached the goal.
        wall_s: the mean wall-clock seconds of a run (``stats.json``'s ``wall_s``: its
            training time, summed over the sessions of a resumed run).
        wall_range: the least and the most wall-clock seconds of a run (None when no
            run records it).
        p_interactions: the two-sided p-value of Welch's t-test between this approach's
            interactions and those of the setting's :data:`REFERENCE` approach (None for
            the reference itself, or when either has fewer than 2 trials, no run that
            reached the goal, or neither varies). A run that missed the goal counts its
            budget, as in the table.
    """

    approach: str
    interactions: Stat
    success: Stat
    spec_success: Stat
    trials: int
    reached: int
    wall_s: Stat
    p_interactions: float | None = None
    wall_range: tuple[float, float] | None = None


@dataclass(frozen=True)
class GEDSummary:
    """The edit distance between the LLM graphs of a setting and its oracle graph.

    Attributes:
        stat: mean and SD over the distinct LLM graphs.
        values: graph name -> distance.
        exact: whether every distance is proven optimal.
    """

    stat: Stat
    values: dict[str, float]
    exact: bool


@dataclass(frozen=True)
class SettingSummary:
    """The table of one setting.

    Attributes:
        setting: the setting's runs.
        rows: one per approach, in the order of :data:`lgts.rl.names.APPROACHES`.
        ged: the LLM graphs' edit distance to the oracle graph (None: no oracle graph or
            no LLM graph).
    """

    setting: SettingRuns
    rows: list[ApproachSummary]
    ged: GEDSummary | None


def collect(root: str | os.PathLike[str]) -> Collection:
    """Find and read every run under ``root`` (see the module docstring).

    Raises:
        InputError: ``root`` is not a folder, or holds no finished run and no sweep.
    """
    root = Path(root)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder")
    sweeps = sorted(root.rglob(SWEEP_FILE))
    many = len(sweeps) > 1
    settings: dict[str, SettingRuns] = {}
    covered: set[Path] = set()
    axis = None
    for path in sweeps:
        data = _sweep_file(path)
        base = path.parent
        prefix = f"{base.relative_to(root).as_posix()}/" if many and base != root else ""
        axis = axis or data.get("axis")
        for name, info in (data.get("settings") or {}).items():
            key = prefix + name
            settings.setdefault(key, SettingRuns(
                name=key, env=info.get("env", ""), env_kwargs=dict(info.get("env_kwargs") or {}),
                axis=info.get("axis"), oracle_graph=info.get("oracle_graph")))
        for job in data.get("jobs", []):
            directory = base / job["dir"]
            covered.add(directory.resolve())
            key = prefix + job["setting"]
            group = settings.setdefault(key, SettingRuns(name=key))
            if not (directory / RESULT_FILE).is_file():
                group.unfinished.append(job["dir"])
                continue
            group.runs.append(_read_run(directory, key, job["approach"], job["graph"],
                                        job["graph_kind"], job["seed"]))
    for run_path in sorted(root.rglob(RUN_FILE)):  # loose runs still training, or failed
        directory = run_path.parent
        if directory.resolve() in covered or (directory / RESULT_FILE).is_file() \
                or not _is_run_file(run_path):
            continue
        covered.add(directory.resolve())
        name = _loose_setting(_config(directory), {})
        settings.setdefault(name, SettingRuns(name=name)).unfinished.append(
            relative_name(directory, root))
    for result_path in sorted(root.rglob(RESULT_FILE)):
        directory = result_path.parent
        if directory.resolve() in covered:
            continue
        run = _loose_run(directory)
        group = settings.setdefault(run.setting, SettingRuns(name=run.setting))
        if run.graph is not None and run.graph_kind == "oracle" and group.oracle_graph is None:
            group.oracle_graph = run.graph
        if not group.env:
            config = _config(directory)
            group.env = config.get("env", run.result.get("env", ""))
            group.env_kwargs = non_default_kwargs(group.env, config.get("env_kwargs") or {})
        group.runs.append(run)
    if not settings:
        raise InputError(f"{root}: no runs (no {RESULT_FILE}) and no {SWEEP_FILE} below it")
    if not any(s.runs for s in settings.values()) and (root / RUN_FILE).is_file():
        raise InputError(f"{root}: the run has not finished (no {RESULT_FILE}); finish it "
                         f"with lgts train --resume {root}")
    wall = sum(float(r.stats.get("wall_s") or 0.0) for s in settings.values() for r in s.runs)
    return Collection(root=root, settings=list(settings.values()), axis=axis, wall_s=wall)


def summarise(collection: Collection, *, ged_timeout: float = 10.0) -> list[SettingSummary]:
    """The table of every setting (see the module docstring)."""
    out = []
    for setting in collection.settings:
        known = list(APPROACHES)
        order = sorted({run.approach for run in setting.runs},
                       key=lambda a: (known.index(a) if a in known else len(known), a))
        runs = {a: [r for r in setting.runs if r.approach == a] for a in order}
        reference = _tested(runs.get(REFERENCE, []))
        rows = [_row(a, runs[a], None if a == REFERENCE or not reference else
                     welch_p(_tested(runs[a]), reference)) for a in order]
        out.append(SettingSummary(setting, rows, _ged(setting, ged_timeout)))
    return out


def _tested(runs: Sequence[Run]) -> list[float]:
    """The interactions of ``runs`` for a test, none when no run reached the goal.

    A run that missed the goal counts its budget; where every run did, the sample holds
    only budgets, which a test would compare, so there is none.
    """
    if not any(r.result.get("converged") for r in runs):
        return []
    return [float(r.result["interactions"]) for r in runs]


def welch_p(a: Sequence[float], b: Sequence[float]) -> float | None:
    """The two-sided p-value of Welch's t-test between ``a`` and ``b``.

    None when either sample has fewer than 2 values or neither varies (no test).

    Examples:
        >>> round(welch_p([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]), 4)
        0.0213
        >>> welch_p([1.0], [2.0, 3.0]) is None
        True
        >>> welch_p([5.0, 5.0], [7.0, 7.0]) is None
        True
    """
    if len(a) < 2 or len(b) < 2 or (len(set(a)) == 1 and len(set(b)) == 1):
        return None
    import warnings

    from scipy.stats import ttest_ind

    with warnings.catch_warnings():  # samples that barely vary
        warnings.simplefilter("ignore", RuntimeWarning)
        p = float(ttest_ind(a, b, equal_var=False).pvalue)
    return None if math.isnan(p) else p


def success_curve(run: Run) -> list[tuple[int, float]]:
    """The chained success estimate after each teacher step: ``(interactions, estimate)``.

    The estimate is the best product, over the paths from the start to the goal, of the
    latest success rates of the path's edges (an edge not trained yet counts 0), the
    quantity ``lgts simulate`` reports as the chained estimate. A run whose curves name a
    task that is not an edge of its graph has one policy for the whole task (LFS, AgRS,
    LgRS, or TSCL with its ``appendix`` sub-goal tasks): its estimate is the latest success
    rate of the task from the start to the goal.

    Examples:
        >>> rows = [{"interactions": 10, "src": "s", "dst": "k", "success_rate": 0.5},
        ...         {"interactions": 20, "src": "k", "dst": "g", "success_rate": 0.8}]
        >>> r = Run(Path("."), "x", "lgts", "llm", "llm", 0, {}, curves=rows)
        >>> success_curve(r)
        [(0, 0.0), (10, 0.0), (20, 0.4)]
    """
    edges, start, goal = _graph_edges(run)
    latest: dict[tuple[str, str], float] = {}
    points = [(0, 0.0)]
    whole = (start, goal)
    known = set(edges)
    # tasks that are not edges of the graph: one policy's whole task, or its sub-goal tasks
    # beside it (TSCL's appendix set), which have no chain; the whole task's rate is held
    one_policy = any((row["src"], row["dst"]) not in known for row in run.curves)
    held = 0.0
    for row in run.curves:
        edge = (row["src"], row["dst"])
        if one_policy:
            if edge == whole:
                held = float(row["success_rate"])
            points.append((int(row["interactions"]), held))
            continue
        latest[edge] = float(row["success_rate"])
        points.append((int(row["interactions"]), _best_chain(edges, start, goal, latest)))
    return points


def _row(approach: str, runs: Sequence[Run], p: float | None = None) -> ApproachSummary:
    specs = [r.result["spec_success_rate"] for r in runs
             if r.result.get("spec_success_rate") is not None]
    walls = [float(r.stats["wall_s"]) for r in runs if r.stats.get("wall_s") is not None]
    return ApproachSummary(
        approach=approach,
        interactions=Stat.of(r.result["interactions"] for r in runs),
        success=Stat.of(float(r.result.get("success_rate") or 0.0) for r in runs),
        spec_success=Stat.of(specs),
        trials=len(runs),
        reached=sum(1 for r in runs if r.result.get("converged")),
        wall_s=Stat.of(walls),
        p_interactions=p,
        wall_range=(min(walls), max(walls)) if walls else None,
    )


def _ged(setting: SettingRuns, timeout: float) -> GEDSummary | None:
    if setting.oracle_graph is None:
        return None
    graphs: dict[str, dict[str, Any]] = {}  # name -> graph, one entry per distinct graph
    seen: set[str] = set()
    for run in setting.runs:
        if run.graph_kind == "llm" and run.graph is not None:
            content = json.dumps(run.graph, sort_keys=True)
            if content in seen:
                continue
            seen.add(content)
            name, n = run.graph_name, 1
            while name in graphs:  # loose runs' graphs are named by their file's stem
                n += 1
                name = f"{run.graph_name} ({n})"
            graphs[name] = run.graph
    if not graphs:
        return None
    from lgts.analysis.ged import graph_edit_distance
    from lgts.graphs.subgoal import SubgoalGraph

    oracle = SubgoalGraph.from_json(setting.oracle_graph, file=f"setting {setting.name}")
    values: dict[str, float] = {}
    exact = True
    for name, data in graphs.items():
        result = graph_edit_distance(SubgoalGraph.from_json(data, file=name), oracle,
                                     timeout=timeout)
        values[name] = float(result.value if result.value is not None else math.nan)
        exact = exact and result.exact
    return GEDSummary(Stat.of(values.values()), values, exact)


def _read_run(directory: Path, setting: str, approach: str, graph_name: str, kind: str,
              seed: int) -> Run:
    result = _result(directory / RESULT_FILE)
    stats = _stats(directory / STATS_FILE) if (directory / STATS_FILE).is_file() else {}
    graph = None
    if (directory / RUN_FILE).is_file():
        graph = _run_file(directory / RUN_FILE).get("graph")
    return Run(directory=directory, setting=setting, approach=approach, graph_name=graph_name,
               graph_kind=kind, seed=int(seed), result=result, stats=stats, graph=graph,
               curves=_curves(directory))


def _loose_setting(config: Mapping[str, Any], result: Mapping[str, Any]) -> str:
    """A loose run's setting: its environment and the keywords that are not defaults."""
    env = config.get("env", result.get("env", "?"))
    kwargs = non_default_kwargs(env, config.get("env_kwargs") or {})
    return env + "".join(f" {k}={json.dumps(v)}" for k, v in sorted(kwargs.items()))


def relative_name(directory: Path, root: Path) -> str:
    """``directory`` relative to ``root`` (its own name when it is ``root``)."""
    try:
        name = directory.resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return directory.as_posix()
    return name if name != "." else directory.resolve().name


def _loose_run(directory: Path) -> Run:
    result = _result(directory / RESULT_FILE)
    config = _config(directory)
    setting = _loose_setting(config, result)
    approach = str(result.get("approach", config.get("approach", "?")))
    graph_path = str(result.get("graph", config.get("graph", "")))
    if approach in LLM_GRAPH_APPROACHES or approach in SPEC_GRAPH_APPROACHES:
        kind = "llm" if approach in LLM_GRAPH_APPROACHES else "oracle"
    else:  # the graph file says: an llm.json or a spec
        kind = "llm" if graph_path.endswith(".json") else "oracle"
    seed = result.get("seed", config.get("seed", 0))
    with reading(directory / RESULT_FILE, "result file"):
        check_int("seed", seed, low=0)
    return _read_run(directory, setting, approach, Path(graph_path).stem or "graph", kind, seed)


def _config(directory: Path) -> dict[str, Any]:
    if (directory / RUN_FILE).is_file():
        return dict(_run_file(directory / RUN_FILE).get("config") or {})
    return {}


def _sweep_file(path: Path) -> dict[str, Any]:
    """A ``sweep.json``, with the parts :func:`collect` reads checked."""
    data = _object(path, "sweep file")
    if data.get("format") != "lgts.sweep/1":
        raise InputError(f"{path}: not a sweep file (format {data.get('format')!r})")
    with reading(path, "sweep file"):
        settings = data.get("settings") or {}
        if not isinstance(settings, dict) or not all(isinstance(v, dict)
                                                      for v in settings.values()):
            raise InputError("'settings' must be a table of settings")
        if not isinstance(data.get("axis") or "", str):
            raise InputError(f"'axis' must be the axis' name, got {data['axis']!r}")
        for name, info in settings.items():
            _sweep_setting(name, info)
        jobs = data.get("jobs", [])
        if not isinstance(jobs, list) or not all(isinstance(job, dict) for job in jobs):
            raise InputError("'jobs' must be a list of jobs")
        for job in jobs:
            for key in ("dir", "setting", "approach", "graph", "graph_kind"):
                if not isinstance(job.get(key), str):
                    raise InputError(f"job {job.get('id', '?')!r}: {key!r} must be a string")
            if Path(job["dir"]).is_absolute() or ".." in Path(job["dir"]).parts:
                raise InputError(f"job {job.get('id', '?')!r}: 'dir' must be a folder inside "
                                 f"the sweep's, got {job['dir']!r}")
            check_int(f"job {job.get('id', '?')!r}: seed", job.get("seed"), low=0)
    return data


def _sweep_setting(name: str, info: Mapping[str, Any]) -> None:
    """Check the parts of one setting of a ``sweep.json`` the report reads."""
    from lgts.graphs.subgoal import SubgoalGraph

    where = f"setting {name!r}"
    if not isinstance(info.get("env", ""), str):
        raise InputError(f"{where}: env must be a string, got {info['env']!r}")
    if not isinstance(info.get("env_kwargs") or {}, dict):
        raise InputError(f"{where}: env_kwargs must be a table, got {info['env_kwargs']!r}")
    if info.get("axis") is not None:
        check_float(f"{where}: axis", info["axis"])
    if info.get("oracle_graph") is not None:
        SubgoalGraph.from_json(info["oracle_graph"], file=f"{where}: oracle_graph")


def _object(path: Path, what: str) -> dict[str, Any]:
    """The JSON object in ``path``; anything else is an error naming the file."""
    data = read_json(path)
    if not isinstance(data, dict):
        raise DamagedRunFile(f"{path}: damaged or hand-edited {what}: expected a JSON object, "
                             f"got {type(data).__name__}")
    return data


def _result(path: Path) -> dict[str, Any]:
    """``result.json``, with the values the report reads checked (an error names the file)."""
    result = _object(path, "result file")
    with reading(path, "result file"):
        check_int("interactions", result.get("interactions"), low=0)
        for key in ("success_rate", "spec_success_rate"):
            if result.get(key) is not None:
                check_float(key, result[key], low=0, high=1)
        if not isinstance(result.get("converged", False), bool):
            raise InputError(f"converged must be true or false, got {result['converged']!r}")
        for key in ("env", "approach", "graph"):
            if not isinstance(result.get(key, ""), str):
                raise InputError(f"{key} must be a string, got {result[key]!r}")
    return result


def _stats(path: Path) -> dict[str, Any]:
    """``stats.json``, with its wall-clock time checked."""
    stats = _object(path, "stats file")
    if stats.get("wall_s") is not None:
        with reading(path, "stats file"):
            check_float("wall_s", stats["wall_s"], low=0)
    return stats


def _is_run_file(path: Path) -> bool:
    """Whether ``path`` is an lgts ``run.json`` (a file of that name from elsewhere is not)."""
    try:
        data = read_json(path)
    except InputError:
        return False
    return isinstance(data, dict) and data.get("format") == RUN_FORMAT


def _run_file(path: Path) -> dict[str, Any]:
    """``run.json``, with the settings the report reads checked."""
    data = _object(path, "run file")
    with reading(path, "run file"):
        config = data.get("config") or {}
        if not isinstance(config, dict):
            raise InputError("'config' must be a table of run settings")
        for key in ("env", "approach", "graph"):
            if not isinstance(config.get(key, ""), str):
                raise InputError(f"{key} must be a string, got {config[key]!r}")
        if not isinstance(config.get("env_kwargs") or {}, dict):
            raise InputError(f"env_kwargs must be a table, got {config['env_kwargs']!r}")
        if data.get("graph") is not None and not isinstance(data["graph"], dict):
            raise InputError(f"'graph' must be a JSON object, got {type(data['graph']).__name__}")
        if data.get("graph") is not None:  # the edit distance and the figures read it
            from lgts.graphs.subgoal import SubgoalGraph

            SubgoalGraph.from_json(data["graph"], file="key 'graph'")
    return data


def _curves(directory: Path) -> list[dict[str, Any]]:
    if not (directory / CURVES_FILE).is_file():
        return []
    return [{"interactions": row["interactions"], "edge": row["edge"], "src": row["src"],
             "dst": row["dst"], "success_rate": row["success_rate"],
             "edge_interactions": row["edge_interactions"]}
            for row in read_curves(directory)]


def _graph_edges(run: Run) -> tuple[list[tuple[str, str]], str, str]:
    if run.graph is not None:
        names = {n["name"] for n in run.graph.get("nodes", [])}
        edges = [(e["src"], e["dst"]) for e in run.graph.get("edges", [])]
        if run.graph.get("start") in names and run.graph.get("goal") in names:
            return edges, run.graph["start"], run.graph["goal"]
    edges = list(dict.fromkeys((r["src"], r["dst"]) for r in run.curves))
    sources = {s for s, _ in edges}
    targets = {d for _, d in edges}
    start = next((s for s, _ in edges if s not in targets), edges[0][0] if edges else "")
    goal = next((d for _, d in edges if d not in sources), edges[-1][1] if edges else "")
    return edges, start, goal


def _best_chain(edges: Sequence[tuple[str, str]], start: str, goal: str,
                rates: Mapping[tuple[str, str], float]) -> float:
    """The largest product of edge rates along a path from ``start`` to ``goal`` (a DAG)."""
    best = {start: 1.0}
    changed = True
    rounds = 0
    while changed and rounds <= len(edges) + 1:  # Bellman-Ford style; the graph is a DAG
        changed = False
        rounds += 1
        for src, dst in edges:
            if src in best:
                value = best[src] * rates.get((src, dst), 0.0)
                if value > best.get(dst, -1.0):
                    best[dst] = value
                    changed = True
    return max(0.0, best.get(goal, 0.0)) if goal != start else 1.0
