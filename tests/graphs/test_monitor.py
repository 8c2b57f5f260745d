"""Edge and goal monitors, checked on every shipped domain and both of its graphs."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from lgts.automata import to_dfa
from lgts.graphs import SubgoalGraph
from lgts.graphs.boolean import implies
from lgts.graphs.monitor import AVOID, SIBLING, SUCCESS, EdgeMonitor, Monitor, TaskMonitor
from lgts.loading import load_graph
from lgts.logic import formula as F
from lgts.logic import parse
from lgts.logic.semantics import evaluate
from lgts.resources import specs_dir

DOMAINS = ("doorkey", "doorkey_distractors", "doorkey_synonyms", "search_rescue")
FILES = ("llm.json", "oracle.ltlf")
CASES = [(d, f) for d in DOMAINS for f in FILES]
IDS = [f"{d}-{f.split('.')[0]}" for d, f in CASES]


@pytest.fixture(scope="module", params=CASES, ids=IDS)
def loaded(request):
    domain, file = request.param
    return load_graph(specs_dir() / domain / file)


def test_every_goal_label_implies_the_domains_goal(loaded):
    graph, domain = loaded.graph, loaded.domain
    assert implies(graph.labels[graph.goal], domain.goal), (
        f"goal {graph.goal} does not mean that {domain.goal} holds")


def test_search_and_rescue_goal_needs_both_survivors():
    graph = load_graph(specs_dir() / "search_rescue" / "oracle.ltlf").graph
    goal = graph.labels[graph.goal]
    one = {"Extinguished(Fire)", "Rescued(Survivor_1)"}
    assert not evaluate(goal, frozenset(one))
    assert evaluate(goal, frozenset(one | {"Rescued(Survivor_2)"}))
    for src in graph.predecessors(graph.goal):
        monitor = EdgeMonitor(graph, (src, graph.goal))
        monitor.reset()
        assert monitor.step(frozenset(one)) != SUCCESS


def test_no_shipped_edge_is_empty(loaded):
    graph = loaded.graph
    for edge in graph.edges:
        task = graph.edge_task(*edge)
        assert not to_dfa(task).is_empty(), f"{edge} can never succeed: {task}"
        assert not EdgeMonitor(graph, edge).empty
    assert graph.empty_edges() == []


def test_empty_edges_agree_with_the_task_automata():
    graph = SubgoalGraph.from_paths(
        [["s", "a", "g"], ["s", "a & b", "g"], ["s", "lava & c", "g"]], avoid="lava")
    empty = graph.empty_edges()
    assert empty == [("s", "c & lava")]
    for edge in graph.edges:
        assert (edge in empty) == to_dfa(graph.edge_task(*edge)).is_empty()
    assert any("c & lava" in p and "never succeed" in p for p in graph.problems())


# -- the monitor against the rule it implements, on random label traces --------------


def _reference(graph, edge, letter):
    """The rule, written independently: avoid first, then the most specific successor."""
    if evaluate(graph.avoid, letter):
        return AVOID
    src, dst = edge
    holding = [n for n in graph.successors(src) if evaluate(graph.labels[n], letter)]
    if not holding:
        return None
    if dst in holding and all(implies(graph.labels[dst], graph.labels[n]) for n in holding):
        return SUCCESS
    return SIBLING


def _random_letter(rng, atoms, labels):
    """Half the time a letter that satisfies one of ``labels``, else a random letter."""
    letter = {a for a in atoms if rng.random() < 0.15}
    if rng.random() < 0.5:
        from lgts.logic.formula import literals

        pos, neg = literals(labels[rng.integers(len(labels))]) or (frozenset(), frozenset())
        letter = (letter | pos) - neg
    return frozenset(letter)


def test_edge_monitors_follow_the_most_specific_rule(loaded):
    graph = loaded.graph
    atoms = sorted(graph.atoms())
    rng = np.random.default_rng(0)
    labels = [graph.labels[n] for n in graph.nodes]
    for edge in graph.edges:
        monitor = EdgeMonitor(graph, edge)
        for _ in range(60):
            monitor.reset()
            for _ in range(6):
                letter = _random_letter(rng, atoms, labels)
                got, want = monitor.step(letter), _reference(graph, edge, letter)
                assert got == want, (edge, sorted(letter), got, want)
                if got is not None:
                    break


def _chained_episode(graph, path, rng, atoms, labels, start):
    """A random label trace along ``path`` whose every edge episode succeeded, or None.

    The trace begins with ``start``, the letter of the state the environment resets to.
    """
    trace = [start]
    for edge in zip(path, path[1:]):
        monitor = EdgeMonitor(graph, edge)
        monitor.reset()
        for _ in range(8):
            target = graph.labels[edge[1]]
            letter = _random_letter(rng, atoms, [target] * len(labels) + labels)
            trace.append(letter)
            outcome = monitor.step(letter)
            if outcome == SUCCESS:
                break
            if outcome is not None:
                return None
        else:
            return None
    return trace


@pytest.mark.parametrize("domain", DOMAINS)
def test_a_chain_into_the_goal_satisfies_the_oracle(domain):
    loaded = load_graph(specs_dir() / domain / "oracle.ltlf")
    graph, spec = loaded.graph, loaded.spec
    oracle = Monitor(spec)
    atoms = sorted(graph.atoms())
    labels = [graph.labels[n] for n in graph.nodes]
    start = frozenset(F.atoms(loaded.domain.start))
    rng = np.random.default_rng(1)
    checked = 0
    for path in graph.paths():
        for _ in range(300):
            trace = _chained_episode(graph, path, rng, atoms, labels, start)
            if trace is None:
                continue
            checked += 1
            assert oracle.accepts(trace), (path, [sorted(x) for x in trace])
    assert checked > 20


def test_llm_paths_the_oracle_accepts_give_accepted_chains():
    loaded = load_graph(specs_dir() / "doorkey" / "llm.json")
    graph = loaded.graph
    oracle = Monitor(loaded.oracle())
    atoms = sorted(graph.atoms())
    labels = [graph.labels[n] for n in graph.nodes]
    rng = np.random.default_rng(2)
    accepted_paths = [p for p in graph.paths()
                      if oracle.accepts([{graph.start}, *({n} for n in p[1:])])]
    assert len(accepted_paths) == 2
    start = frozenset(F.atoms(loaded.domain.start))
    for path in accepted_paths:
        for _ in range(200):
            trace = _chained_episode(graph, path, rng, atoms, labels, start)
            if trace is not None:
                assert oracle.accepts(trace)


def test_monitors_pickle_and_cache_letters():
    graph = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "b", "g"]], avoid="lava")
    monitor = EdgeMonitor(graph, ("s", "a"))
    monitor.reset()
    assert monitor.step(frozenset()) is None
    again = pickle.loads(pickle.dumps(monitor))
    assert again.step(frozenset({"a"})) == SUCCESS
    spec = Monitor(parse("G !lava & F a"))
    assert pickle.loads(pickle.dumps(spec)).accepts([{"a"}])
    with pytest.raises(TypeError, match="cannot be pickled"):
        pickle.dumps(Monitor(to_dfa(parse("F a"))))


def test_a_task_monitor_names_its_rejections_and_pickles_without_its_cache():
    monitor = TaskMonitor(parse("F goal & G !lava"), parse("lava"))
    assert [monitor.step(frozenset(x)) for x in ({"a"}, {"lava"})] == [None, AVOID]
    assert monitor._avoid_cache  # the letter that decided is cached
    state = monitor.__getstate__()
    assert state["_avoid_cache"] == {}
    del state["_avoid_cache"]  # as pickled before the monitors shared the cache
    again = TaskMonitor.__new__(TaskMonitor)
    again.__setstate__(state)
    again.reset()
    assert again.step(frozenset({"lava"})) == AVOID and again._avoid_cache
    again.reset()
    assert again.step(frozenset({"goal"})) == SUCCESS
    rejected = TaskMonitor(parse("F goal & G !b"))  # avoid FALSE: every rejection a sibling
    assert rejected.step(frozenset({"b"})) == SIBLING
    assert TaskMonitor(parse("F a & G !a")).empty
