from __future__ import annotations

import functools

import pytest

import lgts.envs
from lgts.errors import InputError
from lgts.graphs import SubgoalGraph
from lgts.rl.evaluate import ChainEvaluation, budget_chain, evaluate_chain
from tests.envs.walking import FORWARD, LEFT, PICKUP, TOGGLE, plan

OUT, K2, DOOR, GOAL = "At(OutsideRoom)", "Holding(Key_2)", "Unlocked(Door)", "At(Green_Goal)"
SIZE = 7


@pytest.fixture(scope="module")
def graph():
    return SubgoalGraph.from_paths([[OUT, K2, DOOR, GOAL]], avoid="At(Lava)")


def scripted(env, target, finish, *, into=False):
    base = env.unwrapped

    def policy(observation, rng):
        actions = plan(base, target(base), into=into)
        return actions[0] if actions else finish

    return policy


def solution(env):
    return {
        (OUT, K2): scripted(env, lambda b: tuple(b.key_2.cur_pos), PICKUP),
        (K2, DOOR): scripted(env, lambda b: tuple(b.door.cur_pos), TOGGLE),
        (DOOR, GOAL): scripted(env, lambda b: (b.width - 2, b.height - 2), FORWARD, into=True),
    }


def test_scripted_solution_always_reaches_the_goal(graph):
    env = lgts.envs.make("LgTS-DoorKey-v0", size=SIZE)
    result = evaluate_chain(env, graph, [OUT, K2, DOOR, GOAL], solution(env), episodes=20)
    assert isinstance(result, ChainEvaluation)
    assert (result.episodes, result.successes, result.success_rate) == (20, 20, 1.0)
    assert result.failures == {} and result.interactions > 20 * 3
    data = result.to_dict()
    assert data["success_rate"] == 1.0 and data["seed"] == 0


def test_failures_are_counted_by_edge_and_outcome(graph):
    env = lgts.envs.make("LgTS-DoorKey-v0", size=SIZE)
    policies = solution(env)
    policies[(DOOR, GOAL)] = lambda observation, rng: LEFT  # spins until the horizon
    result = evaluate_chain(env, graph, [OUT, K2, DOOR, GOAL], policies, episodes=5,
                            horizon=30)
    assert result.success_rate == 0.0
    assert result.failures == {f"{DOOR} -> {GOAL}: timeout": 5}


def test_an_env_factory_is_accepted_and_seeds_reproduce(graph):
    make = functools.partial(lgts.envs.make, "LgTS-DoorKey-v0", size=SIZE)
    env = make()
    runs = [evaluate_chain(env, graph, [OUT, K2, DOOR, GOAL], solution(env), episodes=4, seed=s)
            for s in (3, 3)]
    assert runs[0] == runs[1]
    with pytest.raises(InputError, match="no policy"):
        evaluate_chain(make, graph, [OUT, K2, DOOR, GOAL], {}, episodes=1)


def test_the_chain_must_lead_from_start_to_goal(graph):
    env = lgts.envs.make("LgTS-DoorKey-v0", size=SIZE)
    with pytest.raises(InputError, match="from the start"):
        evaluate_chain(env, graph, [K2, DOOR, GOAL], solution(env))
    with pytest.raises(InputError, match="episodes"):
        evaluate_chain(env, graph, [OUT, K2, DOOR, GOAL], solution(env), episodes=0)
    with pytest.raises(InputError, match="to the goal"):
        evaluate_chain(env, graph, [OUT, K2, DOOR], solution(env))


def test_a_partial_chain_succeeds_on_reaching_its_last_node(graph):
    env = lgts.envs.make("LgTS-DoorKey-v0", size=SIZE)
    policies = solution(env)
    result = evaluate_chain(env, graph, [OUT, K2, DOOR], policies, episodes=3, partial=True)
    assert (result.successes, result.failures) == (3, {})
    policies[(K2, DOOR)] = lambda observation, rng: LEFT  # spins until the horizon
    result = evaluate_chain(env, graph, [OUT, K2, DOOR], policies, episodes=3, horizon=20,
                            partial=True)
    assert result.failures == {f"{K2} -> {DOOR}: timeout": 3}
    with pytest.raises(InputError, match="from the start"):
        evaluate_chain(env, graph, [K2, DOOR], policies, partial=True)


def test_spec_success_checks_the_whole_label_trace(graph):
    from lgts.logic import parse
    from tests.envs.walking import DOORKEY_ORACLE

    env = lgts.envs.make("LgTS-DoorKey-v0", size=SIZE)
    oracle = parse(DOORKEY_ORACLE)
    result = evaluate_chain(env, graph, [OUT, K2, DOOR, GOAL], solution(env), episodes=5,
                            spec=oracle)
    assert result.spec_success_rate == 1.0 and result.to_dict()["spec_success_rate"] == 1.0
    # a graph whose goal is the door: every chain succeeds, none satisfies the oracle
    short = SubgoalGraph.from_paths([[OUT, K2, DOOR]], avoid="At(Lava)")
    result = evaluate_chain(env, short, [OUT, K2, DOOR], solution(env), episodes=5, spec=oracle)
    assert result.success_rate == 1.0 and result.spec_success_rate == 0.0
    without = evaluate_chain(env, short, [OUT, K2, DOOR], solution(env), episodes=2)
    assert without.spec_success_rate is None and without.spec_successes is None


def test_a_budget_chain_is_the_trained_path_with_the_best_product_of_success():
    g = SubgoalGraph.from_paths([["s", "a", "t"], ["s", "b", "t"], ["s", "a", "b", "t"]])
    rates = {("s", "a"): 0.9, ("a", "t"): 0.3, ("s", "b"): 0.5, ("b", "t"): 0.5,
             ("a", "b"): 1.0}
    assert budget_chain(g, rates) == ["s", "a", "b", "t"]  # 0.45 beats 0.27 and 0.25
    rates[("a", "b")] = None  # never trained: no policy
    assert budget_chain(g, rates) == ["s", "a", "t"]
    tie = {**rates, ("s", "a"): 0.5, ("a", "t"): 0.5}  # 0.25 on both paths
    assert budget_chain(g, tie) == ["s", "a", "t"]  # of equal products, the first path
    assert budget_chain(g, {("s", "a"): 1.0, ("s", "b"): 1.0, ("a", "b"): 1.0}) is None
    assert budget_chain(g, {e: 0.0 for e in g.edges}) == g.paths()[0]  # zero is measured too
    # to a node other than the goal: the paths to it
    assert budget_chain(g, {("s", "a"): 0.4, ("s", "b"): 0.9, ("a", "b"): 1.0}, to="b") == \
        ["s", "b"]
    assert budget_chain(g, {("s", "a"): 0.4, ("a", "b"): 1.0}, to="b") == ["s", "a", "b"]
    assert budget_chain(g, {("s", "b"): 1.0}, to="a") is None
