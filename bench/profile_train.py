"""Where the time of one LgTS training run goes, by bucket.

Runs :class:`lgts.rl.run.TrainingRun` (the code ``lgts train`` runs, checkpoints
included) for ``--max-steps`` teacher steps and splits the wall-clock time into
exclusive buckets by timing the functions that define them (a bucket's time excludes
the time of any other bucket's function it calls, so the rows add up to the total):

- ``env step/reset``: Minigrid's own ``step`` and ``reset`` (``MiniGridEnv``, with the
  domain's ``FullyObservedMiniGridEnv`` override and observation), layout generation
  included;
- ``labelling``: the domain's ``propositions()`` (``lgts/envs/labelling.py`` reads it
  after every step and reset);
- ``edge monitors``: ``EdgeMonitor.step`` (the trained edge's and the chain's; the method
  is :class:`~lgts.graphs.monitor.TaskMonitor`'s, timed there);
- ``chain forward``: ``EdgePolicy.__call__``, the learned policies that drive a reset to
  the edge's source (``run_chain``); their environment steps count as ``env step``;
- ``rollout policy forward``: the learning policy's ``forward`` while collecting rollouts;
- ``rollout overhead``: the rest of SB3's ``collect_rollouts`` (VecEnv, the edge-task
  wrapper, the rollout buffer, callbacks, tensor conversions);
- ``PPO update``: SB3's ``PPO.train``;
- ``checkpoint``: ``TrainingRun.checkpoint`` (models, pickled environments, state);
- ``other``: the rest (the teacher, model creation, ``learn`` set-up).

The timers cost about a microsecond per call; the shares are the robust figure on a
loaded machine. ``--cprofile FILE`` also runs the whole thing under cProfile, writes the
stats to FILE and prints the top functions by own time (cProfile's per-call overhead
inflates Python-heavy buckets, so take the bucket table from a run without it).

Run from the repository root::

    PYTHONPATH=. .venv/bin/python bench/profile_train.py
    PYTHONPATH=. .venv/bin/python bench/profile_train.py --max-steps 20 --cprofile /tmp/p.prof
"""

from __future__ import annotations

import argparse
import functools
import os
import tempfile
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from minigrid.minigrid_env import MiniGridEnv
from stable_baselines3 import PPO
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.policies import ActorCriticPolicy

import lgts.envs
from lgts.envs.doorkey import FullyObservedMiniGridEnv
from lgts.graphs.monitor import TaskMonitor
from lgts.resources import specs_dir
from lgts.rl.run import TrainingRun
from lgts.rl.rundir import RunConfig
from lgts.rl.student import EdgePolicy

ENV = "env step/reset"
LABEL = "labelling"
MONITOR = "edge monitors"
CHAIN = "chain forward"
FORWARD = "rollout policy forward"
ROLLOUT = "rollout overhead"
TRAIN = "PPO update"
CHECKPOINT = "checkpoint"
OTHER = "other"
BUCKETS = (ENV, LABEL, MONITOR, CHAIN, FORWARD, ROLLOUT, TRAIN, CHECKPOINT)


class BucketTimer:
    """Exclusive wall-clock time per bucket, from wrapped functions.

    A stack of the open calls keeps the buckets exclusive: a call's time minus the time
    of the wrapped calls inside it goes to its bucket.
    """

    def __init__(self) -> None:
        self.seconds = dict.fromkeys(BUCKETS, 0.0)
        self.calls = dict.fromkeys(BUCKETS, 0)
        self._children: list[float] = []
        self._open: list[str] = []
        self._patched: list[tuple[type, str, Any]] = []

    def wrap(self, owner: type, name: str, bucket: str) -> None:
        """Replace ``owner.name`` by a timed version that charges ``bucket``."""
        original = owner.__dict__[name]
        seconds, calls, children, open_ = self.seconds, self.calls, self._children, self._open
        clock = time.perf_counter

        @functools.wraps(original)
        def timed(*args: Any, **kwargs: Any) -> Any:
            outer = open_[-1] if open_ else None
            open_.append(bucket)
            children.append(0.0)
            start = clock()
            try:
                return original(*args, **kwargs)
            finally:
                elapsed = clock() - start
                inner = children.pop()
                open_.pop()
                seconds[bucket] += elapsed - inner
                if outer != bucket:  # a call within its own bucket is not counted again
                    calls[bucket] += 1
                if children:
                    children[-1] += elapsed

        setattr(owner, name, timed)
        self._patched.append((owner, name, original))

    def restore(self) -> None:
        """Put the original functions back."""
        for owner, name, original in reversed(self._patched):
            setattr(owner, name, original)
        self._patched.clear()


