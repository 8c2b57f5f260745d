"""The layout of a run directory and its settings; imports neither torch nor SB3.

See :mod:`lgts.rl.run` for what each file holds.
"""

from __future__ import annotations

import csv
import functools
import io
import os
import re
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from lgts.curriculum.config import DEFAULT_BUDGET, TeacherConfig
from lgts.envs.edge_task import DEFAULT_HORIZON
from lgts.errors import InputError, UnknownNameError
from lgts.graphs.subgoal import Edge, SubgoalGraph
from lgts.io import MAX_JSON_BYTES, read_json, read_text, write_json
from lgts.names import (
    SHAPING_NAMES,
    STRATEGY_NAMES,
    TSCL_TASK_SETS,
    Shaping,
    StrategyName,
    TsclTaskSet,
)
from lgts.rl.evaluate import DEFAULT_EPISODES
from lgts.rl.integrity import DamagedRunFile, reading
from lgts.rl.names import (  # noqa: F401  (re-exported: the approach names live there)
    APPROACHES,
    LLM_GRAPH_APPROACHES,
    SINGLE_POLICY_APPROACHES,
    SPEC_GRAPH_APPROACHES,
)
from lgts.rl.validate import check_run_settings
from lgts.validate import check_float, check_int

RUN_FORMAT = "lgts.run/1"
CHECKPOINT_FORMAT = "lgts.checkpoint/1"
RUN_FILE = "run.json"
RESULT_FILE = "result.json"
CURVES_FILE = "curves.csv"
STATS_FILE = "stats.json"
#: the key of ``result.json`` that names the path the final evaluation ran ([] if none)
EVALUATED_CHAIN_KEY = "evaluated_chain"
CHECKPOINT_DIR = "checkpoint"
STATE_FILE = "state.json"
POLICIES_DIR = "policies"
#: The columns of ``curves.csv``.
CURVE_COLUMNS = ("step", "interactions", "edge", "src", "dst", "edge_interactions",
                 "success_rate", "average_return", "q")


def default_teacher(approach: str) -> StrategyName:
    """The teacher strategy an approach uses unless told otherwise.

    TSCL's teacher is Matiisen et al.'s learning-progress teacher; the curriculum
    (``lgts``, ``agts``) has the paper's epsilon-greedy teacher, which the other
    single-task baselines never consult.

    Examples:
        >>> default_teacher("tscl"), default_teacher("lgts")
        ('progress', 'epsilon-greedy')
    """
    return "progress" if approach == "tscl" else "epsilon-greedy"


