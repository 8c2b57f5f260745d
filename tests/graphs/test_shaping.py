"""The shaped rewards of AgRS (oracle graph) and LgRS (LLM graph) on hand-written traces."""

from __future__ import annotations

import pickle

import pytest

from lgts.errors import InputError, UnknownNameError
from lgts.graphs import SubgoalGraph
from lgts.graphs.shaping import GraphShaping, graph_distances
from lgts.loading import load_graph
from lgts.resources import specs_dir

OUT, K1, K2 = "At(OutsideRoom)", "Holding(Key_1)", "Holding(Key_2)"
DOOR, AT_DOOR, GOAL, LAVA = "Unlocked(Door)", "At(Door)", "At(Green_Goal)", "At(Lava)"
G = 0.99

#: DoorKey label traces (what the labeller reports after each step; the reset's letter
#: is not read).
VIA_KEY_2 = [{OUT}, {OUT, K2}, {OUT, K2}, {OUT, K2, DOOR}, {K2, DOOR, AT_DOOR}, {K2, DOOR},
             {K2, DOOR, GOAL}]
VIA_KEY_1 = [{OUT, K1}, {OUT, K1}, {OUT, K1, DOOR}, {K1, DOOR, AT_DOOR}, {K1, DOOR, GOAL}]
INTO_LAVA = [{OUT}, {OUT, K2}, {OUT, K2, LAVA}]
#: one letter completes two sub-goals (a key and the door), then the key is dropped
TWO_AT_ONCE = [{OUT, K2, DOOR}, {OUT, DOOR}, {DOOR, GOAL}]


@pytest.fixture(scope="module")
def oracle():
    return load_graph(specs_dir() / "doorkey" / "oracle.ltlf").graph


@pytest.fixture(scope="module")
def llm():
    return load_graph(specs_dir() / "doorkey" / "llm.json").graph


def rewards(graph, mode, trace):
    shaping = GraphShaping(graph, mode, gamma=G)
    shaping.reset()
    return [shaping.step(frozenset(letter)) for letter in trace]


def test_distances_of_the_doorkey_graphs(oracle, llm):
    assert graph_distances(oracle) == {GOAL: 0, DOOR: 1, K1: 2, K2: 2, OUT: 3}
    assert graph_distances(llm) == {GOAL: 0, DOOR: 1, K2: 1, K1: 2, OUT: 2}


# -- first-visit: w * (D - d(node)) for each node entered the first time ---------------
@pytest.mark.parametrize(("trace", "expected"), [
    (VIA_KEY_2, [0, 1 / 3, 0, 2 / 3, 0, 0, 1]),
    (VIA_KEY_1, [1 / 3, 0, 2 / 3, 0, 1]),
    (INTO_LAVA, [0, 1 / 3, 0]),
    (TWO_AT_ONCE, [1 / 3 + 2 / 3, 0, 1]),
], ids=["key-2", "key-1", "lava", "two-at-once"])
def test_first_visit_on_the_oracle_graph(oracle, trace, expected):
    assert rewards(oracle, "first-visit", trace) == pytest.approx(expected)


@pytest.mark.parametrize(("trace", "expected"), [
    # LLM graph: D = 2 (start -> Key_2 -> goal); Key_1 is as far as the start
    (VIA_KEY_2, [0, 1 / 2, 0, 1 / 2, 0, 0, 1]),
    (VIA_KEY_1, [0, 0, 1 / 2, 0, 1]),
    (INTO_LAVA, [0, 1 / 2, 0]),
    (TWO_AT_ONCE, [1 / 2 + 1 / 2, 0, 1]),
], ids=["key-2", "key-1", "lava", "two-at-once"])
def test_first_visit_on_the_llm_graph(llm, trace, expected):
    assert rewards(llm, "first-visit", trace) == pytest.approx(expected)


def test_first_visit_pays_a_node_once_per_episode(oracle):
    shaping = GraphShaping(oracle)
    shaping.reset()
    again = [{OUT, K2}, {OUT}, {OUT, K2}]  # drop the key, pick it up again
    assert [shaping.step(frozenset(x)) for x in again] == pytest.approx([1 / 3, 0, 0])
    shaping.reset()
    assert shaping.step(frozenset({OUT, K2})) == pytest.approx(1 / 3)


# -- potential: gamma * phi(q') - phi(q), phi = -w d, terminal states phi = 0 ----------
def pot(d, depth):
    return -d / depth


@pytest.mark.parametrize(("trace", "distances"), [
    (VIA_KEY_2, [3, 3, 2, 2, 1, 1, 1, 0]),
    (VIA_KEY_1, [3, 2, 2, 1, 1, 0]),
    (INTO_LAVA, [3, 3, 2, None]),
    (TWO_AT_ONCE, [3, 1, 1, 0]),
], ids=["key-2", "key-1", "lava", "two-at-once"])
def test_potential_on_the_oracle_graph(oracle, trace, distances):
    phi = [0.0 if d is None else pot(d, 3) for d in distances]
    expected = [G * phi[i + 1] - phi[i] for i in range(len(trace))]
    assert rewards(oracle, "potential", trace) == pytest.approx(expected)


@pytest.mark.parametrize(("trace", "distances"), [
    (VIA_KEY_2, [2, 2, 1, 1, 1, 1, 1, 0]),
    (VIA_KEY_1, [2, 2, 2, 1, 1, 0]),
    (INTO_LAVA, [2, 2, 1, None]),
    (TWO_AT_ONCE, [2, 1, 1, 0]),
], ids=["key-2", "key-1", "lava", "two-at-once"])
def test_potential_on_the_llm_graph(llm, trace, distances):
    phi = [0.0 if d is None else pot(d, 2) for d in distances]
    expected = [G * phi[i + 1] - phi[i] for i in range(len(trace))]
    assert rewards(llm, "potential", trace) == pytest.approx(expected)


def test_potential_shaping_telescopes(oracle):
    # undiscounted, the shaping of a whole episode is phi(end) - phi(start)
    shaping = GraphShaping(oracle, "potential", gamma=1.0)
    shaping.reset()
    total = sum(shaping.step(frozenset(x)) for x in VIA_KEY_1)
    assert total == pytest.approx(0.0 - pot(3, 3))


def test_scale_and_none(oracle):
    assert rewards(oracle, "none", VIA_KEY_2) == [0.0] * len(VIA_KEY_2)
    shaping = GraphShaping(oracle, scale=3.0)
    shaping.reset()
    assert shaping.step(frozenset({OUT, K2})) == pytest.approx(1.0)
    assert shaping.state_distance(shaping.state) == 2


def test_pickles_mid_episode(oracle):
    shaping = GraphShaping(oracle)
    shaping.reset()
    shaping.step(frozenset({OUT, K2}))
    back = pickle.loads(pickle.dumps(shaping))
    assert back.state == shaping.state and back.visited == shaping.visited
    assert back.step(frozenset({OUT, K2, DOOR})) == pytest.approx(2 / 3)


def test_bad_settings():
    g = SubgoalGraph.from_paths([["s", "a", "g"]])
    with pytest.raises(UnknownNameError, match="did you mean 'potential'"):
        GraphShaping(g, "potental")
    with pytest.raises(InputError, match="scale"):
        GraphShaping(g, scale=-1.0)
    with pytest.raises(InputError, match="gamma"):
        GraphShaping(g, gamma=2.0)
