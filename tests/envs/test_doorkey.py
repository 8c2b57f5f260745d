from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest

import lgts.envs  # noqa: F401  (registers the ids)
from lgts.envs.doorkey import DoorKeyEnv
from lgts.errors import InputError
from lgts.logic import holds, parse, parse_file
from lgts.resources import specs_dir
from tests.envs.walking import (
    DOORKEY_ORACLE,
    FORWARD,
    PICKUP,
    TOGGLE,
    Walker,
    documented_cells,
    expect_doorkey,
    plan,
)

ORACLE = parse(DOORKEY_ORACLE)
SHIPPED = parse_file(specs_dir() / "doorkey" / "oracle.ltlf")


def solve(walker, key_name):
    """Pick up ``key_name``, unlock the door, walk through it to the goal."""
    env = walker.base
    key = env.key_1 if key_name == "Key_1" else env.key_2
    walker.go(key.cur_pos)
    walker.act(PICKUP, held=key_name)
    walker.go(env.door.cur_pos)
    walker.act(TOGGLE, flag="Unlocked(Door)")
    walker.act(FORWARD)
    assert "At(Door)" in walker.trace[-1]
    goal = documented_cells(env.width)["goal"]
    walker.go(goal, into=True)
    assert walker.terminated and walker.reward > 0


@pytest.mark.parametrize("size", [7, 10], ids=["size7", "size10"])
@pytest.mark.parametrize("key_name", ["Key_1", "Key_2"])
def test_scripted_solution_labels_and_oracle_accepts(size, key_name):
    env = gym.make("LgTS-DoorKey-v0", size=size)
    walker = Walker(env, expect_doorkey(size), seed=3)
    solve(walker, key_name)
    assert walker.trace[0] == {"At(OutsideRoom)"}
    assert walker.trace[-1] == {f"Holding({key_name})", "Unlocked(Door)", "At(Green_Goal)"}
    assert holds(ORACLE, walker.trace)
    assert holds(SHIPPED, walker.trace)


@pytest.mark.parametrize("size", [7, 10], ids=["size7", "size10"])
def test_walk_into_lava_ends_the_episode_and_oracle_rejects(size):
    env = gym.make("LgTS-DoorKey-v0", size=size)
    walker = Walker(env, expect_doorkey(size), seed=0)
    lava = min(documented_cells(size)["lava"])
    walker.go(lava, into=True)
    assert walker.terminated and walker.reward == 0
    assert "At(Lava)" in walker.trace[-1]
    assert not holds(ORACLE, walker.trace)
    assert not holds(SHIPPED, walker.trace)


def test_key_then_lava_is_rejected_even_after_the_goal_subgoals():
    env = gym.make("LgTS-DoorKey-v0", size=10)
    walker = Walker(env, expect_doorkey(10), seed=1)
    walker.go(walker.base.key_1.cur_pos)
    walker.act(PICKUP, held="Key_1")
    walker.go(min(documented_cells(10)["lava"]), into=True)
    assert walker.trace[-1] == {"At(OutsideRoom)", "Holding(Key_1)", "At(Lava)"}
    assert not holds(ORACLE, walker.trace)


def test_the_door_stays_locked_without_a_key_and_either_key_opens_it():
    env = DoorKeyEnv(size=10)
    env.reset(seed=0)
    for action in plan(env, env.door.cur_pos):
        env.step(action)
    env.step(TOGGLE)
    assert env.door.is_locked and "Unlocked(Door)" not in env.propositions()
    for key in ("key_1", "key_2"):
        env.reset(seed=0)
        for action in plan(env, getattr(env, key).cur_pos) + [PICKUP]:
            env.step(action)
        for action in plan(env, env.door.cur_pos) + [TOGGLE]:
            env.step(action)
        assert not env.door.is_locked and env.door.is_open


def test_unlocked_stays_true_when_the_door_is_closed_again():
    env = DoorKeyEnv(size=7)
    env.reset(seed=0)
    for action in plan(env, env.key_2.cur_pos) + [PICKUP]:
        env.step(action)
    for action in plan(env, env.door.cur_pos) + [TOGGLE, TOGGLE]:
        env.step(action)
    assert not env.door.is_open
    assert "Unlocked(Door)" in env.propositions()


