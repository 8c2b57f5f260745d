from __future__ import annotations

import gymnasium as gym
import pytest

import lgts.envs  # noqa: F401  (registers the ids)
from lgts.envs.distractors import DoorKeyDistractorsEnv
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
SHIPPED = parse_file(specs_dir() / "doorkey_distractors" / "oracle.ltlf")


def test_scripted_walk_with_a_distractor_in_hand():
    env = gym.make("LgTS-DoorKeyDistractors-v0", size=10)
    walker = Walker(env, expect_doorkey(10), seed=0)
    base = walker.base
    apple = base.items["Apple"]
    walker.go(apple.cur_pos)
    walker.act(PICKUP, held="Apple")
    # holding the apple, the key cannot be picked up
    walker.go(base.key_2.cur_pos)
    walker.act(PICKUP)
    assert base.carrying is apple
    walker.drop_somewhere()
    walker.go(base.key_2.cur_pos)
    walker.act(PICKUP, held="Key_2")
    walker.go(base.door.cur_pos)
    walker.act(TOGGLE, flag="Unlocked(Door)")
    walker.act(FORWARD)
    walker.go(documented_cells(10)["goal"], into=True)
    assert walker.terminated and walker.reward > 0
    assert {"Holding(Apple)"} in [labels - {"At(OutsideRoom)"} for labels in walker.trace]
    assert holds(ORACLE, walker.trace)
    assert holds(SHIPPED, walker.trace)


@pytest.mark.parametrize("name", ["Apple", "Plate", "Fruit"])
def test_each_item_can_be_held(name):
    env = gym.make("LgTS-DoorKeyDistractors-v0")
    walker = Walker(env, expect_doorkey(10), seed=5)
    walker.go(walker.base.items[name].cur_pos)
    walker.act(TOGGLE)  # toggling an item does nothing (the plate stays a plate)
    walker.act(PICKUP, held=name)
    walker.drop_somewhere()


@pytest.mark.parametrize("count", [1, 2, 3])
def test_num_distractors_sets_the_items_and_atoms(count):
    env = gym.make("LgTS-DoorKeyDistractors-v0", num_distractors=count)
    env.reset(seed=0)
    base = env.unwrapped
    names = ("Apple", "Plate", "Fruit")[:count]
    assert tuple(base.items) == names
    assert env.atoms == base.ATOMS - {
        f"Holding({n})" for n in ("Apple", "Plate", "Fruit")[count:]
    }
    types = [base.grid.get(*obj.cur_pos).type for obj in base.items.values()]
    assert types == ["ball", "box", "ball"][:count]


@pytest.mark.parametrize("size", [8, 9, 10, 12])
def test_items_never_cut_off_a_subgoal(size):
    for seed in range(25):
        env = DoorKeyDistractorsEnv(size=size)
        env.reset(seed=seed)
        for target in (env.key_1.cur_pos, env.key_2.cur_pos, env.door.cur_pos):
            assert plan(env, target) is not None, (size, seed, target)
        for obj in env.items.values():
            assert obj.cur_pos[0] < env.wall_x


def test_same_seed_same_layout_other_seeds_differ():
    layouts = set()
    for seed in (0, 0, 1, 2, 3):
        env = DoorKeyDistractorsEnv()
        env.reset(seed=seed)
        layouts.add((seed, tuple(tuple(int(v) for v in o.cur_pos) for o in env.items.values())))
    assert len(layouts) == 4
    assert len({cells for _, cells in layouts}) > 1


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"num_distractors": 0}, InputError,
         r"num_distractors must be an integer in \[1, 3\], got 0"),
        ({"num_distractors": 4}, InputError,
         r"num_distractors must be an integer in \[1, 3\], got 4"),
        ({"num_distractors": "3"}, TypeError, "must be an int"),
        ({"size": 7}, InputError, "at least 8"),
    ],
    ids=["zero", "four", "str", "too-small"],
)
def test_bad_keywords(kwargs, error, match):
    with pytest.raises(error, match=match):
        DoorKeyDistractorsEnv(**kwargs)