def instrument(timer: BucketTimer, env_class: type) -> None:
    """Wrap the functions of every bucket (``env_class``: the domain's unwrapped class)."""
    for owner in (MiniGridEnv, FullyObservedMiniGridEnv):
        for name in ("step", "reset"):
            if name in owner.__dict__:
                timer.wrap(owner, name, ENV)
    for owner in env_class.__mro__:
        if "propositions" in owner.__dict__:
            timer.wrap(owner, "propositions", LABEL)
            break
    timer.wrap(TaskMonitor, "step", MONITOR)  # EdgeMonitor inherits it
    timer.wrap(EdgePolicy, "__call__", CHAIN)
    timer.wrap(ActorCriticPolicy, "forward", FORWARD)
    timer.wrap(OnPolicyAlgorithm, "collect_rollouts", ROLLOUT)
    timer.wrap(PPO, "train", TRAIN)
    timer.wrap(TrainingRun, "checkpoint", CHECKPOINT)


def table(timer: BucketTimer, total: float) -> list[tuple[str, int | None, float, float]]:
    """Rows (bucket, calls, seconds, share), ``other`` and the total last."""
    rows = [(name, timer.calls[name], timer.seconds[name], timer.seconds[name] / total)
            for name in BUCKETS]
    rest = total - sum(timer.seconds.values())
    rows.append((OTHER, None, rest, rest / total))
    rows.append(("total", None, total, 1.0))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="LgTS-DoorKey-v0")
    parser.add_argument("--size", type=int, default=None, help="grid size (env default)")
    parser.add_argument("--graph", default=str(specs_dir() / "doorkey" / "llm.json"))
    parser.add_argument("--max-steps", type=int, default=60, help="teacher steps (60)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default 1)")
    parser.add_argument("--cprofile", default=None, metavar="FILE",
                        help="also profile with cProfile and write its stats to FILE")
    parser.add_argument("--top", type=int, default=25, help="cProfile rows to print")
    args = parser.parse_args()

    env_kwargs = {} if args.size is None else {"size": args.size}
    config = RunConfig(env=args.env, graph=args.graph, env_kwargs=env_kwargs,
                       seed=args.seed, threads=args.threads)
    env_class = type(lgts.envs.make(args.env, **env_kwargs).unwrapped)
    timer = BucketTimer()
    with tempfile.TemporaryDirectory(prefix="lgts-profile-") as tmp:
        run = TrainingRun.create(Path(tmp) / "run", config)
        instrument(timer, env_class)
        profiler = None
        if args.cprofile:
            import cProfile

            profiler = cProfile.Profile()
        start = time.perf_counter()
        try:
            if profiler is not None:
                profiler.enable()
            run.run(max_steps=args.max_steps)
        finally:
            if profiler is not None:
                profiler.disable()
            total = time.perf_counter() - start
            timer.restore()
        teacher = run.teacher
        interactions = run.student.counter.count
        chain = run.student.chain_stats()
        learned = sorted(teacher.learned) if teacher is not None else []

    print(f"{args.env} {env_kwargs or '(default size)'}, {Path(args.graph).name}, "
          f"seed {args.seed}: {teacher.steps if teacher else 0} teacher steps, "
          f"{interactions} interactions in {total:.1f} s = "
          f"{interactions / total:.0f} interactions/s")
    print(f"learned edges: {learned}")
    print(f"chain stats (edge: attempts, failures, aborts): {chain}")
    print(f"chain forward passes: {timer.calls[CHAIN]} "
          f"({timer.calls[CHAIN] / max(interactions, 1):.1%} of interactions)")
    print()
    print("| bucket | calls | s | share |")
    print("|---|---|---|---|")
    for name, calls, seconds, share in table(timer, total):
        shown = "" if calls is None else str(calls)
        print(f"| {name} | {shown} | {seconds:.1f} | {share:.1%} |")
    if profiler is not None:
        import pstats

        profiler.dump_stats(args.cprofile)
        print()
        pstats.Stats(args.cprofile).sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
