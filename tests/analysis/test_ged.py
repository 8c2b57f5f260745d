from __future__ import annotations

import itertools
import random

import networkx as nx
import pytest

from lgts.analysis import GEDResult, graph_edit_distance
from lgts.analysis.ged import optimize_edit
from lgts.graphs import SubgoalGraph
from lgts.graphs.boolean import equivalent
from lgts.logic import parse

START, K1, K2, DOOR, GOAL = ("At(OutsideRoom)", "Holding(Key_1)", "Holding(Key_2)",
                             "Unlocked(Door)", "At(Green_Goal)")
LABELS = ["a", "b", "c", "a & b", "b & a", "a | c", "c | a", "!d"]


def oracle():
    return SubgoalGraph.from_paths([[START, K1, DOOR, GOAL], [START, K2, DOOR, GOAL]],
                                   avoid="At(Lava)")


def running_example():
    return SubgoalGraph.from_paths(
        [[START, K1, DOOR, GOAL], [START, K2, DOOR, GOAL], [START, DOOR, GOAL],
         [START, K2, GOAL]], avoid="At(Lava)")


def test_running_example_distance_is_two():
    result = graph_edit_distance(running_example(), oracle())
    assert isinstance(result, GEDResult)
    assert (result.value, result.exact, result.lower_bound) == (2, True, 2)
    assert all(result.node_map[n] == n for n in running_example().nodes)
    assert sorted(e for e, f in result.edge_map.items() if f is None) == [
        (START, DOOR), (K2, GOAL)]
    assert result.inserted == () and result.inserted_edges == ()


def test_identical_graphs_and_equivalent_labels_cost_nothing():
    assert graph_edit_distance(oracle(), oracle()).value == 0
    g1 = SubgoalGraph({"s": parse("s"), "x": parse("a | b")}, [("s", "x")], "s", "x")
    g2 = SubgoalGraph({"t": parse("t"), "y": parse("!(!b & !a)")}, [("t", "y")], "t", "y")
    result = graph_edit_distance(g1, g2)
    assert result.value == 0 and result.node_map == {"s": "t", "x": "y"}


def test_start_nodes_match_by_role():
    # the starts' labels differ and each equals another node's label; still matched
    g1 = SubgoalGraph({"a": parse("a"), "b": parse("b")}, [("a", "b")], "a", "b")
    g2 = SubgoalGraph({"b0": parse("b"), "a0": parse("a")}, [("b0", "a0")], "b0", "a0")
    result = graph_edit_distance(g1, g2)
    assert result.node_map == {"a": "b0", "b": "a0"}
    assert result.value == 1 and result.relabelled == (("b", "a0"),)


def test_relabel_delete_insert():
    g1 = SubgoalGraph.from_paths([["s", "a", "g"]])
    g2 = SubgoalGraph.from_paths([["s", "b", "c", "g"]])
    # relabel a -> b (1), insert c (1), delete a->g... edges: s-a, a-g vs s-b, b-c, c-g
    result = graph_edit_distance(g1, g2)
    assert result.value == 4 and result.exact
    _check_edit_path(g1, g2, result)


@pytest.mark.parametrize("method", ["search", "ilp"])
def test_upper_bound(method):
    g1, g2 = running_example(), oracle()
    assert graph_edit_distance(g1, g2, upper_bound=5, method=method).value == 2
    assert graph_edit_distance(g1, g2, upper_bound=2, method=method).value == 2
    below = graph_edit_distance(g1, g2, upper_bound=1, method=method)
    assert below.value is None and below.exact


def _check_edit_path(g1, g2, result):
    """The cost of the returned edit path, recomputed, is the value."""
    cost = 0
    for node, match in result.node_map.items():
        if match is None:
            cost += 1
        elif node == g1.start:
            assert match == g2.start
        elif not equivalent(g1.labels[node], g2.labels[match]):
            cost += 1
    cost += len(result.inserted)
    for (s, d), match in result.edge_map.items():
        if match is None:
            cost += 1
        else:
            assert match == (result.node_map[s], result.node_map[d])
    cost += len(result.inserted_edges)
    assert cost == result.value


