"""Monitors: DFAs compiled once and stepped one letter at a time.

Every approach judges its episodes with these, so the reach-avoid formula of an edge
(:meth:`SubgoalGraph.edge_task`) is what decides when an edge episode succeeds or
fails, and the oracle spec's DFA is what decides whether a whole episode satisfied the
task:

- :class:`Monitor` steps a DFA over a label trace; a prefix's verdict is ``accept``
  (the prefix is accepted), ``reject`` (no extension is: a dead state) or None (not
  decided yet). Successors are cached per state and letter, so after the first few
  episodes a step is one dictionary lookup.
- :class:`TaskMonitor` is the monitor of one task formula. An episode ends at the
  first decided prefix: :data:`SUCCESS` on ``accept``, :data:`AVOID` or
  :data:`SIBLING` on ``reject`` (which of the two, by the letter that decided it).
- :class:`EdgeMonitor` is the task monitor of one edge task.

The label of the state an episode starts in is not read: an edge episode starts in its
source's state, reached by the environment's reset or by the chained policies.

Monitors pickle as the formula (or graph) they were built from and compile again when
unpickled (checkpoints hold environments that hold monitors).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from lgts.errors import InputError
from lgts.logic import formula as F
from lgts.logic.semantics import evaluate

if TYPE_CHECKING:
    from lgts.automata import Automaton
    from lgts.graphs.subgoal import Edge, SubgoalGraph

__all__ = [
    "ACCEPT", "AVOID", "ENDED", "EdgeMonitor", "Monitor", "OUTCOMES", "REJECT", "SIBLING",
    "SUCCESS", "TIMEOUT", "TaskMonitor", "check_edge",
]

#: Verdicts of a prefix.
ACCEPT = "accept"
REJECT = "reject"

#: Outcomes of an edge episode (``info["outcome"]`` on its last step).
SUCCESS = "success"  #: the edge task's DFA accepted: the target was reached
SIBLING = "sibling"  #: rejected on a letter that counts for another successor
AVOID = "avoid"  #: rejected on a letter that satisfies the avoid condition
ENDED = "ended"  #: the environment terminated the episode on its own
TIMEOUT = "timeout"  #: the horizon T (or the environment's own limit) was reached
CHAIN_FAILED = "chain-failed"  #: the chained policies never reached the edge's source
OUTCOMES = (SUCCESS, SIBLING, AVOID, ENDED, TIMEOUT, CHAIN_FAILED)


class Monitor:
    """A DFA stepped one letter at a time.

    Build it from a formula (compiled with :func:`lgts.automata.to_dfa`), from a
    sub-goal graph (:meth:`SubgoalGraph.to_automaton`) or from an automaton (which
    then cannot be pickled).

    Args:
        source: a :class:`~lgts.logic.Formula`, a :class:`SubgoalGraph` or an
            :class:`~lgts.automata.Automaton`.

    Examples:
        >>> from lgts.logic import parse
        >>> m = Monitor(parse("G !lava & F goal"))
        >>> q = m.initial
        >>> [m.verdict(q := m.step(q, frozenset(x))) for x in ({"a"}, {"goal"})]
        [None, 'accept']
        >>> m.verdict(m.step(m.initial, frozenset({"lava"})))
        'reject'
        >>> m.accepts([{"a"}, {"goal"}]), m.accepts([{"lava"}, {"goal"}])
        (True, False)
    """

    def __init__(self, source: F.Formula | SubgoalGraph | Automaton) -> None:
        self._source = source
        self._compile()

    def _compile(self) -> None:
        from lgts.automata import Automaton, to_dfa
        from lgts.graphs.subgoal import SubgoalGraph

        source = self._source
        if isinstance(source, F.Formula):
            dfa = to_dfa(source)
        elif isinstance(source, SubgoalGraph):
            dfa = source.to_automaton()
        elif isinstance(source, Automaton):
            dfa = source
        else:
            raise TypeError(f"a monitor is built from a Formula, a SubgoalGraph or an "
                            f"Automaton, got {type(source).__name__}")
        self.dfa = dfa
        self.initial: int = dfa.initial
        live = dfa.live_states()
        self._verdict: list[str | None] = [
            ACCEPT if q in dfa.accepting else (None if q in live else REJECT)
            for q in dfa.states
        ]
        self._next: list[dict[frozenset[str], int]] = [{} for _ in dfa.states]

    @property
    def empty(self) -> bool:
        """Whether the monitor accepts no trace (its initial state is dead)."""
        return self._verdict[self.initial] == REJECT

    def step(self, state: int, letter: frozenset[str]) -> int:
        """The state after reading ``letter`` (a frozenset of the atoms that hold)."""
        table = self._next[state]
        try:
            return table[letter]
        except KeyError:
            letter = frozenset(letter)
            nxt = self.dfa.step(state, letter)
            table[letter] = nxt
            return nxt

    def verdict(self, state: int) -> str | None:
        """``accept``, ``reject`` or None (undecided) for the prefix that led to ``state``."""
        return self._verdict[state]

    def accepts(self, trace: Iterable[Iterable[str]]) -> bool:
        """Whether the DFA accepts the whole (non-empty) ``trace``."""
        state, letters = self.initial, 0
        for letter in trace:
            state = self.step(state, frozenset(letter))
            letters += 1
        if not letters:
            raise InputError("traces are non-empty: got a trace with no letters")
        return self._verdict[state] == ACCEPT

    def __getstate__(self) -> dict[str, Any]:
        from lgts.automata import Automaton

        if isinstance(self._source, Automaton):
            raise TypeError("a Monitor built from an Automaton cannot be pickled; build it "
                            "from a formula or a sub-goal graph")
        return {"_source": self._source}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._source = state["_source"]
        self._compile()


class TaskMonitor:
    """The monitor of one task formula: an episode's outcome once its DFA has decided.

    Stateful: :meth:`reset` at the start of an episode, :meth:`step` on every letter
    after that; :meth:`step` returns :data:`SUCCESS` once the DFA accepts, :data:`AVOID`
    (the deciding letter satisfies ``avoid``) or :data:`SIBLING` (any other rejection)
    once it cannot accept any more, else None.

    Args:
        task: the task formula.
        avoid: the avoid condition (to name a rejection).

    Examples:
        >>> from lgts.logic import parse
        >>> m = TaskMonitor(parse("F goal & G !lava"), parse("lava"))
        >>> outcomes = []
        >>> for x in ({"goal"}, {"lava"}, set()):
        ...     m.reset()
        ...     outcomes.append(m.step(frozenset(x)))
        >>> outcomes
        ['success', 'avoid', None]
    """

    def __init__(self, task: F.Formula, avoid: F.Formula = F.FALSE) -> None:
        self.task = task
        self.avoid = avoid
        self.monitor = Monitor(task)
        self.state = self.monitor.initial
        self._avoid_cache: dict[frozenset[str], bool] = {}

    @property
    def empty(self) -> bool:
        """Whether the task is unsatisfiable (its automaton accepts nothing)."""
        return self.monitor.empty

    def reset(self) -> None:
        """Start a new episode."""
        self.state = self.monitor.initial

    def step(self, letter: frozenset[str]) -> str | None:
        """Read one letter; the episode's outcome once decided, else None."""
        monitor = self.monitor
        self.state = state = monitor.step(self.state, letter)
        verdict = monitor.verdict(state)
        if verdict is None:
            return None
        if verdict == ACCEPT:
            return SUCCESS
        hit = self._avoid_cache.get(letter)
        if hit is None:
            hit = self._avoid_cache[frozenset(letter)] = evaluate(self.avoid, letter)
        return AVOID if hit else SIBLING

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_avoid_cache"] = {}
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.__dict__.setdefault("_avoid_cache", {})  # pickled before the cache existed