def test_layout_matches_the_docstring_and_is_reproducible():
    for size in (7, 8, 10, 12, 16):
        env = DoorKeyEnv(size=size)
        env.reset(seed=0)
        cells = documented_cells(size)
        assert tuple(env.door.cur_pos) == cells["door"]
        assert tuple(env.key_1.cur_pos) == cells["key_1"]
        assert tuple(env.key_2.cur_pos) == cells["key_2"]
        lava = {(x, y) for x in range(size) for y in range(size)
                if env.grid.get(x, y) is not None and env.grid.get(x, y).type == "lava"}
        assert lava == cells["lava"]
        assert env.grid.get(*cells["goal"]).type == "goal"
        # every sub-goal is reachable from the start
        for target in (env.key_1.cur_pos, env.key_2.cur_pos, env.door.cur_pos):
            assert plan(env, target) is not None
    first = DoorKeyEnv(size=10)
    second = DoorKeyEnv(size=10)
    a, _ = first.reset(seed=42)
    b, _ = second.reset(seed=42)
    np.testing.assert_array_equal(a, b)
    starts = set()
    for seed in range(20):
        first.reset(seed=seed)
        starts.add((tuple(int(v) for v in first.agent_pos), first.agent_dir))
    assert len(starts) > 5


def test_key_1_to_door_is_much_longer_than_key_2_to_door():
    env = DoorKeyEnv()
    assert env.width == 10
    lengths = {}
    for key in ("key_1", "key_2"):
        env.reset(seed=0)
        for action in plan(env, getattr(env, key).cur_pos) + [PICKUP]:
            env.step(action)
        lengths[key] = len(plan(env, env.door.cur_pos)) + 1
    assert lengths["key_1"] >= 3 * lengths["key_2"]


def test_random_policy_reaches_the_door_from_key_2_not_from_key_1():
    """The exploration gap that makes Key_1 -> Door slow to learn at the default size."""
    rates = {}
    for key in ("key_1", "key_2"):
        base = DoorKeyEnv()
        base.reset(seed=0)
        for action in plan(base, getattr(base, key).cur_pos) + [PICKUP]:
            base.step(action)
        rng = np.random.default_rng(0)
        successes = 0
        for _ in range(150):
            env = copy.deepcopy(base)
            for _ in range(150):
                env.step(int(rng.integers(6)))
                labels = env.propositions()
                if "Unlocked(Door)" in labels or "At(Lava)" in labels:
                    successes += "Unlocked(Door)" in labels
                    break
        rates[key] = successes / 150
    assert rates["key_2"] > 0.02
    assert rates["key_1"] < rates["key_2"] / 4


def test_one_object_at_a_time():
    env = DoorKeyEnv(size=10)
    env.reset(seed=0)
    for action in plan(env, env.key_2.cur_pos) + [PICKUP]:
        env.step(action)
    for action in plan(env, env.key_1.cur_pos) + [PICKUP]:
        env.step(action)
    assert env.carrying is env.key_2
    assert env.propositions() == {"At(OutsideRoom)", "Holding(Key_2)"}


def test_truncates_after_max_steps():
    env = gym.make("LgTS-DoorKey-v0", size=7, max_steps=5)
    env.reset(seed=0)
    for i in range(5):
        *_, truncated, info = env.step(0)
        assert truncated == (i == 4)
        assert info["propositions"] == {"At(OutsideRoom)"}


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"size": 6}, InputError, "size must be at least 7.*6"),
        ({"size": 7.0}, TypeError, "size must be an int"),
        ({"max_steps": 0}, InputError, "max_steps must be an integer >= 1, got 0"),
        ({"max_steps": "10"}, TypeError, "max_steps must be an int"),
    ],
    ids=["too-small", "float-size", "zero-steps", "str-steps"],
)
def test_bad_keywords(kwargs, error, match):
    with pytest.raises(error, match=match):
        DoorKeyEnv(**kwargs)


def test_action_outside_the_six_is_refused():
    env = DoorKeyEnv(size=7)
    env.reset(seed=0)
    with pytest.raises(InputError, match="action must be in 0..5, got 6"):
        env.step(6)
