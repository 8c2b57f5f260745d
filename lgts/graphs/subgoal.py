"""The SubgoalGraph IR: a DAG of high-level states between a start and a goal.

Nodes are named by their canonical label strings (``"Holding(Key_1)"``), made unique
with a suffix (``"Holding(Key_1)#2"``) when two nodes share a label. Each node carries
a propositional :class:`~lgts.logic.Formula` label; the graph carries a global avoid
formula. Every approach reads its reach-avoid edge tasks off this one type.

A label that is a conjunction of literals is kept canonical: literals sorted by atom
name, duplicates removed (``At(Door) & Holding(Key_2)``), so equal states written in
another order are one node. Conversions from and to automata live in
:mod:`lgts.graphs.convert`; this module imports neither networkx nor the automata.
"""

from __future__ import annotations

import heapq
from collections import deque
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeVar

from lgts.errors import InputError, UnknownNameError
from lgts.logic import formula as F
from lgts.logic.printer import to_string

if TYPE_CHECKING:
    import networkx as nx

    from lgts.automata import Automaton

_Node = TypeVar("_Node", bound=Hashable)

#: An edge of a sub-goal graph, ``(src, dst)`` by node name.
Edge = tuple[str, str]
#: What separates the two node names in an edge's display name.
ARROW = " -> "
#: A key that stands for the start node's role where nodes are keyed by label strings;
#: no printed label contains a newline, so it equals none of them.
START_KEY = "\nstart"


def edge_name(edge: Edge) -> str:
    """The display name of an edge, ``"src -> dst"``.

    Examples:
        >>> edge_name(("Holding(Key_1)", "Unlocked(Door)"))
        'Holding(Key_1) -> Unlocked(Door)'
    """
    return f"{edge[0]}{ARROW}{edge[1]}"