def random_dag(rng, n, m, prefix):
    names = [f"{prefix}{i}" for i in range(n)]
    pairs = [(names[i], names[j]) for i in range(n) for j in range(i + 1, n)]
    edges = rng.sample(pairs, min(m, len(pairs)))
    labels = {name: parse(rng.choice(LABELS)) for name in names}
    return SubgoalGraph(labels, edges, names[0], names[-1])


def networkx_ged(g1, g2, timeout=None):
    a, b = g1.to_networkx(), g2.to_networkx()

    def subst(u, v):
        if u.get("role") == "start" and v.get("role") == "start":
            return 0
        if u.get("role") == "start" or v.get("role") == "start":
            return 1e9
        return 0 if equivalent(u["label"], v["label"]) else 1

    a.nodes[g1.start]["role"] = "start"
    b.nodes[g2.start]["role"] = "start"
    return nx.graph_edit_distance(a, b, node_subst_cost=subst, roots=(g1.start, g2.start),
                                  timeout=timeout)


@pytest.mark.parametrize("seed", range(30))
def test_same_value_as_networkx_on_small_random_dags(seed):
    rng = random.Random(seed)
    g1 = random_dag(rng, rng.randint(2, 5), rng.randint(1, 7), "u")
    g2 = random_dag(rng, rng.randint(2, 5), rng.randint(1, 7), "v")
    expected = networkx_ged(g1, g2)
    for method in ("search", "ilp"):
        result = graph_edit_distance(g1, g2, method=method)
        assert (result.value, result.exact, result.method) == (expected, True, method)
        _check_edit_path(g1, g2, result)


@pytest.mark.parametrize("seed", range(10))
def test_search_and_ilp_agree_on_larger_dags(seed):
    rng = random.Random(100 + seed)
    g1 = random_dag(rng, 7, 12, "u")
    g2 = random_dag(rng, 7, 12, "v")
    search = graph_edit_distance(g1, g2, method="search")
    ilp = graph_edit_distance(g1, g2, method="ilp")
    assert search.exact and ilp.exact and search.value == ilp.value
    _check_edit_path(g1, g2, search)


def test_auto_uses_the_search_on_small_graphs():
    assert graph_edit_distance(running_example(), oracle()).method == "search"


def test_unknown_method():
    with pytest.raises(ValueError, match="unknown method 'lp'"):
        graph_edit_distance(oracle(), oracle(), method="lp")


def test_timeout_on_a_large_pair_still_gives_an_edit_path():
    rng = random.Random(3)
    g1 = random_dag(rng, 30, 90, "u")
    g2 = random_dag(rng, 30, 90, "v")
    result = graph_edit_distance(g1, g2, timeout=0.05)
    assert result.method == "ilp"
    assert result.value is not None and result.lower_bound <= result.value
    if not result.exact:
        assert result.lower_bound < result.value
    _check_edit_path(g1, g2, result)


def test_worker_validates_its_input():
    with pytest.raises(ValueError, match="node_cost must be 2 x 1"):
        optimize_edit(2, [], 1, [], [[0]])
    with pytest.raises(ValueError, match="outside 0..1"):
        optimize_edit(2, [(0, 2)], 1, [], [[0], [0]])
    with pytest.raises(ValueError, match="matching"):
        optimize_edit(2, [], 1, [], [[0], [0]], forced=[(0, 0), (1, 0)])
    with pytest.raises(ValueError, match="timeout must be a finite number > 0"):
        optimize_edit(1, [], 1, [], [[0]], timeout=0)


def test_worker_general_costs():
    # two isolated nodes each; substitution costlier than delete+insert: no match
    sol = optimize_edit(1, [], 1, [], [[5.0]], node_del_cost=1, node_ins_cost=1)
    assert sol.value == 2 and sol.node_match == () and sol.exact
    sol = optimize_edit(1, [], 1, [], [[0.5]])
    assert sol.value == 0.5 and sol.node_match == ((0, 0),)


