"""Steps per second of the LgTS domains, against Minigrid's DoorKey-8x8 fully observed.

For each domain: the bare environment class, the same with ``LabellingWrapper``
(the labelling overhead is the difference), and the stack ``gymnasium.make`` returns
(``LabellingWrapper`` over Gymnasium's ``OrderEnforcing`` and ``PassiveEnvChecker``).
The anchor is ``MiniGrid-DoorKey-8x8-v0`` from ``gymnasium.make``, raw and with
``FullyObsWrapper`` + ``ImgObsWrapper`` (the observation the LgTS domains give
themselves).

Random actions in 0..5 from a fixed seed. The configurations of one group (the three
of a domain, or the two of the anchor, which runs before the domains and after them)
are stepped in turn with the same action, the order rotating from step to step, so
they follow the same trajectory and share whatever load the machine has; each call
is timed on its own, the slowest 1% of the calls of each configuration (preemptions)
are dropped, and an episode that ends is reset (timed as well).

Run from the repository root::

    PYTHONPATH=. .venv/bin/python bench/envs.py
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import gymnasium as gym
import minigrid  # noqa: F401  (registers MiniGrid-*)
import numpy as np
from minigrid.wrappers import FullyObsWrapper, ImgObsWrapper

import lgts.envs
from lgts.envs.labelling import LabellingWrapper

#: Figures measured earlier on the reference machine (steps/s).
ANCHOR_FULL = 7400
ANCHOR_RAW = 9900


def timer_cost_ns() -> float:
    """What one ``perf_counter_ns`` pair around nothing costs, to subtract."""
    clock = time.perf_counter_ns
    samples = []
    for _ in range(20000):
        start = clock()
        samples.append(clock() - start)
    return float(np.median(samples))


def run_group(envs: list[gym.Env], actions: list[int], seed: int, tare: float) -> list[float]:
    """Step ``envs`` in turn with the same actions; return each one's steps per second."""
    clock = time.perf_counter_ns
    times = np.zeros((len(envs), len(actions)))
    for env in envs:
        env.reset(seed=seed)
    order = list(enumerate(envs))
    for i, action in enumerate(actions):
        shift = i % len(order)
        for k, env in order[shift:] + order[:shift]:
            start = clock()
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
            times[k, i] = clock() - start - tare
    rates = []
    for row in times:
        kept = row[row <= np.percentile(row, 99)]
        rates.append(1e9 / kept.mean())
    return rates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=20000, help="steps per configuration")
    parser.add_argument("--seed", type=int, default=0, help="seed of actions and resets (0)")
    parser.add_argument("--size", type=int, default=None, help="grid size of the LgTS domains")
    args = parser.parse_args()

    actions = [int(a) for a in np.random.default_rng(args.seed).integers(0, 6, args.steps)]
    size = {} if args.size is None else {"size": args.size}
    tare = timer_cost_ns()

    def anchor() -> list[float]:
        group = [
            gym.make("MiniGrid-DoorKey-8x8-v0"),
            ImgObsWrapper(FullyObsWrapper(gym.make("MiniGrid-DoorKey-8x8-v0"))),
        ]
        return run_group(group, actions, args.seed, tare)

    anchors = [anchor()]
    rows = []
    for env_id in lgts.envs.ENV_IDS:
        made = gym.make(env_id, **size)
        cls = type(made.unwrapped)
        bare_env = cls(**size)
        group = [bare_env, LabellingWrapper(cls(**size)), made]
        rows.append((env_id, bare_env.width, *run_group(group, actions, args.seed, tare)))
    anchors.append(anchor())
    raw, full = np.mean(anchors, axis=0)

    print(f"steps/s over {args.steps} random steps, seed {args.seed}")
    print(f"anchor MiniGrid-DoorKey-8x8-v0 (mean of a run before and one after): raw {raw:,.0f}, "
          f"FullyObs+ImgObs {full:,.0f} (reference machine: raw {ANCHOR_RAW:,}, "
          f"full {ANCHOR_FULL:,})")
    header = (f"{'domain':<28} {'size':>4} {'bare':>9} {'labelled':>9} {'make()':>9} "
              f"{'+us/step':>8} {'overhead':>8} {'x anchor':>8}")
    print(header)
    print("-" * len(header))
    for env_id, width, bare, labelled, stack in rows:
        extra_us = (1 / labelled - 1 / bare) * 1e6
        overhead = (bare / labelled - 1) * 100
        print(f"{env_id:<28} {width:>4} {bare:>9,.0f} {labelled:>9,.0f} {stack:>9,.0f} "
              f"{extra_us:>8.2f} {overhead:>7.1f}% {labelled / full:>7.1f}x")
    print("+us/step, overhead: what LabellingWrapper adds to a bare step, in microseconds and "
          "in % of the bare step (target < 10%)\nx anchor: labelled steps/s over the anchor's "
          "FullyObs+ImgObs steps/s, both from this run")


if __name__ == "__main__":
    main()
