from __future__ import annotations

import pytest

from lgts.errors import InputError, UnknownNameError
from lgts.graphs import SubgoalGraph
from lgts.graphs.subgoal import canonical_label, unique_names
from lgts.logic import TRUE, parse, to_string

RUNNING = {
    "q0": "At(OutsideRoom)",
    "q1": "Holding(Key_1)",
    "q2": "Holding(Key_2)",
    "q3": "Unlocked(Door)",
    "q4": "At(Green_Goal)",
}


def running_example() -> SubgoalGraph:
    paths = [["q0", "q1", "q3", "q4"], ["q0", "q2", "q3", "q4"], ["q0", "q3", "q4"],
             ["q0", "q2", "q4"]]
    return SubgoalGraph.from_paths([[RUNNING[q] for q in p] for p in paths], avoid="At(Lava)")


def test_from_paths_union_in_path_order():
    g = running_example()
    assert g.start == "At(OutsideRoom)" and g.goal == "At(Green_Goal)"
    assert len(g.nodes) == 5 and len(g.edges) == 7
    assert g.successors("At(OutsideRoom)") == ["Holding(Key_1)", "Holding(Key_2)",
                                                "Unlocked(Door)"]
    assert g.predecessors("At(Green_Goal)") == ["Unlocked(Door)", "Holding(Key_2)"]
    assert len(g.paths()) == 4


def test_from_paths_drops_self_loops_and_cycle_closing_edges():
    g = SubgoalGraph.from_paths([["a", "a", "b", "c"], ["a", "c", "b", "d"]], goal="d")
    assert ("a", "a") not in g.edges
    assert ("c", "b") not in g.edges  # b -> c exists already
    assert g.edges == (("a", "b"), ("b", "c"), ("a", "c"), ("b", "d"))


def test_equal_states_in_another_order_are_one_node():
    g = SubgoalGraph.from_paths([["s", "Holding(Key_2) & At(Door)", "g"],
                                 ["s", "At(Door) & Holding(Key_2)", "g"]])
    assert g.nodes == ["s", "At(Door) & Holding(Key_2)", "g"]


def test_canonical_label_keeps_other_shapes():
    assert canonical_label(parse("b | a")) == parse("b | a")
    assert canonical_label(TRUE) == TRUE
    assert to_string(canonical_label(parse("!b & a & !b"))) == "a & !b"


def test_edge_task_formula():
    g = running_example()
    assert to_string(g.edge_task("At(OutsideRoom)", "Holding(Key_1)")) == (
        "F Holding(Key_1) & G !Holding(Key_2) & G !Unlocked(Door) & G !At(Lava)"
    )
    assert to_string(g.edge_task("Unlocked(Door)", "At(Green_Goal)")) == (
        "F At(Green_Goal) & G !At(Lava)"
    )
    no_avoid = SubgoalGraph.from_paths([["s", "a"]])
    assert to_string(no_avoid.edge_task("s", "a")) == "F a"
    with pytest.raises(UnknownNameError, match="unknown edge"):
        g.edge_task("At(Green_Goal)", "At(OutsideRoom)")


def test_rejects_cycles_self_loops_and_unknown_nodes():
    labels = {"a": parse("a"), "b": parse("b")}
    with pytest.raises(InputError, match="acyclic; found the cycle a -> b -> a"):
        SubgoalGraph(labels, (("a", "b"), ("b", "a")), "a", "b")
    with pytest.raises(InputError, match="self-loops"):
        SubgoalGraph(labels, (("a", "a"),), "a", "b")
    with pytest.raises(UnknownNameError, match="did you mean 'b'"):
        SubgoalGraph(labels, (("a", "bb"),), "a", "b")
    with pytest.raises(UnknownNameError, match="goal node"):
        SubgoalGraph(labels, (), "a", "z")
    with pytest.raises(InputError, match="same state"):
        SubgoalGraph.from_paths([["a", "b"], ["c", "b"]])
    with pytest.raises(InputError, match="non-empty"):
        SubgoalGraph.from_paths([])


def test_topological_order_and_networkx_copy():
    g = running_example()
    order = g.topological_order()
    assert all(order.index(s) < order.index(d) for s, d in g.edges)
    nxg = g.to_networkx()
    assert sorted(nxg.edges) == sorted(g.edges)
    assert nxg.nodes["Holding(Key_1)"]["label"] == parse("Holding(Key_1)")


def test_json_round_trip():
    g = running_example()
    data = g.to_json()
    assert set(data) == {"nodes", "edges", "start", "goal", "avoid", "source"}
    assert data["edges"][0] == {
        "src": "At(OutsideRoom)",
        "dst": "Holding(Key_1)",
        "task": "F Holding(Key_1) & G !Holding(Key_2) & G !Unlocked(Door) & G !At(Lava)",
    }
    assert SubgoalGraph.from_json(data) == g


def test_from_json_errors():
    with pytest.raises(InputError, match="x.json: not a sub-goal graph: missing key 'edges'$"):
        SubgoalGraph.from_json({"nodes": []}, file="x.json")
    with pytest.raises(InputError, match=r"x.json: not a sub-goal graph: a value of the wrong "
                                         r"type \('int' object is not iterable\)$"):
        SubgoalGraph.from_json({"nodes": 5}, file="x.json")
    bad = {"nodes": [{"name": "a", "label": "a &"}], "edges": [], "start": "a", "goal": "a"}
    with pytest.raises(InputError, match="node a"):
        SubgoalGraph.from_json(bad)


def test_unique_names():
    assert unique_names([parse("a"), parse("b"), parse("a")]) == ["a", "b", "a#2"]


def test_check_edge_names_the_nearest_edge():
    g = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "b", "g"]])
    assert g.check_edge(["s", "a"]) == ("s", "a")
    with pytest.raises(UnknownNameError, match="unknown edge 'a -> h'; did you mean 'a -> g'"):
        g.check_edge(("a", "h"))
    with pytest.raises(InputError, match="an edge is a pair"):
        g.check_edge("sa-")


def test_walks_follow_edge_order():
    g = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "b", "g"], ["s", "c", "d", "g"]])
    assert g.shortest_path("s", "g") == [("s", "a"), ("a", "g")]
    assert g.shortest_path("s", "g", edges=[("s", "b"), ("b", "g"), ("s", "a")]) == [
        ("s", "b"), ("b", "g")]
    assert g.shortest_path("a", "s") is None and g.shortest_path("s", "s") == []
    assert g.distances_to("g") == {"g": 0, "a": 1, "b": 1, "d": 1, "s": 2, "c": 2}
    assert g.reachable(["c"]) == {"d", "g"}
    assert g.reachable(["s"], lambda n: n != "g") == {"a", "b", "c", "d"}
