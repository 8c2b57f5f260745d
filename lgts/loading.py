"""Loading a sub-goal graph from a file: an ``llm.json`` answer or an LTLf spec.

One function for everything that reads a graph file (``lgts graph``, ``compare``,
``simulate``, ``train``, the training runs and the benchmarks):

- an ``llm.json`` (any ``*.json`` file) gives the union of its paths, the *LgTS* graph;
- any other file is an LTLf spec and gives the oracle graph of its DFA, the *AgTS*
  graph.

The domain comes from the ``domain`` argument when given, else from the ``llm.json``'s
``domain`` key, else from the ``domain.toml`` next to the spec. It gives the start
label, the avoid condition and the goal: both graphs label their goal node with a
formula that implies the domain's goal, so an edge into the goal succeeds only on a
letter where the task is done.

Imports neither torch nor stable-baselines3.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from lgts.errors import InputError

if TYPE_CHECKING:
    from lgts.domain import Domain
    from lgts.graphs.subgoal import SubgoalGraph
    from lgts.logic.formula import Formula

__all__ = ["LoadedGraph", "load_graph", "load_llm_graph", "load_oracle", "load_spec_graph",
           "parse_spec_file", "resolve_domain"]

#: The approach a graph file stands for, by kind of file.
LLM_APPROACH = "lgts"
SPEC_APPROACH = "agts"


@dataclass(frozen=True)
class LoadedGraph:
    """A graph read from a file, with what it was read from.

    Attributes:
        graph: the sub-goal graph.
        approach: ``lgts`` (an llm.json) or ``agts`` (an LTLf spec).
        domain: the domain used, if any.
        record: the :class:`~lgts.llm.LLMRecord` of an llm.json (None for a spec).
        spec: the formula of a spec (None for an llm.json).
        path: the file.
    """

    graph: SubgoalGraph
    approach: str
    domain: Domain | None
    record: Any = None
    spec: Formula | None = None
    path: Path | None = None

    def oracle(self) -> Formula | None:
        """The oracle spec of the task: the spec itself, else the domain's ``oracle.ltlf``."""
        if self.spec is not None:
            return self.spec
        if self.domain is None or self.domain.oracle_path is None:
            return None
        return parse_spec_file(self.domain.oracle_path)


def parse_spec_file(path: str | os.PathLike[str]) -> Formula:
    """:func:`lgts.logic.parse_file`, with a file that is not UTF-8 an error naming it.

    Raises:
        InputError: the file is not UTF-8 text (SpecSyntaxError: it does not parse).
        FileNotFoundError: there is no such file.
    """
    from lgts.logic import parse_file

    try:
        return parse_file(path)
    except UnicodeDecodeError as err:
        raise InputError(f"{os.fspath(path)}: not a UTF-8 text file ({err.reason} at byte "
                         f"{err.start})") from None


def resolve_domain(arg: str | os.PathLike[str] | Domain | None,
                   fallback: str | os.PathLike[str] | None = None) -> Domain | None:
    """The domain named by ``arg``, else by ``fallback`` (a name or a path), else None."""
    from lgts.domain import Domain, load_domain

    if isinstance(arg, Domain):
        return arg
    if arg is not None:
        return load_domain(arg)
    if fallback is not None:
        return load_domain(fallback)
    return None


def load_llm_graph(path: str | os.PathLike[str],
                   domain: str | os.PathLike[str] | Domain | None = None) -> LoadedGraph:
    """The sub-goal graph of an ``llm.json`` file (the union of its paths).

    The domain is ``domain`` when given, else the record's ``domain`` key (resolved by
    :func:`lgts.llm.load_llm_json`: a ``domain.toml`` beside the file, a shipped domain,
    a relative path); a ``domain`` key that resolves to nothing is an error.
    """
    from lgts.llm.record import load_llm_json

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "no such file", str(path))
    chosen = resolve_domain(domain)
    record = load_llm_json(path, domain=chosen)
    if chosen is None:
        chosen = record.checked_domain
    if chosen is None and record.domain:
        chosen = resolve_domain(record.domain)  # an unknown name: a did-you-mean error
    graph = record.graph(chosen)
    return LoadedGraph(graph, LLM_APPROACH, chosen, record=record, path=path)


