"""Compare an LLM's sub-goal graph with an oracle spec: graphs, paths and languages.

Three views, from the cheapest to the strongest:

- the two graphs side by side: their nodes and edges, what each has that the other
  lacks (nodes and edges are matched by propositional equivalence of the labels, the
  two start nodes by their role), and the graph edit distance
  (:func:`lgts.analysis.ged.graph_edit_distance`, NP-hard, exact here);
- the path check: for every path the LLM proposed, whether the trace it spells (each
  state's positive literals as one letter) satisfies the oracle spec;
- the language comparison between the LLM graph's automaton
  (:meth:`SubgoalGraph.to_automaton`) and the oracle's DFA: ``relation`` reads
  "L(llm) REL L(oracle)" and is ``equivalent``, ``subset``, ``superset`` or
  ``incomparable``, with a shortest trace in each difference (None when empty).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from lgts.errors import InputError
from lgts.graphs.subgoal import Edge, edge_name
from lgts.logic import formula as F
from lgts.logic.printer import to_string
from lgts.names import Relation

if TYPE_CHECKING:
    from lgts.analysis.ged import GEDResult
    from lgts.automata import Automaton
    from lgts.graphs.subgoal import SubgoalGraph

__all__ = [
    "Comparison",
    "LanguageRelation",
    "PathVerdict",
    "check_paths",
    "compare",
    "compare_languages",
    "format_trace",
]

Trace = list[frozenset[str]]


@dataclass(frozen=True)
class PathVerdict:
    """Whether the trace one proposed path spells satisfies the oracle.

    Attributes:
        path: the path's states, as label strings.
        trace: the letters it spells (each state's positive literals).
        accepted: whether the oracle spec holds on the trace.
    """

    path: tuple[str, ...]
    trace: tuple[frozenset[str], ...]
    accepted: bool


@dataclass(frozen=True)
class LanguageRelation:
    """How the LLM graph's language relates to the oracle's.

    Attributes:
        relation: ``equivalent``, ``subset``, ``superset`` or ``incomparable``, read as
            "L(llm) REL L(oracle)".
        llm_not_oracle: a shortest trace in L(llm) - L(oracle), None when empty.
        oracle_not_llm: a shortest trace in L(oracle) - L(llm), None when empty.
    """

    relation: Relation
    llm_not_oracle: Trace | None
    oracle_not_llm: Trace | None


@dataclass(frozen=True)
class Comparison:
    """The result of :func:`compare`.

    Attributes:
        llm: the LLM's sub-goal graph.
        oracle: the oracle's sub-goal graph.
        ged: the graph edit distance between them (LLM graph first).
        common_edges: LLM edges with an oracle edge between equivalent endpoints.
        llm_only_edges: LLM edges without one.
        oracle_only_edges: oracle edges without an LLM edge between equivalent ends.
        llm_only_nodes: LLM nodes whose label no oracle node has (up to equivalence).
        oracle_only_nodes: oracle nodes whose label no LLM node has.
        paths: the verdict of every proposed path.
        language: the language relation.
    """

    llm: SubgoalGraph
    oracle: SubgoalGraph
    ged: GEDResult
    common_edges: tuple[Edge, ...]
    llm_only_edges: tuple[Edge, ...]
    oracle_only_edges: tuple[Edge, ...]
    llm_only_nodes: tuple[str, ...]
    oracle_only_nodes: tuple[str, ...]
    paths: tuple[PathVerdict, ...]
    language: LanguageRelation

    def to_json(self) -> dict[str, Any]:
        """The ``lgts compare --json`` document."""
        return {
            "ged": _number(self.ged.value),
            "ged_exact": self.ged.exact,
            "llm": {"nodes": self.llm.nodes, "edges": [list(e) for e in self.llm.edges]},
            "oracle": {"nodes": self.oracle.nodes, "edges": [list(e) for e in self.oracle.edges]},
            "edges": {
                "common": [list(e) for e in self.common_edges],
                "llm_only": [list(e) for e in self.llm_only_edges],
                "oracle_only": [list(e) for e in self.oracle_only_edges],
            },
            "paths": [{"path": list(v.path), "accepted": v.accepted} for v in self.paths],
            "language": {
                "relation": self.language.relation,
                "llm_not_oracle": _trace_json(self.language.llm_not_oracle),
                "oracle_not_llm": _trace_json(self.language.oracle_not_llm),
            },
        }

    def report(self) -> str:
        """A plain-text report for people."""
        lines: list[str] = []
        for title, graph in (("LLM graph", self.llm), ("Oracle graph", self.oracle)):
            lines.append(f"{title}: {len(graph.nodes)} nodes, {len(graph.edges)} edges, "
                         f"avoid {to_string(graph.avoid)}")
            for node in graph.nodes:
                role = {graph.start: " (start)", graph.goal: " (goal)"}.get(node, "")
                lines.append(f"  node  {node}{role}")
            lines.extend(f"  edge  {edge_name(edge)}" for edge in graph.edges)
            lines.append("")
        for title, nodes, edges in (
            ("Only in the LLM graph", self.llm_only_nodes, self.llm_only_edges),
            ("Only in the oracle graph", self.oracle_only_nodes, self.oracle_only_edges),
        ):
            lines.append(f"{title}:")
            if not nodes and not edges:
                lines.append("  nothing")
            lines.extend(f"  node  {node}" for node in nodes)
            lines.extend(f"  edge  {edge_name(edge)}" for edge in edges)
        lines.append(f"Common edges: {len(self.common_edges)}")
        lines.append("")
        value = _number(self.ged.value)
        if self.ged.exact:
            lines.append(f"Graph edit distance: {value} (proven optimal)")
        else:
            lines.append(f"Graph edit distance: {value} (best found; lower bound "
                         f"{_number(self.ged.lower_bound)})")
        lines.append("")
        lines.append("Paths (does the trace each path spells satisfy the oracle?):")
        for verdict in self.paths:
            mark = "accepted" if verdict.accepted else "rejected"
            lines.append(f"  {mark}  {' -> '.join(verdict.path)}")
        lines.append("")
        lines.append(f"Language: L(llm) {self.language.relation} L(oracle)")
        for text, trace in (
            ("in L(llm), not in L(oracle)", self.language.llm_not_oracle),
            ("in L(oracle), not in L(llm)", self.language.oracle_not_llm),
        ):
            lines.append(f"  {text}: {format_trace(trace) if trace is not None else 'none'}")
        return "\n".join(lines) + "\n"


def compare(
    llm: SubgoalGraph,
    oracle: F.Formula,
    *,
    paths: Sequence[Sequence[F.Formula | str]] | None = None,
    start_label: F.Formula | None = None,
    goal_label: F.Formula | None = None,
    oracle_dfa: Automaton | None = None,
    ged_timeout: float | None = None,
) -> Comparison:
    """Compare an LLM sub-goal graph with an oracle LTLf spec.

    Args:
        llm: the LLM's graph (``LLMRecord.graph(domain)`` or ``SubgoalGraph.from_paths``).
        oracle: the oracle spec.
        paths: the paths the LLM proposed; by default every start-to-goal path of
            ``llm``.
        start_label: the oracle graph's start label (the domain's start state); by
            default the LLM graph's start label.
        goal_label: the task's goal (the domain's), conjoined with the oracle graph's
            goal label; by default the LLM graph's goal label.
        oracle_dfa: the oracle's DFA when already built; by default ``to_dfa(oracle)``.
        ged_timeout: time limit of the edit distance, in seconds.

    Returns:
        The comparison; :meth:`Comparison.report` and :meth:`Comparison.to_json` print it.

    Examples:
        >>> from lgts.graphs import SubgoalGraph
        >>> from lgts.logic import parse
        >>> llm = SubgoalGraph.from_paths([["s", "a", "b"], ["s", "b"]], avoid="lava")
        >>> result = compare(llm, parse("G !lava & F(a & F b)"))
        >>> result.language.relation, result.ged.value, [v.accepted for v in result.paths]
        ('superset', 1.0, [True, False])
    """
    from lgts.analysis.ged import graph_edit_distance
    from lgts.automata import to_dfa
    from lgts.graphs.subgoal import SubgoalGraph

    dfa = oracle_dfa if oracle_dfa is not None else to_dfa(oracle)
    label = start_label if start_label is not None else llm.labels[llm.start]
    goal = goal_label if goal_label is not None else llm.labels[llm.goal]
    try:
        oracle_graph = SubgoalGraph.from_automaton(dfa, start_label=label, goal_label=goal)
    except InputError:
        if goal_label is not None:
            raise
        # the LLM's goal contradicts the oracle's: compare with the oracle's own goal
        oracle_graph = SubgoalGraph.from_automaton(dfa, start_label=label)
    keys_llm = _endpoint_keys(llm)
    keys_oracle = _endpoint_keys(oracle_graph)
    oracle_edge_keys = {(keys_oracle[s], keys_oracle[d]) for s, d in oracle_graph.edges}
    llm_edge_keys = {(keys_llm[s], keys_llm[d]) for s, d in llm.edges}
    common = tuple(e for e in llm.edges if (keys_llm[e[0]], keys_llm[e[1]]) in oracle_edge_keys)
    llm_only = tuple(e for e in llm.edges if e not in common)
    oracle_only = tuple(
        e for e in oracle_graph.edges if (keys_oracle[e[0]], keys_oracle[e[1]]) not in llm_edge_keys
    )
    llm_only_nodes = tuple(n for n in llm.nodes if keys_llm[n] not in set(keys_oracle.values()))
    oracle_only_nodes = tuple(
        n for n in oracle_graph.nodes if keys_oracle[n] not in set(keys_llm.values())
    )
    if paths is None:
        paths = [[llm.labels[n] for n in path] for path in llm.paths()]
    return Comparison(
        llm=llm,
        oracle=oracle_graph,
        ged=graph_edit_distance(llm, oracle_graph, timeout=ged_timeout),
        common_edges=common,
        llm_only_edges=llm_only,
        oracle_only_edges=oracle_only,
        llm_only_nodes=llm_only_nodes,
        oracle_only_nodes=oracle_only_nodes,
        paths=tuple(check_paths(paths, oracle)),
        language=compare_languages(llm.to_automaton(), dfa),
    )


def check_paths(
    paths: Iterable[Sequence[F.Formula | str]], oracle: F.Formula
) -> list[PathVerdict]:
    """For each path, whether the trace it spells satisfies ``oracle``.

    Each state becomes one letter: the atoms of its positive literals (for a label that
    is not a conjunction of literals, those of its shortest prime implicant).

    Examples:
        >>> from lgts.logic import parse
        >>> [v.accepted for v in check_paths([["s", "a", "b"], ["s", "b"]], parse("F(a & F b)"))]
        [True, False]
    """
    from lgts.graphs.subgoal import as_formula, canonical_label
    from lgts.logic.semantics import holds

    verdicts = []
    for path in paths:
        states = [canonical_label(as_formula(state)) for state in path]
        trace = tuple(_letter_of(state) for state in states)
        accepted = holds(oracle, list(trace)) if trace else False
        verdicts.append(PathVerdict(tuple(to_string(s) for s in states), trace, accepted))
    return verdicts


def compare_languages(llm: Automaton, oracle: Automaton) -> LanguageRelation:
    """The relation "L(llm) REL L(oracle)" with a shortest trace in each difference."""
    from lgts.automata import includes

    sub, llm_not_oracle = includes(llm, oracle)
    sup, oracle_not_llm = includes(oracle, llm)
    relation: dict[tuple[bool, bool], Relation] = {
        (True, True): "equivalent",
        (True, False): "subset",
        (False, True): "superset",
        (False, False): "incomparable",
    }
    return LanguageRelation(relation[(sub, sup)], llm_not_oracle, oracle_not_llm)


def format_trace(trace: Sequence[Iterable[str]]) -> str:
    """A trace as text: ``{a, b} ; {} ; {c}``.

    Examples:
        >>> format_trace([{"b", "a"}, set()])
        '{a, b} ; {}'
    """
    return " ; ".join("{" + ", ".join(sorted(letter)) + "}" for letter in trace)


def _letter_of(state: F.Formula) -> frozenset[str]:
    split = F.literals(state)
    if split is not None:
        return split[0]
    from lgts.graphs.boolean import bdd_of, positive_atoms, prime_cubes

    cubes = prime_cubes(bdd_of(state))
    if not cubes:
        return frozenset()
    return min((positive_atoms(c) for c in cubes), key=lambda atoms: (len(atoms), sorted(atoms)))


def _endpoint_keys(graph: SubgoalGraph) -> dict[str, str]:
    """Per node, what nodes and edges are matched on.

    The start node's role, else the label's canonical form (its prime implicants), so
    equivalent labels get the same key.
    """
    from lgts.graphs.boolean import bdd_of, canonical_formula
    from lgts.graphs.subgoal import START_KEY

    keys: dict[str, str] = {}
    for node in graph.nodes:
        if node == graph.start:
            keys[node] = START_KEY
        else:
            keys[node] = to_string(canonical_formula(bdd_of(graph.labels[node])))
    return keys


def _trace_json(trace: Trace | None) -> list[list[str]] | None:
    return None if trace is None else [sorted(letter) for letter in trace]


def _number(value: float | None) -> int | float | None:
    if value is None:
        return None
    return int(value) if float(value).is_integer() else value