class EdgeMonitor(TaskMonitor):
    """The monitor of the edge task ``src -> dst`` of a sub-goal graph.

    A :class:`TaskMonitor` of the edge's reach-avoid formula
    (:meth:`SubgoalGraph.edge_task`), with the graph's avoid condition naming a rejection.

    Args:
        graph: the sub-goal graph.
        edge: the edge ``(src, dst)``.

    Raises:
        UnknownNameError: ``edge`` is not an edge of ``graph``.

    Examples:
        >>> from lgts.graphs import SubgoalGraph
        >>> g = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "b", "g"]], avoid="lava")
        >>> m = EdgeMonitor(g, ("s", "a"))
        >>> str(m.task)
        'F a & G !b & G !lava'
        >>> outcomes = []
        >>> for x in ({"a"}, {"b"}, {"a", "lava"}, set()):
        ...     m.reset()
        ...     outcomes.append(m.step(frozenset(x)))
        >>> outcomes
        ['success', 'sibling', 'avoid', None]
    """

    def __init__(self, graph: SubgoalGraph, edge: Edge) -> None:
        self.edge = graph.check_edge(edge)
        super().__init__(graph.edge_task(*self.edge), graph.avoid)


def check_edge(graph: SubgoalGraph, edge: Any) -> Edge:
    """``edge`` as a ``(src, dst)`` pair of ``graph``, else a did-you-mean error.

    The same as :meth:`SubgoalGraph.check_edge <lgts.graphs.subgoal.SubgoalGraph.check_edge>`.
    """
    return graph.check_edge(edge)