def load_spec_graph(path: str | os.PathLike[str],
                    domain: str | os.PathLike[str] | Domain | None = None) -> LoadedGraph:
    """The oracle graph of an LTLf spec file.

    The start node is labelled by the domain's start state and the goal node by the
    domain's goal (where several accepting sub-goals merge into one goal node, its
    label is their disjunction conjoined with the goal); the domain is ``domain`` when
    given, else the ``domain.toml`` next to the spec, if any.
    """
    from lgts.automata import to_dfa
    from lgts.graphs.subgoal import SubgoalGraph

    path = Path(path)
    spec = parse_spec_file(path)
    sibling = path.parent / "domain.toml"
    chosen = resolve_domain(domain, sibling if sibling.is_file() else None)
    start = chosen.start if chosen is not None else None
    goal = chosen.goal if chosen is not None else None
    graph = SubgoalGraph.from_automaton(to_dfa(spec), start_label=start, goal_label=goal,
                                        source=str(path))
    return LoadedGraph(graph, SPEC_APPROACH, chosen, spec=spec, path=path)


def load_oracle(path: str | os.PathLike[str],
                domain: str | os.PathLike[str] | Domain | None = None) -> Formula | None:
    """The oracle spec of the task of a graph file, without translating a spec to a DFA.

    What ``load_graph(path, domain).oracle()`` returns, with the same errors for the
    same files, except where the translation itself fails: a spec is not translated,
    so a spec whose DFA gives no sub-goal graph (one that accepts no trace, say) is its
    own oracle here. An ``llm.json``
    is read as :func:`load_llm_graph` reads it (its graph is the union of its paths,
    which costs little), and its oracle is its domain's ``oracle.ltlf`` (None when the
    domain has none); a spec's domain is resolved as :func:`load_spec_graph` resolves
    it, and the spec itself is the oracle.

    Raises:
        InputError: the file does not hold a graph, or the domain is not one (as
            :func:`load_graph`).
        FileNotFoundError: there is no such file.

    Examples:
        >>> from lgts.resources import specs_dir
        >>> from lgts.logic import parse_file
        >>> oracle = load_oracle(specs_dir() / "doorkey_synonyms" / "llm.json")
        >>> oracle == parse_file(specs_dir() / "doorkey_synonyms" / "oracle.ltlf")
        True
    """
    file = _graph_file(path)
    if file.suffix.lower() == ".json":
        return load_llm_graph(file, domain).oracle()
    spec = parse_spec_file(file)
    sibling = file.parent / "domain.toml"
    resolve_domain(domain, sibling if sibling.is_file() else None)  # errors as load_graph's
    return spec


def _graph_file(path: str | os.PathLike[str]) -> Path:
    file = Path(path)
    if file.is_dir():
        raise InputError(f"{file}: is a directory, not an llm.json or an LTLf spec")
    return file


def load_graph(path: str | os.PathLike[str],
               domain: str | os.PathLike[str] | Domain | None = None) -> LoadedGraph:
    """The graph of an ``llm.json`` (``*.json``: LgTS) or of an LTLf spec (AgTS).

    Raises:
        InputError: the file does not hold a graph (syntax errors name line and column).
        FileNotFoundError: there is no such file.

    Examples:
        >>> from lgts.resources import specs_dir
        >>> loaded = load_graph(specs_dir() / "doorkey" / "oracle.ltlf")
        >>> loaded.approach, loaded.graph.goal, loaded.domain.name
        ('agts', 'At(Green_Goal)', 'doorkey')
    """
    file = _graph_file(path)
    if file.suffix.lower() == ".json":
        return load_llm_graph(file, domain)
    return load_spec_graph(file, domain)