@pytest.mark.parametrize("seed", range(5))
def test_heuristic_path_is_an_upper_bound_with_its_own_cost(seed):
    from lgts.analysis.ged import (
        _EditProblem,
        _heuristic_path,
        _path_cost,
        index_graphs,
        label_costs,
    )

    rng = random.Random(200 + seed)
    g1 = random_dag(rng, 8, 14, "u")
    g2 = random_dag(rng, 7, 12, "v")
    edges1, edges2, forced = index_graphs(g1, g2)
    cost = label_costs(g1, g2)
    problem = _EditProblem(8, edges1, 7, edges2, cost, forced, (1, 1, 1, 1))
    value, mapping = _heuristic_path(problem)
    assert mapping[forced[0][0]] == forced[0][1]
    assert value == _path_cost(problem, mapping)
    exact = graph_edit_distance(g1, g2, method="search")
    assert exact.exact and value >= exact.value
    ilp = optimize_edit(8, edges1, 7, edges2, cost, forced=forced)
    assert ilp.exact and ilp.value == exact.value and ilp.lower_bound == exact.value


@pytest.mark.parametrize("seed", range(6))
def test_local_search_prices_moves_right_under_general_costs(seed):
    # the search sums the price changes of its moves; with costs that are not all
    # equal (and exact in binary) the sum must be the recomputed cost of the path
    from lgts.analysis.ged import _EditProblem, _local_search, _path_cost

    rng = random.Random(300 + seed)
    n1, n2 = rng.randint(4, 9), rng.randint(4, 9)
    edges1 = sorted({(i, j) for i in range(n1) for j in range(n1) if i != j and rng.random() < .3})
    edges2 = sorted({(k, q) for k in range(n2) for q in range(n2) if k != q and rng.random() < .3})
    cost = [[rng.choice([0.0, 0.5, 1.0, 3.0]) for _ in range(n2)] for _ in range(n1)]
    costs = (0.75, 1.25, 0.5, 1.5)
    start: list[int | None] = [None] * n1
    for i in rng.sample(range(n1), min(n1, n2) - 1):
        start[i] = rng.choice([k for k in range(n2) if k not in start])
    forced = [(0, start[0])] if start[0] is not None else []
    problem = _EditProblem(n1, edges1, n2, edges2, cost, forced, costs)
    value, mapping = _local_search(problem, start, seed=seed)
    assert value == _path_cost(problem, mapping)
    assert value <= _path_cost(problem, start)
    assert all(mapping[i] == k for i, k in forced)
    images = [k for k in mapping if k is not None]
    assert len(images) == len(set(images))
    # and the edit path is optimal for the integer program's costs more often than not
    exact = optimize_edit(n1, edges1, n2, edges2, cost, forced=forced,
                          node_del_cost=costs[0], node_ins_cost=costs[1],
                          edge_del_cost=costs[2], edge_ins_cost=costs[3])
    assert exact.exact and value >= exact.value - 1e-9


def test_heuristic_path_is_mostly_optimal_on_10_node_pairs():
    from lgts.analysis.ged import _EditProblem, _heuristic_path, index_graphs, label_costs

    hits = 0
    for seed in range(10):
        rng = random.Random(400 + seed)
        g1 = random_dag(rng, 10, 20, "u")
        g2 = random_dag(rng, 10, 20, "v")
        edges1, edges2, forced = index_graphs(g1, g2)
        cost = label_costs(g1, g2)
        value, _ = _heuristic_path(_EditProblem(10, edges1, 10, edges2, cost, forced))
        exact = graph_edit_distance(g1, g2)
        assert exact.exact and value >= exact.value
        hits += value == exact.value
    assert hits >= 8


# -- exact methods against a brute-force enumeration of every edit path on tiny graphs --
def _brute_force(n1, edges1, n2, edges2, cost, forced=(), unit=(1, 1, 1, 1), upper_bound=None):
    """The cheapest edit path by enumerating every partial injective node map."""
    node_del, node_ins, edge_del, edge_ins = unit
    fixed = dict(forced)
    best = None
    for images in itertools.product([None, *range(n2)], repeat=n1):
        used = [k for k in images if k is not None]
        if len(used) != len(set(used)) or any(images[i] != k for i, k in fixed.items()):
            continue
        if any(k in fixed.values() and fixed.get(i) != k for i, k in enumerate(images)):
            continue
        total = sum(node_del if k is None else cost[i][k] for i, k in enumerate(images))
        total += (n2 - len(used)) * node_ins
        kept = sum(1 for i, j in edges1 if images[i] is not None and images[j] is not None
                   and (images[i], images[j]) in set(edges2))
        total += (len(edges1) - kept) * edge_del + (len(edges2) - kept) * edge_ins
        best = total if best is None else min(best, total)
    if upper_bound is not None and best > upper_bound:
        return None
    return best


