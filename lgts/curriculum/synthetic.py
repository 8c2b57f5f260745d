"""A synthetic student: learning curves of given difficulty instead of RL.

It lets the teacher run in milliseconds, for tests and for comparing teacher
strategies. Each edge ``e`` has a number of *required interactions* ``R_e``: the
probability that an episode of ``e``'s policy succeeds after ``n`` interactions spent
on ``e`` is the logistic

    p_e(n) = 1 / (1 + exp(-(n - R_e) / (width * R_e)))

centred on ``R_e`` (success 0.5 after ``R_e`` interactions, 0.99 after about
``(1 + 4.6 * width) * R_e``). An infeasible edge (``R_e = inf``) never succeeds.
Edges learn independently (no transfer).

Noise: every episode succeeds with probability ``p_e`` (drawn from a seeded numpy
Generator); a successful episode takes ``optimal_steps`` plus a binomial number of
wasted steps that shrinks as ``p_e`` rises, a failed one runs to the horizon ``T``.
Returns follow the paper's reward, ``1 - 0.9 * steps / T`` on success and 0 otherwise,
so the average return is about ``success_rate * (1 - 0.9 * steps / T) < success_rate``.
A ``train`` call runs whole episodes until the interactions asked for are spent, so it
may use a little more. Like the PPO student, it reports the success rate and the
average return of the edge's last ``window`` episodes (100 by default), kept across
calls, so ``lgts simulate`` and ``lgts train`` give the teacher the same ``g``.
"""

from __future__ import annotations

import math
import os
from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from lgts.curriculum.edges import resolve_edge
from lgts.curriculum.student import StudentReport, window_stats
from lgts.errors import InputError, UnknownNameError
from lgts.graphs.subgoal import Edge
from lgts.validate import check_float, check_int

#: Keys a student TOML file may have at the top level.
STUDENT_KEYS = ("default", "horizon", "optimal_steps", "width", "window", "edges")


@dataclass(frozen=True)
class SyntheticPolicy:
    """The policy a :class:`SyntheticStudent` has learned for one edge.

    Attributes:
        edge: the edge.
        interactions: the interactions spent on it.
        success_probability: the probability that one of its episodes succeeds.
    """

    edge: Edge
    interactions: int
    success_probability: float