@dataclass(frozen=True)
class SubgoalGraph:
    """A DAG of sub-goals.

    Attributes:
        labels: node name -> propositional label, in a stable order.
        edges: the directed edges ``(src, dst)``, in a stable order.
        start: the start node (its label describes where the environment starts).
        goal: the goal node.
        avoid: the global avoid condition (``false`` when there is none).
        source: where the graph came from (``"llm"``, ``"oracle"``, ...), free text.
    """

    labels: Mapping[str, F.Formula]
    edges: tuple[Edge, ...]
    start: str
    goal: str
    avoid: F.Formula = F.FALSE
    source: str = ""
    _succ: dict[str, list[str]] = field(init=False, repr=False, compare=False)
    _pred: dict[str, list[str]] = field(init=False, repr=False, compare=False)
    _order: tuple[str, ...] = field(init=False, repr=False, compare=False)
    _edge_set: frozenset[Edge] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        labels = dict(self.labels)
        for name, label in labels.items():
            if not isinstance(name, str) or not name:
                raise InputError(f"node names must be non-empty strings, got {name!r}")
            if not isinstance(label, F.Formula):
                raise TypeError(f"label of {name!r} must be a Formula, got {label!r}")
        if not isinstance(self.avoid, F.Formula):
            raise TypeError(f"avoid must be a Formula, got {self.avoid!r}")
        object.__setattr__(self, "labels", labels)
        edges = tuple(dict.fromkeys((str(s), str(d)) for s, d in self.edges))
        object.__setattr__(self, "edges", edges)
        for role, node in (("start", self.start), ("goal", self.goal)):
            if node not in labels:
                raise UnknownNameError(f"{role} node", node, labels)
        succ: dict[str, list[str]] = {name: [] for name in labels}
        pred: dict[str, list[str]] = {name: [] for name in labels}
        for src, dst in edges:
            for node in (src, dst):
                if node not in labels:
                    raise UnknownNameError("node", node, labels,
                                           where=f"edge {edge_name((src, dst))}")
            if src == dst:
                raise InputError(f"a sub-goal graph has no self-loops; got {edge_name((src, dst))}")
            succ[src].append(dst)
            pred[dst].append(src)
        order = _topological_order(labels, succ, pred)
        if order is None:
            cycle = ARROW.join(_find_cycle(succ))
            raise InputError(f"a sub-goal graph must be acyclic; found the cycle {cycle}")
        object.__setattr__(self, "_succ", succ)
        object.__setattr__(self, "_pred", pred)
        object.__setattr__(self, "_order", tuple(order))
        object.__setattr__(self, "_edge_set", frozenset(edges))

    # -- construction -------------------------------------------------------------
    @classmethod
    def from_paths(
        cls,
        paths: Sequence[Sequence[F.Formula | str]],
        *,
        avoid: F.Formula | str = F.FALSE,
        goal: F.Formula | str | None = None,
        source: str = "llm",
    ) -> SubgoalGraph:
        """Build the union of paths of states (the LLM's answer).

        Equal states (equal labels, conjunctions of literals compared up to order) are
        one node; self-loops and edges that would close a cycle are omitted, in path
        order, as the paper does.

        Args:
            paths: each path a sequence of state labels (Formulas or strings such as
                ``"Holding(Key_2) & At(Door)"``); all paths share the first state.
            avoid: the global avoid condition.
            goal: the goal label; by default the last state of the first path.
            source: where the paths came from.

        Examples:
            >>> g = SubgoalGraph.from_paths([["a", "b", "d"], ["a", "c", "d"]])
            >>> g.edges
            (('a', 'b'), ('b', 'd'), ('a', 'c'), ('c', 'd'))
        """
        if not paths or not all(paths):
            raise InputError("need at least one non-empty path")
        parsed = [[canonical_label(as_formula(state)) for state in path] for path in paths]
        starts = {to_string(path[0]) for path in parsed}
        if len(starts) != 1:
            raise InputError(f"all paths must begin with the same state; got {sorted(starts)}")
        goal_label = canonical_label(as_formula(goal)) if goal is not None else parsed[0][-1]
        labels: dict[str, F.Formula] = {}
        for path in parsed:
            for state in path:
                labels.setdefault(to_string(state), state)
        goal_name = to_string(goal_label)
        if goal_name not in labels:
            labels[goal_name] = goal_label
        succ: dict[str, list[str]] = {name: [] for name in labels}
        edges: list[Edge] = []
        for path in parsed:
            names = [to_string(state) for state in path]
            for src, dst in zip(names, names[1:]):
                if src == dst or dst in succ[src]:
                    continue
                if reaches(succ, dst, src):
                    continue  # closing a cycle
                succ[src].append(dst)
                edges.append((src, dst))
        return cls(labels, tuple(edges), to_string(parsed[0][0]), goal_name,
                   as_formula(avoid), source)

    @classmethod
    def from_automaton(
        cls,
        automaton: Automaton,
        *,
        start_label: F.Formula | str | None = None,
        goal_label: F.Formula | str | None = None,
        source: str = "oracle",
    ) -> SubgoalGraph:
        """The sub-goal graph of an automaton (the oracle graph).

        The rules are in :mod:`lgts.graphs.convert` (and docs/architecture.md): the dead states'
        incoming guards are the avoid condition, each prime implicant of a guard is a
        sub-goal labelled by its positive literals, shortcuts are dropped.

        Args:
            automaton: a DFA, typically ``to_dfa(spec)``.
            start_label: the start node's label, typically the domain's start state;
                ``true`` when None (the start label is never checked).
            goal_label: the task's goal, typically the domain's; the goal node's label
                is conjoined with it, so reaching the goal node means the task is done.
            source: recorded as the graph's ``source``.

        Examples:
            >>> from lgts.automata import to_dfa
            >>> from lgts.logic import parse
            >>> g = SubgoalGraph.from_automaton(to_dfa(parse("G !lava & F(a & F b)")))
            >>> g.edges, str(g.avoid)
            ((('true', 'a'), ('a', 'b')), 'lava')
        """
        from lgts.graphs.convert import graph_from_automaton

        label = as_formula(start_label) if start_label is not None else None
        goal = as_formula(goal_label) if goal_label is not None else None
        return graph_from_automaton(automaton, start_label=label, goal_label=goal,
                                    source=source)

    @classmethod
    def from_json(cls, data: Mapping[str, Any], *, file: str = "<json>") -> SubgoalGraph:
        """Rebuild a graph from :meth:`to_json` output (edge ``task`` entries are ignored).

        Raises:
            InputError: a missing key or a label that does not parse (named with
                ``file``).
        """
        from lgts.logic import parse

        if not isinstance(data, Mapping):
            raise InputError(f"{file}: expected a JSON object, got {type(data).__name__}")
        try:
            nodes = data["nodes"]
            labels = {
                str(node["name"]): parse(str(node["label"]), file=f"{file}: node {node['name']}")
                for node in nodes
            }
            edges = tuple((str(e["src"]), str(e["dst"])) for e in data["edges"])
            start, goal = str(data["start"]), str(data["goal"])
        except KeyError as err:
            raise InputError(f"{file}: not a sub-goal graph: missing key {err}") from None
        except TypeError as err:
            raise InputError(f"{file}: not a sub-goal graph: a value of the wrong type ({err})"
                             ) from None
        avoid = parse(str(data.get("avoid", "false")), file=f"{file}: avoid")
        return cls(labels, edges, start, goal, avoid, str(data.get("source", "")))

    # -- queries ------------------------------------------------------------------
    @property
    def nodes(self) -> list[str]:
        """The node names, in a stable order."""
        return list(self.labels)

    def label(self, node: str) -> F.Formula:
        """The label formula of ``node``."""
        try:
            return self.labels[node]
        except KeyError:
            raise UnknownNameError("node", node, self.labels) from None

    def successors(self, node: str) -> list[str]:
        """The successors of ``node``, in edge order."""
        self.label(node)
        return list(self._succ[node])

    def predecessors(self, node: str) -> list[str]:
        """The predecessors of ``node``, in edge order."""
        self.label(node)
        return list(self._pred[node])

    def check_edge(self, edge: Any) -> Edge:
        """``edge`` as a ``(src, dst)`` pair of node names when it is an edge of the graph.

        Raises:
            InputError: ``edge`` is not a pair.
            UnknownNameError: it is not an edge of the graph (the nearest edge named).

        Examples:
            >>> g = SubgoalGraph.from_paths([["s", "a", "g"]])
            >>> g.check_edge(["s", "a"])
            ('s', 'a')
            >>> g.check_edge(("s", "b"))
            Traceback (most recent call last):
            ...
            lgts.errors.UnknownNameError: unknown edge 's -> b'; did you mean 's -> a'?
        """
        try:
            src, dst = edge
        except (TypeError, ValueError):
            raise InputError(f"an edge is a pair (src, dst) of node names, got {edge!r}") from None
        pair = (str(src), str(dst))
        if pair not in self._edge_set:
            raise UnknownNameError("edge", edge_name(pair), [edge_name(e) for e in self.edges])
        return pair

    def distances_to(self, node: str) -> dict[str, int]:
        """Node -> the length in edges of its shortest path to ``node`` (those that reach it).

        Breadth first over the predecessors, in edge order.

        Examples:
            >>> g = SubgoalGraph.from_paths([["s", "a", "b", "g"], ["s", "g"]])
            >>> g.distances_to("g")
            {'g': 0, 'b': 1, 's': 1, 'a': 2}
        """
        self.label(node)
        dist = {node: 0}
        queue = deque([node])
        while queue:
            here = queue.popleft()
            for pred in self._pred[here]:
                if pred not in dist:
                    dist[pred] = dist[here] + 1
                    queue.append(pred)
        return dist

    def shortest_path(self, src: str, dst: str, *,
                      edges: Iterable[Edge] | None = None) -> list[Edge] | None:
        """A shortest path of edges from ``src`` to ``dst``, None when there is none.

        Breadth first in edge order, so ties go to the earlier edges; empty when
        ``src == dst``.

        Args:
            src: the first node.
            dst: the last node.
            edges: the edges the path may use (default: all of them).

        Examples:
            >>> g = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "b", "g"]])
            >>> g.shortest_path("s", "g"), g.shortest_path("s", "g", edges=[("s", "a")])
            ([('s', 'a'), ('a', 'g')], None)
        """
        self.label(src)
        if src == dst:
            return []
        usable = self._edge_set if edges is None else set(edges)
        into: dict[str, Edge] = {}
        queue = deque([src])
        while queue:
            here = queue.popleft()
            for nxt in self._succ[here]:
                if (here, nxt) in usable and nxt not in into and nxt != src:
                    into[nxt] = (here, nxt)
                    if nxt == dst:
                        path = [into[dst]]
                        while path[-1][0] != src:
                            path.append(into[path[-1][0]])
                        return path[::-1]
                    queue.append(nxt)
        return None

    def reachable(self, sources: Iterable[str],
                  through: Callable[[str], bool] | None = None) -> set[str]:
        """The nodes that paths of one edge or more lead to from ``sources``.

        Args:
            sources: where the paths start.
            through: only nodes for which it holds are entered (default: every node).

        Examples:
            >>> g = SubgoalGraph.from_paths([["s", "a", "b", "g"]])
            >>> sorted(g.reachable(["a"])), sorted(g.reachable(["s"], lambda n: n != "b"))
            (['b', 'g'], ['a'])
        """
        reached: set[str] = set()
        stack = list(sources)
        while stack:
            node = stack.pop()
            for succ in self._succ[node]:
                if succ not in reached and (through is None or through(succ)):
                    reached.add(succ)
                    stack.append(succ)
        return reached

    def topological_order(self) -> list[str]:
        """The nodes, every edge's source before its target (ties in node order)."""
        return list(self._order)

    def atoms(self) -> frozenset[str]:
        """The atoms of every label and of the avoid condition."""
        names: set[str] = set(F.atoms(self.avoid))
        for label in self.labels.values():
            names |= F.atoms(label)
        return frozenset(names)

    def to_networkx(self) -> nx.DiGraph:
        """A copy as a networkx DiGraph; node attribute ``label`` holds the Formula."""
        import networkx as nx

        graph: nx.DiGraph = nx.DiGraph(start=self.start, goal=self.goal, avoid=self.avoid)
        for name, label in self.labels.items():
            graph.add_node(name, label=label)
        graph.add_edges_from(self.edges)
        return graph

    def to_automaton(self) -> Automaton:
        """The automaton of the graph's language (rules in :mod:`lgts.graphs.convert`).

        Examples:
            >>> g = SubgoalGraph.from_paths([["s", "a", "b"]], avoid="lava")
            >>> dfa = g.to_automaton()
            >>> dfa.accepts([{"a"}, {"b"}]), dfa.accepts([{"b"}, {"a"}])
            (True, False)
        """
        from lgts.graphs.convert import graph_to_automaton

        return graph_to_automaton(self)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict: nodes with labels, edges with their task formulas.

        ``{"nodes": [{"name", "label"}], "edges": [{"src", "dst", "task"}], "start",
        "goal", "avoid", "source"}``; :meth:`from_json` reads it back.
        """
        return {
            "nodes": [
                {"name": name, "label": to_string(label)} for name, label in self.labels.items()
            ],
            "edges": [
                {"src": src, "dst": dst, "task": to_string(self.edge_task(src, dst))}
                for src, dst in self.edges
            ],
            "start": self.start,
            "goal": self.goal,
            "avoid": to_string(self.avoid),
            "source": self.source,
        }

    def paths(self, to: str | None = None) -> list[list[str]]:
        """Every path from the start to the goal (or to ``to``), depth first in edge order.

        Raises:
            UnknownNameError: ``to`` is not a node (the nearest node named).

        Examples:
            >>> g = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "b", "a", "g"]])
            >>> g.paths(), g.paths(to="a")
            ([['s', 'a', 'g'], ['s', 'b', 'a', 'g']], [['s', 'a'], ['s', 'b', 'a']])
        """
        target = self.goal if to is None else to
        self.label(target)
        found: list[list[str]] = []
        stack: list[tuple[str, int]] = [(self.start, 0)]
        path = [self.start]
        while stack:
            node, index = stack[-1]
            if node == target:
                found.append(list(path))
                stack.pop()
                path.pop()
                continue
            succ = self._succ[node]
            if index < len(succ):
                stack[-1] = (node, index + 1)
                stack.append((succ[index], 0))
                path.append(succ[index])
            else:
                stack.pop()
                path.pop()
        return found

    def edge_task(self, src: str, dst: str) -> F.Formula:
        """The reach-avoid task formula of the edge ``src -> dst``.

        ``F(dst) & G(!avoid)`` and, for every other successor ``r`` of ``src``,
        ``G(!r)``; when ``dst``'s label implies ``r``'s (``dst`` is the more specific
        sub-goal, as ``Holding(Extinguisher) & Rescued(Survivor_1)`` beside
        ``Rescued(Survivor_1)``), ``G(r -> dst)`` instead: a letter that satisfies
        several successors counts for the most specific one. (Where no successor is the
        most specific, the letter counts for none; :meth:`problems` reports such
        pairs.) The avoid conjunct is left out when the avoid condition is ``false``.

        Examples:
            >>> g = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "b", "g"]], avoid="lava")
            >>> str(g.edge_task("s", "a"))
            'F a & G !b & G !lava'
            >>> g = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "a & b", "g"]])
            >>> str(g.edge_task("s", "a & b")), str(g.edge_task("s", "a"))
            ('F(a & b) & G(a -> a & b)', 'F a & G !(a & b)')
        """
        from lgts.graphs.boolean import implies

        src, dst = self.check_edge((src, dst))
        target = self.labels[dst]
        parts: list[F.Formula] = [F.Eventually(target)]
        for other in self.successors(src):
            if other == dst:
                continue
            label = self.labels[other]
            if implies(target, label):
                parts.append(F.Always(F.Implies(label, target)))
            else:
                parts.append(F.Always(F.Not(label)))
        if not isinstance(self.avoid, F.FalseF):
            parts.append(F.Always(F.Not(self.avoid)))
        return F.conjunction(parts)

    def empty_edges(self) -> list[Edge]:
        """The edges whose task is unsatisfiable: their task automaton is empty.

        No letter satisfies the target without the avoid condition or a sibling that
        the target does not imply, so an episode of such an edge never succeeds.

        Examples:
            >>> SubgoalGraph.from_paths([["s", "a", "g"]], avoid="a").empty_edges()
            [('s', 'a')]
        """
        from lgts.graphs.boolean import implies, satisfiable

        found = []
        safe = F.Not(self.avoid)
        for src, dst in self.edges:
            target = self.labels[dst]
            win = [target, safe]
            for other in self.successors(src):
                if other != dst and not implies(target, self.labels[other]):
                    win.append(F.Not(self.labels[other]))
            if not satisfiable(F.conjunction(win)):
                found.append((src, dst))
        return found

    def ambiguous_successors(self) -> list[tuple[str, str, str]]:
        """Pairs of successors for which a letter may count for neither or for both.

        ``(node, a, b)``: ``a`` and ``b`` follow ``node``, some letter satisfies both
        without the avoid condition, and neither label implies the other (that letter
        fails both edges) or each implies the other (it succeeds on both). Whether the
        environment can produce such a letter is not known here.

        Examples:
            >>> g = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "b", "g"]])
            >>> g.ambiguous_successors()
            [('s', 'a', 'b')]
        """
        from lgts.graphs.boolean import implies, satisfiable

        found = []
        safe = F.Not(self.avoid)
        for node in self.nodes:
            succ = self._succ[node]
            for i, a in enumerate(succ):
                for b in succ[i + 1:]:
                    la, lb = self.labels[a], self.labels[b]
                    forward, backward = implies(la, lb), implies(lb, la)
                    if forward != backward:
                        continue  # one is the more specific: the letter counts for it
                    if (forward and backward) or satisfiable(F.conjunction([la, lb, safe])):
                        found.append((node, a, b))
        return found

    def problems(self) -> list[str]:
        """:meth:`empty_edges` and :meth:`ambiguous_successors`, one sentence each.

        Examples:
            >>> SubgoalGraph.from_paths([["s", "a", "g"]], avoid="a").problems()[0]
            'edge s -> a can never succeed: its task F a & G !a is unsatisfiable'
        """
        found = [f"edge {edge_name(edge)} can never succeed: its task "
                 f"{to_string(self.edge_task(*edge))} is unsatisfiable"
                 for edge in self.empty_edges()]
        for node, a, b in self.ambiguous_successors():
            if implies_both(self.labels[a], self.labels[b]):
                found.append(f"successors {a} and {b} of {node} have equivalent labels: a "
                             f"letter satisfying them counts for both edges")
            else:
                found.append(f"successors {a} and {b} of {node} can hold on the same letter "
                             f"and neither implies the other: that letter counts for neither "
                             f"edge")
        return found

    def edge_tasks(self) -> dict[Edge, F.Formula]:
        """The task formula of every edge."""
        return {edge: self.edge_task(*edge) for edge in self.edges}


def implies_both(a: F.Formula, b: F.Formula) -> bool:
    """Whether the propositional formulas ``a`` and ``b`` are equivalent."""
    from lgts.graphs.boolean import implies

    return implies(a, b) and implies(b, a)


def as_formula(value: F.Formula | str) -> F.Formula:
    """``value`` itself when it is a Formula, parsed when it is a string.

    Raises:
        TypeError: it is neither.
        SpecSyntaxError: the string does not parse.
    """
    if isinstance(value, F.Formula):
        return value
    if isinstance(value, str):
        from lgts.logic import parse

        return parse(value)
    raise TypeError(f"expected a Formula or a string, got {type(value).__name__}: {value!r}")


def unique_names(labels: Iterable[F.Formula]) -> list[str]:
    """Canonical label strings, made unique with ``#2``, ``#3``... suffixes."""
    seen: dict[str, int] = {}
    names = []
    for label in labels:
        base = to_string(label)
        count = seen.get(base, 0) + 1
        seen[base] = count
        names.append(base if count == 1 else f"{base}#{count}")
    return names


