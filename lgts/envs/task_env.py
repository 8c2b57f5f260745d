"""The MDPs of the single-policy approaches: the whole task (LFS, AgRS, LgRS) and TSCL's tasks.

:class:`TaskEnv` wraps a labelled environment (``info["propositions"]`` on every reset
and step) and a list of :class:`Task` s, each judged by a monitor built from a formula
(:class:`~lgts.graphs.monitor.TaskMonitor`, or an edge's
:class:`~lgts.graphs.monitor.EdgeMonitor`). Every episode starts from the wrapped
environment's own reset (no chaining) and plays the task chosen by :meth:`TaskEnv.set_task`
when it started; the label of the reset state is not read, as for the edge tasks.

- **LFS** (learning from scratch): one task, the whole task
  ``F(goal) & G(!avoid)`` of the graph (:func:`whole_task`).
- **AgRS / LgRS**: the same task plus a :class:`~lgts.graphs.shaping.GraphShaping` of
  the oracle graph (AgRS) or of the LLM's graph (LgRS), added to every step's reward.
- **TSCL**: the tasks of :func:`edge_tasks` (every edge of the oracle graph, each
  judged by its edge monitor from the environment's reset) or :func:`node_tasks`
  (the appendix's: reach each sub-goal node while avoiding, and the target task), one
  shared policy told which task it is on by a task channel in the observation.

Observation channels (each a constant ``uint8`` plane appended to the ``(W, H, C)``
grid): ``task_channel`` adds ``task index + 1``; ``observe_monitor`` adds
``automaton state + 1`` of the shaping graph's automaton (off by default: the policy
then sees the grid alone, as LFS's does).

Rewards: ``1 - 0.9 * steps / T_full`` on the step the task's monitor accepts, plus the
shaping reward of each step when there is a shaping. ``info`` carries ``task`` (the
episode's task index) and ``is_success`` on every step, ``outcome`` and
``task_return`` (the unshaped return) on the last. Episodes end on success, on the
monitor's rejection (the avoid condition, or a sibling for an edge task), when the
wrapped environment ends, and are truncated after ``T_full`` steps (``horizon``).

Every step is counted by one :class:`~lgts.envs.edge_task.InteractionCounter` shared by
the copies of a vectorised environment.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lgts.curriculum.student import paper_return
from lgts.envs.edge_task import InteractionCounter, TaskEnvBase
from lgts.envs.labelling import PROPOSITIONS
from lgts.errors import InputError, UnknownNameError
from lgts.graphs.monitor import (
    ENDED,
    SUCCESS,
    TIMEOUT,
    EdgeMonitor,
    TaskMonitor,
)
from lgts.graphs.shaping import GraphShaping
from lgts.graphs.subgoal import SubgoalGraph, edge_name
from lgts.logic import formula as F
from lgts.names import TSCL_TASK_SETS, TsclTaskSet
from lgts.validate import check_int

__all__ = ["TSCL_TASK_SETS", "FormulaMonitor", "Task", "TaskEnv", "edge_tasks",
           "env_step_limit", "node_tasks", "tscl_tasks", "whole_task"]



class FormulaMonitor(TaskMonitor):
    """A task judged by the DFA of a formula: the same interface as an ``EdgeMonitor``.

    :meth:`step` returns ``success`` once the DFA accepts, ``avoid`` (the letter
    satisfies ``avoid``) or ``sibling`` (any other rejection) once it cannot accept any
    more, else None (:class:`~lgts.graphs.monitor.TaskMonitor`).

    Args:
        formula: the task.
        avoid: the avoid condition (to name a rejection).
    """

    def __init__(self, formula: F.Formula, avoid: F.Formula = F.FALSE) -> None:
        super().__init__(formula, avoid)


@dataclass
class Task:
    """One task of a :class:`TaskEnv`.

    Attributes:
        name: how results name it (``src -> dst`` for an edge task).
        src: the graph node it is named after leaving (episodes start from the
            environment's reset all the same).
        dst: the node it reaches.
        monitor: decides the episode (``reset()``, ``step(letter) -> outcome``).
        goal: whether reaching ``dst`` is doing the whole task (a goal task).
    """

    name: str
    src: str
    dst: str
    monitor: Any
    goal: bool = False


def whole_task(graph: SubgoalGraph) -> Task:
    """The whole task of a graph: ``F(goal label) & G(!avoid)``, from start to goal."""
    formula = F.And(F.Eventually(graph.labels[graph.goal]), F.Always(F.Not(graph.avoid)))
    return Task(edge_name((graph.start, graph.goal)), graph.start, graph.goal,
                 FormulaMonitor(formula, graph.avoid), True)


def edge_tasks(graph: SubgoalGraph) -> list[Task]:
    """TSCL's tasks (the paper's choice): every edge's task, played from the reset.

    Each is judged by the edge's :class:`~lgts.graphs.monitor.EdgeMonitor` (reach the
    edge's target, never a sibling of its source's successors, never the avoid
    condition); the tasks of the edges into the goal are the goal tasks.
    """
    return [Task(edge_name((s, d)), s, d, EdgeMonitor(graph, (s, d)), d == graph.goal)
            for s, d in graph.edges]


def node_tasks(graph: SubgoalGraph, target: F.Formula | None = None) -> list[Task]:
    """TSCL's appendix tasks: reach each sub-goal node, avoiding; then the target task.

    For the DoorKey oracle graph: Key_1, Key_2, Door (``F(label) & G(!avoid)``) and the
    target task (``target``, the oracle spec, when given, else the whole task).
    """
    tasks = []
    never = F.Always(F.Not(graph.avoid))
    for node in graph.topological_order():
        if node in (graph.start, graph.goal):
            continue
        formula = F.And(F.Eventually(graph.labels[node]), never)
        tasks.append(Task(node, graph.start, node, FormulaMonitor(formula, graph.avoid),
                           False))
    if target is None:
        tasks.append(whole_task(graph))
    else:
        tasks.append(Task("target", graph.start, graph.goal,
                           FormulaMonitor(target, graph.avoid), True))
    return tasks


def tscl_tasks(graph: SubgoalGraph, which: TsclTaskSet = "edges",
               target: F.Formula | None = None) -> list[Task]:
    """The TSCL task set named ``which`` (:data:`TSCL_TASK_SETS`)."""
    if which == "edges":
        return edge_tasks(graph)
    if which == "appendix":
        return node_tasks(graph, target)
    raise UnknownNameError("TSCL task set", str(which), TSCL_TASK_SETS)


def env_step_limit(env: gym.Env) -> int | None:
    """The environment's own episode step limit (Minigrid's ``max_steps``, else the spec's)."""
    limit = getattr(env.unwrapped, "max_steps", None)
    if limit is None and env.spec is not None:
        limit = env.spec.max_episode_steps
    return None if limit is None else int(limit)