class SyntheticStudent:
    """A student whose per-edge success follows a logistic learning curve.

    Args:
        required: edge -> required interactions (``math.inf`` for an infeasible edge).
        default: required interactions of every edge not in ``required``.
        horizon: ``T``, the step limit of an episode.
        optimal_steps: the steps a perfect policy takes on every edge.
        width: the logistic's width as a fraction of the required interactions.
        window: the episodes a report averages over (the edge's most recent).
        seed: an int seed or a numpy Generator (used as is).

    Examples:
        >>> s = SyntheticStudent({("a", "b"): 5000}, default=1000, seed=0)
        >>> s.train(("a", "b"), 1000).interactions_used >= 1000
        True
        >>> s.success_probability(("a", "b"), 5000)
        0.5
    """

    def __init__(
        self,
        required: Mapping[Edge, float] | None = None,
        *,
        default: float = 20_000,
        horizon: int = 100,
        optimal_steps: int = 10,
        width: float = 0.1,
        window: int = 100,
        seed: int | np.random.Generator = 0,
    ) -> None:
        _check_required("default", default)
        self.required = {_pair(edge): float(_check_required(f"edge {edge}", value))
                         for edge, value in (required or {}).items()}
        self.default = float(default)
        horizon = check_int("horizon", horizon, low=1)
        optimal_steps = check_int("optimal_steps", optimal_steps, low=1, high=horizon)
        check_float("width", width, low=0, low_open=True)
        check_int("window", window, low=1)
        self.window = int(window)
        self.windows: dict[Edge, deque[tuple[bool, float]]] = {}
        self.horizon = int(horizon)
        self.optimal_steps = int(optimal_steps)
        self.width = float(width)
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self.spent: dict[Edge, int] = {}

    # -- the learning curve ----------------------------------------------------------
    def required_interactions(self, edge: Edge) -> float:
        """The required interactions of ``edge`` (``inf`` when infeasible)."""
        return self.required.get(_pair(edge), self.default)

    def success_probability(self, edge: Edge, interactions: float | None = None) -> float:
        """The success probability of ``edge``'s policy after ``interactions`` on it.

        Args:
            edge: the edge.
            interactions: interactions spent on the edge; by default those spent so far.
        """
        n = self.spent.get(_pair(edge), 0) if interactions is None else interactions
        r = self.required_interactions(edge)
        if math.isinf(r):
            return 0.0
        z = (n - r) / (self.width * r)
        return float(1.0 / (1.0 + math.exp(-z))) if z > -700 else 0.0

    # -- the Student protocol ------------------------------------------------------
    def train(self, edge: Edge, interactions: int) -> StudentReport:
        """Run whole episodes of ``edge`` until ``interactions`` steps are spent."""
        edge = _pair(edge)
        check_int("interactions", interactions, low=1)
        before = self.spent.get(edge, 0)
        p = self.success_probability(edge, before + interactions / 2)
        horizon, best = self.horizon, self.optimal_steps
        # Every episode takes at least `best` steps, so this many always suffice.
        count = interactions // best + 1
        success = self.rng.random(count) < p
        wasted = self.rng.binomial(horizon - best, 0.5 * (1.0 - p), size=count)
        lengths = np.where(success, best + wasted, horizon)
        total = np.cumsum(lengths)
        episodes = int(np.searchsorted(total, interactions)) + 1
        success, lengths = success[:episodes], lengths[:episodes]
        returns = np.where(success, 1.0 - 0.9 * lengths / horizon, 0.0)
        used = int(total[episodes - 1])
        self.spent[edge] = before + used
        window = self.windows.setdefault(edge, deque(maxlen=self.window))
        window.extend(zip(success.tolist(), returns.tolist()))
        rate, ret, se = window_stats(window)
        return StudentReport(average_return=ret, success_rate=rate, interactions_used=used,
                             return_stderr=se)

    def policy(self, edge: Edge) -> SyntheticPolicy:
        """The policy of ``edge`` as learned so far."""
        edge = _pair(edge)
        return SyntheticPolicy(edge, self.spent.get(edge, 0), self.success_probability(edge))

    def state_dict(self) -> dict[str, Any]:
        """The interactions spent per edge and the RNG state, JSON-able."""
        return {
            "spent": [[src, dst, n] for (src, dst), n in self.spent.items()],
            "windows": [[src, dst, [[bool(ok), r] for ok, r in window]]
                        for (src, dst), window in self.windows.items()],
            "rng": self.rng.bit_generator.state,
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore what :meth:`state_dict` returned."""
        self.spent = {(str(src), str(dst)): int(n) for src, dst, n in state["spent"]}
        self.windows = {
            (str(src), str(dst)): deque(((bool(ok), float(r)) for ok, r in items),
                                        maxlen=self.window)
            for src, dst, items in state.get("windows", [])
        }
        self.rng.bit_generator.state = state["rng"]


def load_student(
    path: str | os.PathLike[str],
    edges: Iterable[Edge] | None = None,
    *,
    seed: int | np.random.Generator = 0,
) -> SyntheticStudent:
    """Build a :class:`SyntheticStudent` from a student TOML file.

    The file has a top-level ``default`` (required interactions of every edge not
    listed), optional ``horizon``, ``optimal_steps``, ``width`` and ``window``, and a table
    ``[edges]`` of ``"SRC -> DST" = interactions`` lines (``inf`` for an infeasible edge)::

        default = 20000
        [edges]
        "Holding(Key_1) -> Unlocked(Door)" = 400000
        "At(OutsideRoom) -> Unlocked(Door)" = inf

    Args:
        path: the TOML file.
        edges: the graph's edges; when given, every edge named in the file must be one
            of them (an unknown name is an error with did-you-mean).
        seed: the student's seed or Generator.

    Raises:
        InputError: malformed file or value; UnknownNameError for an unknown key or edge.
    """
    from lgts.io import read_toml

    data = read_toml(path)
    where = str(path)
    for key in data:
        if key not in STUDENT_KEYS:
            raise UnknownNameError("student setting", key, STUDENT_KEYS, where=where)
    if "default" not in data:
        raise InputError(f"{where}: missing the top-level 'default' (required interactions)")
    table = data.get("edges", {})
    if not isinstance(table, dict):
        raise InputError(f"{where}: 'edges' must be a table of \"SRC -> DST\" = interactions")
    known = list(edges) if edges is not None else None
    required: dict[Edge, float] = {}
    for text, value in table.items():
        if known is not None:
            edge = resolve_edge(text, known, where=where)
        else:
            parts = [part.strip() for part in text.split("->")]
            if len(parts) != 2:
                raise InputError(f"{where}: edge {text!r} must have the form 'SRC -> DST'")
            edge = (parts[0], parts[1])
        required[edge] = _check_required(f"{where}: edge {text!r}", value)
    options: dict[str, Any] = {}
    for key in ("horizon", "optimal_steps", "width", "window"):
        if key in data:
            options[key] = data[key]
    default = _check_required(f"{where}: default", data["default"])
    try:
        return SyntheticStudent(required, default=default, seed=seed, **options)
    except InputError as err:
        raise InputError(f"{where}: {err}") from None


def _check_required(what: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value) \
            or value <= 0:
        raise InputError(
            f"{what}: required interactions must be a positive number or inf; got {value!r}"
        )
    return float(value)


def _pair(edge: Sequence[str]) -> Edge:
    """An edge given as any pair (a JSON list, say) as the tuple the dicts are keyed by."""
    return (edge[0], edge[1])