def canonical_label(label: F.Formula) -> F.Formula:
    """A conjunction of literals with its literals sorted by atom name and deduplicated.

    Any other formula is returned unchanged.

    Examples:
        >>> from lgts.logic import parse
        >>> str(canonical_label(parse("Holding(Key_2) & At(Door) & Holding(Key_2)")))
        'At(Door) & Holding(Key_2)'
    """
    split = F.literals(label)
    if split is None or isinstance(label, F.TrueF):
        return label
    positive, negative = split
    items = sorted([(name, True) for name in positive] + [(name, False) for name in negative])
    return F.conjunction(F.Atom(n) if pos else F.Not(F.Atom(n)) for n, pos in items)


def reaches(succ: Mapping[_Node, Sequence[_Node]], src: _Node, dst: _Node) -> bool:
    """Whether ``dst`` can be reached from ``src`` (itself included) in a successor map.

    Examples:
        >>> reaches({"a": ["b"], "b": [], "c": ["a"]}, "c", "b"), reaches({"a": []}, "a", "a")
        (True, True)
    """
    seen = {src}
    stack = [src]
    while stack:
        node = stack.pop()
        if node == dst:
            return True
        for nxt in succ[node]:
            if nxt not in seen:
                seen.add(nxt)
                stack.append(nxt)
    return False