@dataclass(frozen=True)
class RunConfig:
    """The settings of a training run (stored in ``run.json``; JSON-able values only).

    Attributes:
        env: the Gymnasium id of the labelled environment.
        graph: where the sub-goal graph came from (an llm.json or a .ltlf path).
        approach: one of :data:`APPROACHES`: ``lgts`` (an LLM graph) or ``agts`` (an
            oracle graph) for the teacher over the graph's edges; ``lfs``, ``tscl``,
            ``agrs`` or ``lgrs`` for the single-policy baselines (:mod:`lgts.rl.approaches`).
        env_kwargs: keywords of the environment (``{"size": 7}``).
        domain: the ``--domain`` used to read the graph, if any.
        teacher: the teacher strategy's name; None (the default) picks the approach's
            own: ``progress`` (the learning-progress teacher) for ``tscl``,
            ``epsilon-greedy`` (the paper's) for every other approach. The stored
            config always holds the name.
        teacher_config: other :class:`~lgts.curriculum.TeacherConfig` fields
            (``epsilon``, ``eta``, ...).
        budget: the interactions budget (None: none).
        seed: the run's seed.
        interactions_per_step: ``x``, asked of the student per teacher step.
        horizon: ``T`` of every edge task.
        n_envs: environment copies per edge.
        window: episodes of the success-rate estimate.
        ppo_kwargs: PPO overrides (see :func:`lgts.rl.student.ppo_settings`).
        eval_episodes: K of the final chained evaluation (0: none).
        eval_deterministic: evaluate with the most likely actions.
        checkpoint_every: teacher steps between checkpoints.
        threads: torch's thread count (None: :func:`default_threads`).
        full_horizon: ``T_full`` of the single-policy approaches, the step limit of a
            whole-task episode and the ``T`` of its reward ``1 - 0.9 t / T_full`` (None:
            the environment's own step limit, written here when the run is created).
        shaping: AgRS/LgRS's shaping, ``first-visit`` or ``potential``
            (:mod:`lgts.graphs.shaping`).
        shaping_scale: the shaping reward of entering the goal (``w = scale / D``).
        observe_monitor: show the shaping graph's automaton state to the policy as an
            extra observation channel (AgRS, LgRS, and LFS, which then tracks the
            graph's automaton without shaping).
        tscl_tasks: TSCL's task set, ``edges`` (every edge of the oracle graph) or
            ``appendix`` (each sub-goal node, then the target task).
    """

    env: str
    graph: str
    approach: str = "lgts"
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    domain: str | None = None
    teacher: StrategyName = None  # type: ignore[assignment]  # resolved in __post_init__
    teacher_config: Mapping[str, Any] = field(default_factory=dict)
    budget: int | None = DEFAULT_BUDGET
    seed: int = 0
    interactions_per_step: int = 1000
    horizon: int = DEFAULT_HORIZON
    n_envs: int = 8
    window: int = 100
    ppo_kwargs: Mapping[str, Any] = field(default_factory=dict)
    eval_episodes: int = DEFAULT_EPISODES
    eval_deterministic: bool = False
    checkpoint_every: int = 10
    threads: int | None = None
    full_horizon: int | None = None
    shaping: Shaping = "first-visit"
    shaping_scale: float = 1.0
    observe_monitor: bool = False
    tscl_tasks: TsclTaskSet = "edges"

    def __post_init__(self) -> None:
        if self.approach not in APPROACHES:
            raise UnknownNameError("approach", str(self.approach), APPROACHES)
        if self.teacher is None:
            object.__setattr__(self, "teacher", default_teacher(self.approach))
        if self.teacher not in STRATEGY_NAMES:
            raise UnknownNameError("teacher strategy", str(self.teacher), STRATEGY_NAMES)
        if self.full_horizon is not None:
            check_int("full_horizon", self.full_horizon, low=1)
        if self.shaping not in SHAPING_NAMES:
            raise UnknownNameError("shaping", str(self.shaping), SHAPING_NAMES)
        check_float("shaping_scale", self.shaping_scale, low=0)
        if not isinstance(self.observe_monitor, bool):
            raise InputError(f"observe_monitor must be true or false, got "
                             f"{self.observe_monitor!r}")
        if self.tscl_tasks not in TSCL_TASK_SETS:
            raise UnknownNameError("TSCL task set", str(self.tscl_tasks), TSCL_TASK_SETS)
        for name in ("seed", "eval_episodes"):
            check_int(name, getattr(self, name), low=0)
        for name in ("interactions_per_step", "horizon", "n_envs", "window",
                     "checkpoint_every"):
            check_int(name, getattr(self, name), low=1)
        if self.budget is not None:
            check_int("budget", self.budget, low=0)
        if self.threads is not None:
            check_int("threads", self.threads, low=1)
        for key in self.teacher_config:
            if key in ("budget", "interactions_per_step"):
                raise InputError(f"teacher_config may not set {key!r}: it is a run setting")
        self.teacher_settings()  # validates the values
        check_run_settings(self)  # names, types and bounds (lgts.rl.validate)

    def teacher_settings(self) -> TeacherConfig:
        """The :class:`~lgts.curriculum.TeacherConfig` of the run."""
        return TeacherConfig.from_dict({**self.teacher_config, "budget": self.budget,
                                        "interactions_per_step": self.interactions_per_step})

    def to_dict(self) -> dict[str, Any]:
        """The settings as a JSON-able dict."""
        data = asdict(self)
        for key in ("env_kwargs", "teacher_config", "ppo_kwargs"):
            data[key] = dict(data[key])
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RunConfig:
        """Rebuild the settings; an unknown key is an error."""
        names = [f.name for f in fields(cls)]
        for key in data:
            if key not in names:
                raise UnknownNameError("run setting", key, names)
        return cls(**data)


def load_graph(path: str | os.PathLike[str], domain: str | None = None) -> tuple[SubgoalGraph, str]:
    """The graph of an llm.json (approach ``lgts``) or an LTLf spec (``agts``).

    :func:`lgts.loading.load_graph`'s graph and approach.
    """
    from lgts.loading import load_graph as _load

    loaded = _load(path, domain)
    return loaded.graph, loaded.approach


#: What each approach that reads one kind of graph file is told to use instead.
_OTHER_KIND = {
    "agts": "use --approach lgts for the teacher over an LLM's graph, or pass the domain's "
            "oracle.ltlf",
    "tscl": "use --approach lgrs for shaping from it, or pass the domain's oracle.ltlf",
    "agrs": "use --approach lgrs for shaping from it, or pass the domain's oracle.ltlf",
    "lgts": "use --approach agts for the teacher over its oracle graph",
    "lgrs": "use --approach agrs for shaping from its oracle graph",
}


