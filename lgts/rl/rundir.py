"""The layout of a run directory and its settings; imports neither torch nor SB3.

See :mod:`lgts.rl.run` for what each file holds.
"""

from __future__ import annotations

import csv
import os
import re
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from lgts.curriculum.config import DEFAULT_BUDGET, TeacherConfig
from lgts.envs.edge_task import DEFAULT_HORIZON, Edge
from lgts.errors import InputError, UnknownNameError
from lgts.graphs.subgoal import SubgoalGraph
from lgts.io import read_json
from lgts.rl.evaluate import DEFAULT_EPISODES

RUN_FORMAT = "lgts.run/1"
CHECKPOINT_FORMAT = "lgts.checkpoint/1"
RUN_FILE = "run.json"
RESULT_FILE = "result.json"
CURVES_FILE = "curves.csv"
STATS_FILE = "stats.json"
CHECKPOINT_DIR = "checkpoint"
STATE_FILE = "state.json"
POLICIES_DIR = "policies"
#: The columns of ``curves.csv``.
CURVE_COLUMNS = ("step", "interactions", "edge", "src", "dst", "edge_interactions",
                 "success_rate", "average_return", "q")


@dataclass(frozen=True)
class RunConfig:
    """The settings of a training run (stored in ``run.json``; JSON-able values only).

    Attributes:
        env: the Gymnasium id of the labelled environment.
        graph: where the sub-goal graph came from (an llm.json or a .ltlf path).
        approach: ``lgts`` (an LLM graph) or ``agts`` (an oracle graph); free text.
        env_kwargs: keywords of the environment (``{"size": 7}``).
        domain: the ``--domain`` used to read the graph, if any.
        teacher: the teacher strategy's name.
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
    """

    env: str
    graph: str
    approach: str = "lgts"
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    domain: str | None = None
    teacher: str = "epsilon-greedy"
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

    def __post_init__(self) -> None:
        for name in ("seed", "eval_episodes"):
            _check_int(name, getattr(self, name), 0)
        for name in ("interactions_per_step", "horizon", "n_envs", "window",
                     "checkpoint_every"):
            _check_int(name, getattr(self, name), 1)
        if self.budget is not None:
            _check_int("budget", self.budget, 0)
        if self.threads is not None:
            _check_int("threads", self.threads, 1)
        for key in self.teacher_config:
            if key in ("budget", "interactions_per_step"):
                raise InputError(f"teacher_config may not set {key!r}: it is a run setting")
        self.teacher_settings()  # validates the values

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
    if data.get("format") != RUN_FORMAT:
        raise InputError(f"{path}: not a run file (format {data.get('format')!r})")
    config = RunConfig.from_dict(data["config"])
    graph = SubgoalGraph.from_json(data["graph"], file=str(path))
    return config, graph


def read_curves(directory: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a run's ``curves.csv``, numbers converted."""
    path = Path(directory) / CURVES_FILE
    if not path.is_file():
        raise InputError(f"{directory}: no {CURVES_FILE} (has the run made a checkpoint?)")
    rows = []
    with path.open(newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            for key in ("step", "interactions", "edge_interactions"):
                row[key] = int(row[key])
            for key in ("success_rate", "average_return", "q"):
                row[key] = float(row[key])
            rows.append(row)
    return rows


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_") or "node"


def _check_int(name: str, value: Any, low: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool) or value < low:
        raise InputError(f"{name} must be an integer >= {low}, got {value!r}")