def _topological_order(
    nodes: Iterable[str], succ: Mapping[str, Sequence[str]], pred: Mapping[str, Sequence[str]]
) -> list[str] | None:
    """Kahn's algorithm, ties broken by node order; None when there is a cycle."""
    position = {name: i for i, name in enumerate(nodes)}
    indegree = {name: len(pred[name]) for name in position}
    ready = [(position[n], n) for n, d in indegree.items() if d == 0]
    heapq.heapify(ready)
    order = []
    while ready:
        _, node = heapq.heappop(ready)
        order.append(node)
        for nxt in succ[node]:
            indegree[nxt] -= 1
            if indegree[nxt] == 0:
                heapq.heappush(ready, (position[nxt], nxt))
    return order if len(order) == len(position) else None


def _find_cycle(succ: Mapping[str, Sequence[str]]) -> list[str]:
    """One cycle of a graph that has one, as a closed node list."""
    colour: dict[str, int] = {}
    for root in succ:
        if root in colour:
            continue
        stack = [(root, iter(succ[root]))]
        path = [root]
        colour[root] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                colour[node] = 2
                stack.pop()
                path.pop()
            elif colour.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            elif nxt not in colour:
                colour[nxt] = 1
                stack.append((nxt, iter(succ[nxt])))
                path.append(nxt)
    return []