def check_graph_kind(approach: str, kind: str, path: str | os.PathLike[str]) -> None:
    """Refuse a graph file of the wrong kind for ``approach``.

    ``kind`` is what :func:`load_graph` says the file is: ``lgts`` (an llm.json) or
    ``agts`` (an LTLf spec). AgTS, TSCL and AgRS read an oracle spec, LgTS and LgRS an
    LLM's graph; LFS reads either (only to label the goal). A run of ``agts`` on an
    llm.json would be LgTS under another name, and every report would count it as AgTS.

    Raises:
        InputError: the file is of the other kind.

    Examples:
        >>> check_graph_kind("agts", "agts", "oracle.ltlf")
        >>> check_graph_kind("lgts", "agts", "oracle.ltlf")
        Traceback (most recent call last):
        ...
        lgts.errors.InputError: --approach lgts reads an LLM's graph (an llm.json); \
oracle.ltlf is an LTLf spec (use --approach agts for the teacher over its oracle graph)
    """
    if approach in SPEC_GRAPH_APPROACHES and kind != "agts":
        raise InputError(f"--approach {approach} reads the oracle graph of an LTLf spec; "
                         f"{path} is an LLM proposal ({_OTHER_KIND[approach]})")
    if approach in LLM_GRAPH_APPROACHES and kind != "lgts":
        raise InputError(f"--approach {approach} reads an LLM's graph (an llm.json); {path} "
                         f"is an LTLf spec ({_OTHER_KIND[approach]})")


def policy_file(index: int, edge: Edge) -> str:
    """The file name of an edge's final policy in ``policies/``.

    Examples:
        >>> policy_file(3, ("Holding(Key_1)", "Unlocked(Door)"))
        '03-Holding_Key_1--Unlocked_Door.zip'
    """
    return f"{index:02d}-{_slug(edge[0])}--{_slug(edge[1])}.zip"


def read_run(directory: str | os.PathLike[str]) -> tuple[RunConfig, SubgoalGraph]:
    """The settings and the graph of the run in ``directory`` (its ``run.json``).

    Raises:
        InputError: ``directory`` holds no run.
    """
    directory = Path(directory)
    path = directory / RUN_FILE
    if not path.is_file():
        raise InputError(f"{directory}: not a run directory (no {RUN_FILE})")
    data = read_json(path)
    with reading(path, "run file"):
        if not isinstance(data, dict) or data.get("format") != RUN_FORMAT:
            found = data.get("format") if isinstance(data, dict) else data
            raise InputError(f"not a run file (format {found!r})")
        if not isinstance(data.get("config"), dict):
            raise InputError("'config' must be a table of run settings")
        config = RunConfig.from_dict(data["config"])
        if "graph" not in data:
            raise InputError("no 'graph' (the run's sub-goal graph)")
        graph = SubgoalGraph.from_json(data["graph"], file="key 'graph'")  # reading names path
    return config, graph


def refuse_lost_checkpoint(directory: str | os.PathLike[str]) -> None:
    """Refuse to start a run over when its checkpoint is gone but its progress is not.

    A run without ``checkpoint/state.json`` was killed before its first checkpoint and
    starts over on resume; ``curves.csv`` (written after each ``state.json``) or
    ``result.json`` show that it had one, which starting over would replace.

    Raises:
        DamagedRunFile: ``state.json`` is missing and one of those files is there.
    """
    directory = Path(directory)
    state = directory / CHECKPOINT_DIR / STATE_FILE
    left = [name for name in (CURVES_FILE, RESULT_FILE) if (directory / name).is_file()]
    if not state.is_file() and left:
        hint = (f"; it has finished: lgts evaluate {directory} evaluates its policies again"
                if RESULT_FILE in left else "")
        raise DamagedRunFile(f"{state}: missing, but the run has made progress ("
                             f"{' and '.join(left)}), which starting over would replace: "
                             "restore the checkpoint, or train a new run in another directory"
                             + hint)


def read_stats_for_update(directory: str | os.PathLike[str]) -> dict[str, Any]:
    """A run's ``stats.json``, to be added to and written back (``{}`` if it is absent).

    Read before an evaluation writes anything, so a file that cannot be read stops it
    with nothing written; a readable one that is no JSON object is replaced.
    """
    path = Path(directory) / STATS_FILE
    stats = read_json(path) if path.is_file() else {}
    return stats if isinstance(stats, dict) else {}


def record_evaluation(directory: str | os.PathLike[str], result: dict[str, Any],
                      stats: dict[str, Any], evaluation: Any, chain: list[str],
                      write: bool) -> None:
    """Put a re-evaluation of a finished run into ``result`` (and, with ``write``, its files).

    ``result`` gets the success rates and the chain evaluated; with ``write``,
    ``result.json`` and ``stats.json`` (``stats`` with the evaluation's details) are
    written atomically. The caller holds the run's lock.
    """
    result["success_rate"] = evaluation.success_rate
    result["spec_success_rate"] = evaluation.spec_success_rate
    result[EVALUATED_CHAIN_KEY] = chain
    if write:
        directory = Path(directory)
        write_json(directory / RESULT_FILE, result)
        stats["evaluation"] = evaluation.to_dict()
        write_json(directory / STATS_FILE, stats)