class TaskEnv(TaskEnvBase):
    """Tasks played from the environment's reset, with optional shaping and channels.

    See the module docstring for the rewards, termination and observation channels.

    Args:
        env: the labelled environment.
        tasks: the tasks (one for LFS, AgRS and LgRS).
        horizon: ``T_full``, the step limit of an episode (and the reward's ``T``).
        counter: the shared interaction counter (a new one when None).
        task_channel: add the task channel (TSCL).
        shaping: the graph shaping whose reward is added (AgRS, LgRS), or whose state
            the monitor channel shows.
        observe_monitor: add the shaping automaton's state as a channel.

    Examples:
        >>> import lgts.envs
        >>> from lgts.graphs import SubgoalGraph
        >>> g = SubgoalGraph.from_paths([["At(OutsideRoom)", "Holding(Key_2)"]], avoid="At(Lava)")
        >>> env = TaskEnv(lgts.envs.make("LgTS-DoorKey-v0", size=7), [whole_task(g)],
        ...               horizon=490)
        >>> obs, info = env.reset(seed=0)
        >>> obs.shape, info["task"]
        ((7, 7, 3), 0)
    """

    def __init__(
        self,
        env: gym.Env,
        tasks: Sequence[Task],
        *,
        horizon: int,
        counter: InteractionCounter | None = None,
        task_channel: bool = False,
        shaping: GraphShaping | None = None,
        observe_monitor: bool = False,
    ) -> None:
        horizon = check_int("horizon", horizon, low=1)
        if not tasks:
            raise InputError("a TaskEnv needs at least one task")
        if observe_monitor and shaping is None:
            raise InputError("observe_monitor needs a shaping (its automaton is observed)")
        self._wrap(env, counter)
        self.tasks = list(tasks)
        self.horizon = int(horizon)
        self.task_channel = bool(task_channel)
        self.shaping = shaping
        self.observe_monitor = bool(observe_monitor)
        base = env.observation_space
        if not isinstance(base, spaces.Box) or len(base.shape) != 3:
            raise InputError(f"a TaskEnv needs a (W, H, C) grid observation, got {base}")
        extra = int(self.task_channel) + int(self.observe_monitor)
        if extra:
            w, h, c = base.shape
            self.observation_space = spaces.Box(0, 255, (w, h, c + extra), np.uint8)
        else:
            self.observation_space = base
        self.next_task = 0
        self.task = 0
        self.steps = 0
        self.shaped_return = 0.0

    def set_task(self, index: int) -> None:
        """Play task ``index`` from the next reset on."""
        self.next_task = check_int("task index", index, low=0, high=len(self.tasks) - 1)

    def _observe(self, observation: np.ndarray) -> np.ndarray:
        planes = []
        if self.task_channel:
            planes.append(self.task + 1)
        if self.observe_monitor:
            assert self.shaping is not None
            planes.append(self.shaping.state + 1)
        if not planes:
            return observation
        w, h, _ = observation.shape
        extra = np.empty((w, h, len(planes)), dtype=np.uint8)
        for i, value in enumerate(planes):
            extra[:, :, i] = min(int(value), 255)
        return np.concatenate([observation, extra], axis=2)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the environment and start the task chosen by :meth:`set_task`."""
        super().reset(seed=seed)
        self.task = self.next_task
        observation, info = self.env.reset(seed=seed, options=options)
        self.tasks[self.task].monitor.reset()
        if self.shaping is not None:
            self.shaping.reset()
        self.steps = 0
        self.shaped_return = 0.0
        info = dict(info)
        info["task"] = self.task
        return self._observe(observation), info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the environment once and read the label reached."""
        observation, _, terminated, truncated, info = self.env.step(action)
        self.counter.count += 1
        self.steps = steps = self.steps + 1
        letter = info[PROPOSITIONS]
        outcome = self.tasks[self.task].monitor.step(letter)
        reward = 0.0 if self.shaping is None else float(self.shaping.step(letter))
        if outcome is None:
            if terminated:
                outcome = ENDED
            elif truncated or steps >= self.horizon:
                outcome = TIMEOUT
        if outcome is not None:
            info["outcome"] = outcome
            task_return = paper_return(steps, self.horizon) if outcome == SUCCESS else 0.0
            reward += task_return
            info["task_return"] = task_return
            terminated = outcome != TIMEOUT
            truncated = outcome == TIMEOUT
        self.shaped_return += reward
        info["is_success"] = outcome == SUCCESS
        info["task"] = self.task
        return self._observe(observation), reward, terminated, truncated, info

    # -- pickling (checkpoints): without the shared counter ----------------------------
    def attach(self, counter: InteractionCounter) -> None:
        """Give an unpickled environment its interaction counter back."""
        self.counter = counter
