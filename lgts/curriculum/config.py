"""The teacher's hyper-parameters, with where each default comes from."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

from lgts.errors import InputError
from lgts.validate import check_float, check_int

#: The default budget of interactions of ``lgts simulate`` and ``lgts train``: a run
#: without one never ends when every path to the goal has an infeasible edge.
DEFAULT_BUDGET = 10_000_000
#: The convergence tests (:attr:`TeacherConfig.convergence`).
CONVERGENCE_TESTS = ("paper", "robust")
#: The named initial Q values of a newly activated edge (:attr:`TeacherConfig.q_init`).
Q_INIT_NAMES = ("zero", "max")


@dataclass(frozen=True)
class TeacherConfig:
    """Hyper-parameters of the LgTS teacher (Algorithm 1) and of the other strategies.

    Sources of the defaults: Shukla et al., "LgTS: Dynamic Task Sampling using
    LLM-generated sub-goals for Reinforcement Learning Agents" (AAMAS 2024), whose
    appendix runs an epsilon-greedy teacher with a success threshold eta; the paper
    gives no values for epsilon, alpha, mu and x, so 0.1, 0.1, 0.001 and 1000 are ours
    (we found no better documented values). The strategy-specific fields, the robust
    convergence test and ``q_init`` are ours too and say so.

    Attributes:
        epsilon: exploration rate of the epsilon-greedy teacher (LgTS appendix:
            epsilon-greedy; value 0.1 ours). Also the exploration rate of
            the learning-progress teacher, as in Matiisen et al.'s epsilon-greedy
            TSCL variant.
        alpha: step size of the teacher's Q update
            ``Q[e] <- alpha * g + (1 - alpha) * Q[e]`` (Algorithm 1; 0.1 ours).
        eta: success-rate threshold of convergence (paper: 0.9).
        mu: convergence threshold on the change of the student's average return
            between two consecutive teacher steps on the same edge (0.001 ours).
        interactions_per_step: ``x`` of Algorithm 1, the environment interactions the
            student trains for each time the teacher samples a task (1000 ours). A
            student may spend more: the PPO student trains whole rollouts.
        budget: stop once this many interactions have been spent in total (None: no
            budget); the result then says ``converged: false``.
        ucb_c: the UCB1 exploration constant; the bonus is
            ``ucb_c * sqrt(ln N / n_e)``, and ``sqrt(2)`` is UCB1 proper
            (Auer, Cesa-Bianchi and Fischer 2002).
        thompson_discount: discount of the Beta posterior counts of the Thompson
            teacher per observation of that task (1.0: none). Ours: 0.95 lets the
            posterior follow a success rate that rises while the student learns
            (discounted Thompson sampling, Raj and Kalyani 2017).
        progress_window: how many of a task's most recent returns the
            learning-progress teacher fits its slope on (Matiisen et al.'s "Window"
            teacher keeps the K most recent scores; K = 10 is ours).
        convergence: the convergence test. ``paper``: success rate >= eta and
            ``|g - g_prev| < mu`` between two consecutive steps on the edge (Algorithm
            1 as written). ``robust`` (ours): success rate >= eta and
            ``|g - g_prev| < max(mu, 2 * SE)``, with SE the standard error of that
            difference as the student reports it (``StudentReport.return_stderr``);
            it tells a return that still moves from the noise of two finite
            estimates. Students that report no standard error get the paper's test.
        q_init: the Q value of an edge when it becomes active. ``zero`` (the paper's),
            ``max`` (ours: the largest Q among the edges active at that moment, 0 when
            there is none, so a new edge is not starved by edges whose Q has grown), or
            a number.
    """

    epsilon: float = 0.1
    alpha: float = 0.1
    eta: float = 0.9
    mu: float = 0.001
    interactions_per_step: int = 1000
    budget: int | None = None
    ucb_c: float = math.sqrt(2.0)
    thompson_discount: float = 0.95
    progress_window: int = 10
    convergence: str = "paper"
    q_init: str | float = "zero"

    def __post_init__(self) -> None:
        for name in ("epsilon", "alpha", "eta"):
            check_float(f"TeacherConfig.{name}", getattr(self, name), low=0, high=1)
        check_float("TeacherConfig.mu", self.mu, low=0)
        check_int("TeacherConfig.interactions_per_step", self.interactions_per_step, low=1)
        if self.budget is not None:
            check_int("TeacherConfig.budget", self.budget, low=0)
        check_float("TeacherConfig.ucb_c", self.ucb_c, low=0)
        check_float("TeacherConfig.thompson_discount", self.thompson_discount, low=0, high=1,
                    low_open=True)
        check_int("TeacherConfig.progress_window", self.progress_window, low=2)
        if self.convergence not in CONVERGENCE_TESTS:
            from lgts.errors import UnknownNameError

            raise UnknownNameError("convergence test", str(self.convergence),
                                   CONVERGENCE_TESTS)
        q_init = self.q_init
        if isinstance(q_init, str):
            if q_init not in Q_INIT_NAMES:
                try:
                    number = float(q_init)
                except ValueError:
                    from lgts.errors import UnknownNameError

                    raise UnknownNameError("q_init", q_init, Q_INIT_NAMES) from None
                object.__setattr__(self, "q_init", number)
        elif isinstance(q_init, bool) or not isinstance(q_init, (int, float)) \
                or not math.isfinite(q_init):
            raise InputError(f"TeacherConfig.q_init must be 'zero', 'max' or a finite number; "
                             f"got {q_init!r}")
        else:
            object.__setattr__(self, "q_init", float(q_init))
        if isinstance(self.q_init, float) and not math.isfinite(self.q_init):
            raise InputError(f"TeacherConfig.q_init must be finite; got {self.q_init!r}")

    def initial_q(self, active_q: list[float]) -> float:
        """The Q value of an edge activated while the active edges have ``active_q``.

        Examples:
            >>> TeacherConfig().initial_q([0.4]), TeacherConfig(q_init="max").initial_q([0.4])
            (0.0, 0.4)
        """
        if self.q_init == "zero":
            return 0.0
        if self.q_init == "max":
            finite = [q for q in active_q if math.isfinite(q)]
            return max(finite) if finite else 0.0
        return float(self.q_init)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a JSON-able dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TeacherConfig:
        """Build a config from :meth:`to_dict` output; unknown keys are an error."""
        from lgts.errors import UnknownNameError

        names = [f.name for f in fields(cls)]
        for key in data:
            if key not in names:
                raise UnknownNameError("teacher setting", key, names)
        return cls(**data)