def read_curves(directory: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a run's ``curves.csv``, numbers converted."""
    path = Path(directory) / CURVES_FILE
    if not path.is_file():
        raise InputError(f"{directory}: no {CURVES_FILE} (has the run made a checkpoint?)")
    rows = []
    text = read_text(path, limit=MAX_JSON_BYTES)
    reader = csv.DictReader(io.StringIO(text, newline=""))
    try:
        with reading(path, "curves file"):
            missing = [c for c in CURVE_COLUMNS if c not in (reader.fieldnames or ())]
            if missing:
                raise InputError(f"line 1: missing the column(s) {', '.join(missing)}")
        for row in reader:
            _curve_row(row, f"{path}:{reader.line_num}")
            rows.append(row)
    except csv.Error as err:
        raise InputError(f"{path}:{reader.line_num}: damaged curves file ({err})") from None
    return rows


def _curve_row(row: dict[str, Any], where: str) -> None:
    """Convert the numbers of one ``curves.csv`` row in place; an error names ``where``."""
    with reading(where, "curves row"):
        if None in row.values():  # a short row (a truncated file)
            raise InputError("too few columns")
        for key in ("step", "interactions", "edge_interactions"):
            row[key] = int(row[key])
        for key in ("success_rate", "average_return", "q"):
            row[key] = float(row[key])
        check_float("success_rate", row["success_rate"], low=0, high=1)  # not NaN or inf
        for key in ("average_return", "q"):
            check_float(key, row[key])


class RunSeeds(NamedTuple):
    """The seeds of a run, split from its one seed (numpy ``SeedSequence.spawn``).

    Attributes:
        teacher: the teacher's seed sequence.
        student: the student's integer seed.
        evaluation: the final evaluation's integer seed.
    """

    teacher: np.random.SeedSequence
    student: int
    evaluation: int


def run_seeds(seed: int) -> RunSeeds:
    """Split a run's seed into the teacher's, the student's and the evaluation's.

    Examples:
        >>> run_seeds(0).student == run_seeds(0).student != run_seeds(1).student
        True
    """
    teacher, student, evaluation = np.random.SeedSequence(seed).spawn(3)
    return RunSeeds(teacher, _seed_int(student), _seed_int(evaluation))


def _seed_int(seq: np.random.SeedSequence) -> int:
    return int(seq.generate_state(1)[0] % 2**31)


def env_factory(config: RunConfig) -> Callable[[], Any]:
    """The factory of a run's environment: ``lgts.envs.make`` with its keywords."""
    import lgts.envs

    return functools.partial(lgts.envs.make, config.env, **dict(config.env_kwargs))


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_") or "node"




def platform_record() -> dict[str, Any]:
    """Where a session of a run ran: what decides its floating-point results.

    The same seed gives the same run on one machine; on a CPU with another instruction
    set torch picks other kernels (``torch.backends.cpu.get_cpu_capability()``: AVX2,
    AVX512, ...), the results differ in their last bits and a run drifts apart after a
    few thousand interactions. ``stats.json`` keeps this record of every session
    (``platforms``) so two runs that disagree can be told apart.
    """
    import platform
    import sys

    import gymnasium
    import stable_baselines3
    import torch

    record: dict[str, Any] = {
        "machine": platform.machine(), "system": platform.system(),
        "cpu": _cpu_model() or platform.processor() or "unknown",
        "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "python": sys.version.split()[0], "torch": torch.__version__,
        "numpy": np.__version__, "stable_baselines3": stable_baselines3.__version__,
        "gymnasium": gymnasium.__version__,
    }
    return record


def _cpu_model() -> str | None:
    """The CPU's model name from ``/proc/cpuinfo`` (Linux), or None."""
    try:
        text = Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return None
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() in ("model name", "Processor", "cpu model") and value.strip():
            return value.strip()
    return None


def add_platform(platforms: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``platforms`` (of the sessions so far) with this session's, unless it is among them.

    Examples:
        >>> add_platform([platform_record()]) == [platform_record()]
        True
        >>> len(add_platform([{"cpu": "elsewhere"}, platform_record()]))
        2
    """
    here = platform_record()
    return list(platforms) if here in platforms else [*platforms, here]


def checked_platforms(value: Any) -> list[dict[str, Any]]:
    """A checkpoint's ``platforms`` (absent in older checkpoints: none).

    Raises:
        InputError: not a list of records.
    """
    if value is None:
        return []
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise InputError(f"'platforms' must be a list of platform records, got {value!r:.80}")
    return list(value)
