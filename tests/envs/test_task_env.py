"""The whole-task, shaped and TSCL environments (lgts.envs.task_env) on scripted traces."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

import lgts.envs
from lgts.envs.edge_task import InteractionCounter
from lgts.envs.task_env import (
    TaskEnv,
    edge_tasks,
    env_step_limit,
    node_tasks,
    tscl_tasks,
    whole_task,
)
from lgts.errors import InputError, UnknownNameError
from lgts.graphs.shaping import GraphShaping
from lgts.loading import load_graph
from lgts.resources import specs_dir

OUT, K1, K2 = "At(OutsideRoom)", "Holding(Key_1)", "Holding(Key_2)"
DOOR, GOAL, LAVA = "Unlocked(Door)", "At(Green_Goal)", "At(Lava)"


class Scripted(gym.Env):
    """A labelled environment that reports a fixed label trace, whatever the actions."""

    def __init__(self, trace, size=5):
        self.trace = [frozenset(x) for x in trace]
        self.observation_space = spaces.Box(0, 255, (size, size, 3), np.uint8)
        self.action_space = spaces.Discrete(6)
        self.resets = 0
        self.t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.resets += 1
        self.t = 0
        return self.observation_space.sample() * 0, {"propositions": frozenset({OUT})}

    def step(self, action):
        letter = self.trace[min(self.t, len(self.trace) - 1)]
        self.t += 1
        obs = np.full(self.observation_space.shape, self.t, np.uint8)
        return obs, 0.0, False, False, {"propositions": letter}


@pytest.fixture(scope="module")
def loaded():
    return load_graph(specs_dir() / "doorkey" / "oracle.ltlf")


@pytest.fixture(scope="module")
def oracle(loaded):
    return loaded.graph


def play(env, steps):
    out = []
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(0)
        out.append((reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return out


def test_lfs_pays_the_paper_reward_on_the_goal_only(oracle):
    trace = [{OUT}, {OUT, K2}, {OUT, K2, DOOR}, {K2, DOOR, GOAL}]
    env = TaskEnv(Scripted(trace), [whole_task(oracle)], horizon=40)
    env.reset(seed=0)
    steps = play(env, 10)
    assert [r for r, *_ in steps] == pytest.approx([0, 0, 0, 1 - 0.9 * 4 / 40])
    reward, terminated, truncated, info = steps[-1]
    assert terminated and not truncated
    assert info["outcome"] == "success" and info["is_success"] and info["task"] == 0
    assert env.counter.count == 4


def test_the_avoid_condition_and_the_horizon_end_an_episode(oracle):
    env = TaskEnv(Scripted([{OUT}, {OUT, LAVA}]), [whole_task(oracle)], horizon=40)
    env.reset()
    (_, _, _, first), (reward, terminated, _, info) = play(env, 10)
    assert "outcome" not in first and not first["is_success"]
    assert terminated and reward == 0.0 and info["outcome"] == "avoid"
    env = TaskEnv(Scripted([{OUT}]), [whole_task(oracle)], horizon=7)
    env.reset()
    steps = play(env, 20)
    assert len(steps) == 7 and steps[-1][2] and steps[-1][3]["outcome"] == "timeout"


def test_agrs_adds_the_shaping_to_the_task_reward(oracle):
    trace = [{OUT, K2}, {OUT, K2, DOOR}, {K2, DOOR, GOAL}]
    shaping = GraphShaping(oracle)
    env = TaskEnv(Scripted(trace), [whole_task(oracle)], horizon=30, shaping=shaping)
    env.reset()
    rewards = [r for r, *_ in play(env, 5)]
    assert rewards == pytest.approx([1 / 3, 2 / 3, 1 + 1 - 0.9 * 3 / 30])
    assert env.shaped_return == pytest.approx(sum(rewards))
    env.reset()  # a new episode pays the first visits again
    assert play(env, 1)[0][0] == pytest.approx(1 / 3)


def test_observe_monitor_adds_the_automaton_state_as_a_channel(oracle):
    shaping = GraphShaping(oracle, "none")
    env = TaskEnv(Scripted([{OUT}, {OUT, K1}]), [whole_task(oracle)], horizon=30,
                  shaping=shaping, observe_monitor=True)
    assert env.observation_space.shape == (5, 5, 4)
    obs, _ = env.reset()
    assert (obs[:, :, 3] == shaping.monitor.initial + 1).all()
    env.step(0)
    obs, *_ = env.step(0)
    assert (obs[:, :, 3] == shaping.state + 1).all() and shaping.state != shaping.monitor.initial
    assert (obs[:, :, :3] == 2).all()  # the grid itself is untouched
    with pytest.raises(InputError, match="observe_monitor needs a shaping"):
        TaskEnv(Scripted([{OUT}]), [whole_task(oracle)], horizon=3, observe_monitor=True)


def test_tscl_tasks_switch_at_the_next_reset_and_show_in_the_task_channel(oracle):
    tasks = edge_tasks(oracle)
    assert [t.name for t in tasks] == [f"{s} -> {d}" for s, d in oracle.edges]
    assert [t.goal for t in tasks] == [d == oracle.goal for _, d in oracle.edges]
    base = Scripted([{OUT}, {OUT, K2}, {OUT, K2, DOOR}])
    env = TaskEnv(base, tasks, horizon=30, task_channel=True)
    assert env.observation_space.shape == (5, 5, 4)
    obs, info = env.reset()
    assert info["task"] == 0 and (obs[:, :, 3] == 1).all()
    env.set_task(3)  # Holding(Key_2) -> Unlocked(Door)
    obs, *_ = env.step(0)
    assert (obs[:, :, 3] == 1).all()  # the episode under way keeps its task
    obs, info = env.reset()
    assert base.resets == 2 and info["task"] == 3 and (obs[:, :, 3] == 4).all()
    # the episode starts from the environment's reset: no chaining to Holding(Key_2),
    # and the edge task's monitor needs the door from there
    assert env.counter.count == 1
    steps = play(env, 10)
    assert len(steps) == 3 and steps[-1][3]["outcome"] == "success"
    assert steps[-1][3]["task"] == 3
    # the sibling rule of the edge task still holds from the reset
    env.set_task(0)  # At(OutsideRoom) -> Holding(Key_1): Key_2 is a sibling
    env.reset()
    assert play(env, 10)[-1][3]["outcome"] == "sibling"
    with pytest.raises(InputError, match="task index"):
        env.set_task(len(tasks))


def test_the_appendix_tasks(loaded, oracle):
    tasks = node_tasks(oracle, loaded.oracle())
    assert [t.name for t in tasks] == [K1, K2, DOOR, "target"]
    assert [t.goal for t in tasks] == [False, False, False, True]
    assert [t.name for t in tscl_tasks(oracle, "appendix", loaded.oracle())] == \
        [t.name for t in tasks]
    env = TaskEnv(Scripted([{OUT}, {OUT, K1}]), tasks, horizon=10, task_channel=True)
    env.set_task(0)
    env.reset()
    assert play(env, 5)[-1][3]["outcome"] == "success"
    with pytest.raises(UnknownNameError, match="did you mean 'edges'"):
        tscl_tasks(oracle, "edge")


def test_pickles_mid_episode_without_the_counter(oracle):
    counter = InteractionCounter(5)
    env = TaskEnv(Scripted([{OUT}, {OUT, K2}, {K2, DOOR}]), [whole_task(oracle)], horizon=30,
                  counter=counter, shaping=GraphShaping(oracle))
    env.reset()
    env.step(0)
    env.step(0)
    back = pickle.loads(pickle.dumps(env))
    assert back.counter is None
    back.attach(counter)
    assert back.step(0)[1] == pytest.approx(2 / 3)
    assert counter.count == 8


def test_on_doorkey(oracle):
    base = lgts.envs.make("LgTS-DoorKey-v0", size=7)
    assert env_step_limit(base) == 490
    env = TaskEnv(base, [whole_task(oracle)], horizon=490)
    check_env(env, skip_render_check=True)
