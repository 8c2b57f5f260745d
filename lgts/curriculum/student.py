"""What the teacher needs from a student: the :class:`Student` protocol and its report.

A student learns one policy per edge of the sub-goal graph. The teacher only ever
calls :meth:`Student.train` and, at the end, :meth:`Student.policy`; a student that
can be checkpointed also offers ``state_dict()`` / ``load_state_dict(state)``, whose
state must be JSON-able (a student with large weights saves them itself and returns
their paths).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from lgts.graphs.subgoal import Edge
from lgts.validate import check_float, check_int


@dataclass(frozen=True)
class StudentReport:
    """What a student reports after training on one edge for a while.

    Both students (PPO and synthetic) report ``g`` and the success rate over the same
    episodes: the edge's last ``window`` episodes (100 by default), kept across train
    calls.

    Attributes:
        average_return: the average return of the edge's last ``window`` episodes (the
            teacher's ``g``); with the paper's reward it lies in [0, 1].
        success_rate: the fraction of those episodes that reached the edge's target
            (the policy's success rate, compared with ``eta``).
        interactions_used: the environment interactions actually spent; may differ
            from the number asked for (rollouts come in whole batches).
        return_stderr: the standard error of ``average_return`` (sample standard
            deviation over the square root of the episode count), or None; the robust
            convergence test reads it.
    """

    average_return: float
    success_rate: float
    interactions_used: int
    return_stderr: float | None = None

    def __post_init__(self) -> None:
        ret, rate, used = self.average_return, self.success_rate, self.interactions_used
        ret = check_float("StudentReport.average_return", ret)
        rate = check_float("StudentReport.success_rate", rate, low=0, high=1)
        check_int("StudentReport.interactions_used", used, low=1)
        object.__setattr__(self, "average_return", ret)
        object.__setattr__(self, "success_rate", rate)
        se = self.return_stderr
        if se is not None:
            se = check_float("StudentReport.return_stderr", se, low=0)
            object.__setattr__(self, "return_stderr", se)


@runtime_checkable
class Student(Protocol):
    """A learner with one policy per edge, driven by the teacher.

    Optional methods, used when present: ``state_dict() -> dict`` (JSON-able) and
    ``load_state_dict(state: dict) -> None``.
    """

    def train(self, edge: Edge, interactions: int) -> StudentReport:
        """Train the policy of ``edge`` for about ``interactions`` environment steps."""
        ...

    def policy(self, edge: Edge) -> Any:
        """The current policy of ``edge`` (whatever the student's policies are)."""
        ...


def window_stats(window: Iterable[tuple[bool, float]]) -> tuple[float, float, float | None]:
    """Success rate, average return and its standard error over ``(success, return)`` pairs.

    The standard error is None with fewer than two episodes.

    Examples:
        >>> window_stats([(True, 0.9), (False, 0.0)])
        (0.5, 0.45, 0.45)
        >>> window_stats([])
        (0.0, 0.0, None)
    """
    items = list(window)
    if not items:
        return 0.0, 0.0, None
    n = len(items)
    rate = sum(1 for s, _ in items if s) / n
    mean = sum(r for _, r in items) / n
    if n < 2:
        return rate, mean, None
    var = sum((r - mean) ** 2 for _, r in items) / (n - 1)
    return rate, mean, math.sqrt(var / n)


def paper_return(steps: int | float, horizon: int | float, success: bool = True) -> float:
    """The paper's episode return: ``1 - 0.9 * steps / T`` on success, 0 otherwise.

    Args:
        steps: the steps the episode took.
        horizon: ``T``, the episode step limit.
        success: whether the episode reached the edge's target.

    Examples:
        >>> paper_return(10, 100)
        0.91
        >>> paper_return(100, 100, success=False)
        0.0
    """
    if not success:
        return 0.0
    return 1.0 - 0.9 * float(steps) / float(horizon)
