"""Chained evaluation: run the learned policies of a start-to-goal path from the start state.

The quantity of the paper's tables: the fraction of ``K`` episodes in which the chain
of edge policies, each run under its edge task's rules (its edge monitor: success on its
target, failure on a sibling or the avoid condition, at most ``T`` steps), takes the
agent from the environment's initial state to the goal node (``success_rate``).

A formal measure beside it: the fraction of those episodes whose whole label trace,
the reset's letter first, the oracle spec's DFA accepts (``spec_success_rate``: goal
reached, avoid condition never met).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from lgts.envs.edge_task import (
    DEFAULT_HORIZON,
    ChainPolicy,
    Edge,
    InteractionCounter,
    run_chain,
)
from lgts.envs.labelling import PROPOSITIONS
from lgts.errors import InputError
from lgts.graphs.monitor import EdgeMonitor, Monitor
from lgts.graphs.subgoal import SubgoalGraph, edge_name
from lgts.logic.formula import Formula
from lgts.validate import check_int

#: The default number of evaluation episodes (K).
DEFAULT_EPISODES = 100


@dataclass(frozen=True)
class ChainEvaluation:
    """The outcome of a chained evaluation.

    Attributes:
        episodes: the episodes run (K).
        successes: those that reached the goal.
        interactions: the environment steps the evaluation took (not training).
        failures: ``"src -> dst: outcome"`` -> count, for the episodes that failed.
        seed: the seed of the first reset and of the policies' sampling.
        deterministic: whether the policies took their most likely actions.
        spec_successes: the episodes whose label trace the oracle spec's DFA accepts
            (None when no spec was given).
    """

    episodes: int
    successes: int
    interactions: int
    failures: dict[str, int] = field(default_factory=dict)
    seed: int | None = None
    deterministic: bool = False
    spec_successes: int | None = None

    @property
    def success_rate(self) -> float:
        """``successes / episodes``."""
        return self.successes / self.episodes if self.episodes else 0.0

    @property
    def spec_success_rate(self) -> float | None:
        """``spec_successes / episodes`` (None without a spec)."""
        if self.spec_successes is None:
            return None
        return self.spec_successes / self.episodes if self.episodes else 0.0

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able dict (``success_rate`` and ``spec_success_rate`` included)."""
        return {"episodes": self.episodes, "successes": self.successes,
                "success_rate": self.success_rate, "spec_successes": self.spec_successes,
                "spec_success_rate": self.spec_success_rate,
                "interactions": self.interactions,
                "failures": dict(self.failures), "seed": self.seed,
                "deterministic": self.deterministic}


def budget_chain(graph: SubgoalGraph, success: Mapping[Edge, float | None], *,
                 to: str | None = None) -> list[str] | None:
    """The path a curriculum run that did not converge is evaluated on.

    Such a run has no learned chain, but it has policies: the edges it trained, each
    with the success rate its policy last reported in training (``success``; None or
    absent: never trained, no policy). Of the start-to-goal paths of ``graph`` whose
    every edge has a policy, the one whose product of those rates is highest (the
    chained success if edges succeeded independently), and of equal products the first
    of :meth:`SubgoalGraph.paths`. None when every path has an edge without a policy:
    then no agent can be put together for the task. ``to``: the same over the paths from
    the start to that node instead of the goal (``lgts evaluate --to``).

    Examples:
        >>> from lgts.graphs import SubgoalGraph
        >>> g = SubgoalGraph.from_paths([["s", "a", "t"], ["s", "b", "t"]])
        >>> budget_chain(g, {("s", "a"): 1.0, ("a", "t"): 0.2, ("s", "b"): 0.5,
        ...                  ("b", "t"): 0.5})
        ['s', 'b', 't']
        >>> budget_chain(g, {("s", "a"): 1.0, ("s", "b"): 0.5}) is None
        True
    """
    best: list[str] | None = None
    best_score = -1.0
    for path in graph.paths(to):
        score = 1.0
        for edge in zip(path, path[1:]):
            rate = success.get(edge)
            if rate is None:
                break
            score *= rate
        else:
            if score > best_score:
                best, best_score = path, score
    return best


def evaluate_chain(
    env: gym.Env | Callable[[], gym.Env],
    graph: SubgoalGraph,
    chain: Sequence[str],
    policies: Mapping[Edge, ChainPolicy],
    *,
    episodes: int = DEFAULT_EPISODES,
    horizon: int = DEFAULT_HORIZON,
    seed: int | None = 0,
    spec: Formula | Monitor | None = None,
    partial: bool = False,
) -> ChainEvaluation:
    """Run the chain's policies from the initial state ``episodes`` times.

    Args:
        env: a labelled environment, or a function making one.
        graph: the sub-goal graph.
        chain: the nodes of a path from the start to the goal (``result.chain``).
        policies: a chain policy for each edge of the chain.
        episodes: K.
        horizon: ``T``, the step limit of each edge.
        seed: seeds the first reset and the policies' sampling (None: unseeded).
        spec: the oracle spec (or its monitor); when given, each episode's label trace
            (the reset's letter, then every step's) is checked against it.
        partial: the chain may end before the goal (a success reaches its last node).

    Returns:
        The :class:`ChainEvaluation`.

    Raises:
        InputError: the chain is not a start-to-goal path of the graph (with
            ``partial``: a path from the start), or a policy is missing.
    """
    chain = list(chain)
    if not chain or chain[0] != graph.start or (chain[-1] != graph.goal and not partial):
        to = "" if partial else f" to the goal {graph.goal!r}"
        raise InputError(f"the chain must lead from the start {graph.start!r}{to}; "
                         f"got {chain}")
    check_int("episodes", episodes, low=1)
    path = list(zip(chain, chain[1:]))
    monitors = {edge: EdgeMonitor(graph, edge) for edge in path}
    oracle = spec if isinstance(spec, Monitor) or spec is None else Monitor(spec)
    missing = [edge_name(edge) for edge in path if edge not in policies]
    if missing:
        raise InputError(f"no policy for the chain's edges {missing}")
    if not isinstance(env, gym.Env):
        env = env()
    rng = np.random.default_rng(seed)
    counter = InteractionCounter()
    successes = 0
    spec_successes = 0
    failures: dict[str, int] = {}
    deterministic = all(getattr(policies[e], "deterministic", False) for e in path)
    for episode in range(episodes):
        observation, info = env.reset(seed=seed if episode == 0 else None)
        trace = None if oracle is None else [info[PROPOSITIONS]]
        run = run_chain(env, path, policies, monitors, observation, info, horizon=horizon,
                        rng=rng, counter=counter, trace=trace)
        if oracle is not None and trace is not None and oracle.accepts(trace):
            spec_successes += 1
        if run.success:
            successes += 1
        else:
            assert run.failed_edge is not None
            key = f"{edge_name(run.failed_edge)}: {run.outcome}"
            failures[key] = failures.get(key, 0) + 1
    return ChainEvaluation(episodes, successes, counter.count, failures, seed, deterministic,
                           None if oracle is None else spec_successes)
