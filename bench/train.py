"""Training throughput: the teacher and PPO student against plain PPO on the same env.

Three configurations, stepped in turn one rollout (``n_steps * n_envs`` steps) at a
time so they share whatever load the machine has (the order rotates each round):

- ``plain``: stable-baselines3 PPO on ``DummyVecEnv`` copies of the labelled
  environment under a ``TimeLimit`` of ``T`` steps, with the student's PPO settings
  and CNN (``lgts.rl.student.ppo_settings``);
- ``teacher``: the LgTS teacher (epsilon-greedy) driving :class:`PPOStudent` on the
  sub-goal graph, one teacher step per round (``EdgeTaskEnv``, the shared counter,
  the episode window, the teacher's bookkeeping: everything ``lgts train`` runs
  except checkpoints);
- ``threads`` (``--compare-threads N``): ``plain`` again with N torch threads;
- ``anchor``: the same PPO on Minigrid's ``MiniGrid-DoorKey-8x8-v0`` with
  ``FullyObsWrapper`` + ``ImgObsWrapper``, the setting of the reference figure
  (``ANCHOR``, steps/s with 8 ``DummyVecEnv`` copies on 2 cores).

Each configuration's first rollout is a warm-up and not timed. The teacher's rounds
train the start node's out-edges (no chaining: chained resets cost an extra policy
forward pass per step, which plain PPO has no counterpart for; that call is timed
separately). Also timed: one checkpoint of the run.

Run from the repository root::

    PYTHONPATH=. .venv/bin/python bench/train.py
    PYTHONPATH=. .venv/bin/python bench/train.py --rounds 40 --threads 2
"""

from __future__ import annotations

import argparse
import functools
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import gymnasium as gym
import minigrid  # noqa: F401  (registers MiniGrid-*)
import numpy as np
import torch
from gymnasium.wrappers import TimeLimit
from minigrid.wrappers import FullyObsWrapper, ImgObsWrapper
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

import lgts.envs
from lgts.curriculum import Teacher, TeacherConfig
from lgts.resources import specs_dir
from lgts.rl.rundir import load_graph
from lgts.rl.student import EdgePolicy, PPOStudent, ppo_settings

#: Steps/s of SB3 PPO with a small CNN on DoorKey-8x8, 8 DummyVecEnv copies, 2 cores
#: (the figure of the project's tracker issue 5).
ANCHOR = 2600


def plain_ppo(make_env, n_envs: int, seed: int) -> PPO:
    settings = ppo_settings()
    policy = settings.pop("policy")
    venv = DummyVecEnv([make_env for _ in range(n_envs)])
    return PPO(policy, venv, seed=seed, device="cpu", verbose=0, **settings)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="LgTS-DoorKey-v0")
    parser.add_argument("--size", type=int, default=None, help="grid size (env default)")
    parser.add_argument("--graph", default=str(specs_dir() / "doorkey" / "llm.json"))
    parser.add_argument("--rounds", type=int, default=30, help="timed rollouts per config")
    parser.add_argument("--n-envs", type=int, default=8)
    parser.add_argument("--horizon", type=int, default=100)
    parser.add_argument("--threads", type=int, default=1, help="torch threads (1)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-anchor", action="store_true", help="skip the Minigrid anchor")
    parser.add_argument("--compare-threads", type=int, default=None, metavar="N",
                        help="also time plain PPO with N torch threads, interleaved")
    args = parser.parse_args()

    torch.set_num_threads(args.threads)
    kwargs = {} if args.size is None else {"size": args.size}
    make_labelled = functools.partial(lgts.envs.make, args.env, **kwargs)
    rollout = ppo_settings()["n_steps"] * args.n_envs

    plain = plain_ppo(lambda: TimeLimit(make_labelled(), args.horizon), args.n_envs, args.seed)
    graph, _ = load_graph(args.graph)
    student = PPOStudent(make_labelled, graph, n_envs=args.n_envs, horizon=args.horizon,
                         seed=args.seed)
    teacher = Teacher(graph, student, TeacherConfig(interactions_per_step=rollout),
                      seed=args.seed, callbacks=[student.observe])
    configs: dict[str, tuple] = {
        "plain": (lambda: plain.learn(rollout, reset_num_timesteps=False),
                  lambda: plain.num_timesteps),
        "teacher": (teacher.step, lambda: student.counter.count),
    }
    if not args.no_anchor:
        anchor = plain_ppo(lambda: ImgObsWrapper(FullyObsWrapper(
            TimeLimit(gym.make("MiniGrid-DoorKey-8x8-v0"), args.horizon))), args.n_envs,
            args.seed)
        configs["anchor"] = (lambda: anchor.learn(rollout, reset_num_timesteps=False),
                             lambda: anchor.num_timesteps)

    if args.compare_threads:
        other = plain_ppo(lambda: TimeLimit(make_labelled(), args.horizon), args.n_envs,
                          args.seed)

        def threaded() -> None:
            torch.set_num_threads(args.compare_threads)
            try:
                other.learn(rollout, reset_num_timesteps=False)
            finally:
                torch.set_num_threads(args.threads)

        configs["threads"] = (threaded, lambda: other.num_timesteps)
    names = list(configs)
    seconds = dict.fromkeys(names, 0.0)
    steps = dict.fromkeys(names, 0)
    for name in names:  # warm-up
        configs[name][0]()
    for r in range(args.rounds):
        shift = r % len(names)
        for name in names[shift:] + names[:shift]:
            run, count = configs[name]
            before = count()
            start = time.perf_counter()
            run()
            seconds[name] += time.perf_counter() - start
            steps[name] += count() - before
    rate = {name: steps[name] / seconds[name] for name in names}

    # one checkpoint of the teacher run, and the cost of a chained step's policy call
    with tempfile.TemporaryDirectory() as folder:
        student.checkpoint_dir = Path(folder)
        start = time.perf_counter()
        teacher.state_dict(include_student=True)
        checkpoint_s = time.perf_counter() - start
    edge = next(iter(student.learners))
    policy = EdgePolicy(student.model(edge))
    env = make_labelled()
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    calls = 2000
    start = time.perf_counter()
    for _ in range(calls):
        policy(obs, rng)
    chain_us = (time.perf_counter() - start) / calls * 1e6

    size = make_labelled().unwrapped.width
    print(f"steps/s over {args.rounds} rollouts of {rollout} steps per configuration "
          f"({args.n_envs} DummyVecEnv copies, torch threads {args.threads}, T={args.horizon})")
    print(f"{'configuration':<48} {'steps/s':>9} {'vs plain':>9}")
    labels = {"plain": f"plain PPO, {args.env} size {size}",
              "teacher": f"teacher + PPOStudent, {args.env} size {size}",
              "anchor": "plain PPO, MiniGrid-DoorKey-8x8 FullyObs",
              "threads": f"plain PPO, {args.compare_threads} torch threads"}
    for name in names:
        print(f"{labels[name]:<48} {rate[name]:>9,.0f} {rate[name] / rate['plain']:>8.3f}x")
    print(f"teacher machinery: teacher / plain = {rate['teacher'] / rate['plain']:.3f} "
          f"(target: at least 0.90, at most 10% slower)")
    if "anchor" in rate:
        print(f"anchor on this machine: {rate['anchor']:,.0f} steps/s (reference {ANCHOR:,}: "
              f"{rate['anchor'] / ANCHOR:.2f}x)")
    print(f"checkpoint of {len(student.learners)} edge model(s) + environments: "
          f"{checkpoint_s * 1000:.0f} ms; a chain policy call: {chain_us:.0f} us")


if __name__ == "__main__":
    main()