def _solution_cost(sol, n1, edges1, n2, edges2, cost, unit=(1, 1, 1, 1)):
    """The cost of a solution's edit path, recomputed from its matches."""
    node_del, node_ins, edge_del, edge_ins = unit
    images = dict(sol.node_match)
    assert len(set(images.values())) == len(images)
    for (i, j), (k, q) in sol.edge_match:
        assert (i, j) in edges1 and (k, q) in edges2 and (images[i], images[j]) == (k, q)
    total = sum(cost[i][k] for i, k in images.items()) + (n1 - len(images)) * node_del
    total += (n2 - len(images)) * node_ins
    kept = len(sol.edge_match)
    return total + (len(edges1) - kept) * edge_del + (len(edges2) - kept) * edge_ins


def _tiny_pair(rng):
    n1, n2 = rng.randint(0, 4), rng.randint(0, 4)
    edges1 = sorted({(i, j) for i in range(n1) for j in range(n1) if i != j and rng.random() < .4})
    edges2 = sorted({(k, q) for k in range(n2) for q in range(n2) if k != q and rng.random() < .4})
    return n1, edges1, n2, edges2


@pytest.mark.parametrize("seed", range(40))
def test_exact_methods_match_brute_force_on_tiny_graphs(seed):
    from lgts.analysis.ged import search_edit

    rng = random.Random(500 + seed)
    n1, edges1, n2, edges2 = _tiny_pair(rng)
    classes1 = [rng.randint(0, 2) for _ in range(n1)]
    classes2 = [rng.randint(0, 2) for _ in range(n2)]
    forced = [(0, 0)] if n1 and n2 and rng.random() < .5 else []
    unit_cost = [[0 if a == b else 1 for b in classes2] for a in classes1]
    for i, k in forced:
        unit_cost[i][k] = 0
    upper_bound = rng.choice([None, None, 1, 3])
    expected = _brute_force(n1, edges1, n2, edges2, unit_cost, forced, upper_bound=upper_bound)
    search = search_edit(n1, edges1, n2, edges2, classes1, classes2, forced=forced,
                         upper_bound=upper_bound, budget=2**62)
    ilp = optimize_edit(n1, edges1, n2, edges2, unit_cost, forced=forced,
                        upper_bound=upper_bound)
    for sol in (search, ilp):
        assert sol is not None and sol.exact and sol.value == expected
        if expected is not None:
            assert sol.lower_bound == expected
            assert _solution_cost(sol, n1, edges1, n2, edges2, unit_cost) == expected
            assert all(pair in sol.node_match for pair in forced)
    # general costs (exact in binary, so sums compare exactly)
    cost = [[rng.choice([0.0, 0.5, 1.0, 3.0]) for _ in range(n2)] for _ in range(n1)]
    unit = rng.choice([(1, 1, 1, 1), (0.75, 1.25, 0.5, 1.5), (2, 0.5, 1, 0.25)])
    expected = _brute_force(n1, edges1, n2, edges2, cost, forced, unit)
    sol = optimize_edit(n1, edges1, n2, edges2, cost, forced=forced, node_del_cost=unit[0],
                        node_ins_cost=unit[1], edge_del_cost=unit[2], edge_ins_cost=unit[3])
    assert sol.exact and sol.value == pytest.approx(expected, abs=1e-9)
    assert _solution_cost(sol, n1, edges1, n2, edges2, cost, unit) == pytest.approx(expected,
                                                                                   abs=1e-9)


def test_search_out_of_time_reports_the_trivial_edit_path():
    rng = random.Random(3)
    g1 = random_dag(rng, 30, 90, "u")
    g2 = random_dag(rng, 30, 90, "v")
    result = graph_edit_distance(g1, g2, method="search", timeout=1e-6)
    assert (result.method, result.exact, result.lower_bound) == ("search", False, 0.0)
    assert result.node_map[g1.start] == g2.start
    assert [name for name, match in result.node_map.items() if match] == [g1.start]
    _check_edit_path(g1, g2, result)
