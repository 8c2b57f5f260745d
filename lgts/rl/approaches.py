"""The paper's single-policy baselines as training runs: LFS, AgRS, LgRS and TSCL.

Each trains one PPO policy (built by :func:`lgts.rl.student.build_ppo`, the same
settings and GridCNN as LgTS and AgTS) on a :class:`~lgts.envs.task_env.TaskEnv` over
``n_envs`` copies of the environment, and keeps its run directory exactly as
:class:`~lgts.rl.run.TrainingRun` does (``run.json``, ``checkpoint/``, ``curves.csv``,
``policies/``, ``result.json``, ``stats.json``):

- ``lfs``: the whole task ``F(goal) & G(!avoid)`` of the graph, reward
  ``1 - 0.9 t / T_full`` on reaching the goal; ``T_full`` is ``full_horizon``, by
  default the environment's own step limit (1000 on DoorKey size 10).
- ``agrs`` / ``lgrs``: LFS plus the graph's shaping (:mod:`lgts.graphs.shaping`,
  ``first-visit`` or ``potential``) from the oracle graph (a spec) or the LLM's graph
  (an llm.json). ``observe_monitor`` adds the automaton state as a channel.
- ``tscl``: Matiisen et al.'s teacher-student curriculum: the tasks of
  :func:`~lgts.envs.task_env.tscl_tasks` (every edge of the oracle graph, or the
  appendix's), each episode from the environment's reset, one shared policy with a task
  channel; the teacher (``config.teacher``, ``progress`` for TSCL: the
  learning-progress teacher of :mod:`lgts.curriculum.strategies`) picks the task of
  each step, which the episodes started from then on play.

A *step* trains the policy for ``interactions_per_step`` interactions (whole PPO
rollouts: one rollout of ``n_steps * n_envs`` = 1024 by default) on the chosen task
and writes one row of ``curves.csv`` for it (``q``: ``alpha * g + (1 - alpha) * q``
over the task's returns ``g``, the teacher's Q for TSCL). A run *converges* when the
success rate of the last ``window`` goal-task episodes (all of them a full window)
reaches ``eta``; it stops then or when the budget is spent. Every training step of
every environment is counted; the final evaluation (``eval_episodes`` episodes of the
goal task from the environment's reset, sampled actions unless ``eval_deterministic``)
is run whether or not the run converged, and its steps are reported apart, in
``stats.json``. ``result.json`` has the schema of LgTS's, with one pseudo-edge
``start -> goal``.

Checkpoints (every ``checkpoint_every`` steps and at the end) hold the model, the
pickled environments (mid-episode states and RNGs), the episode windows, the teacher's
state and the global RNG states, so a run killed at any moment resumes where its last
checkpoint left it and, on the same machine, ends with the same ``result.json``.
"""

from __future__ import annotations

import csv
import io
import os
import pickle
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv

from lgts.curriculum.result import CurriculumResult, EdgeRecord, EdgeStatus, result_dict
from lgts.curriculum.strategies import TeacherStrategy, make_strategy
from lgts.curriculum.student import StudentReport, window_stats
from lgts.envs.edge_task import InteractionCounter
from lgts.envs.labelling import PROPOSITIONS
from lgts.envs.task_env import Task, TaskEnv, env_step_limit, tscl_tasks, whole_task
from lgts.errors import InputError
from lgts.graphs.monitor import Monitor
from lgts.graphs.shaping import GraphShaping, ShapingMode
from lgts.graphs.subgoal import Edge, SubgoalGraph
from lgts.io import atomic_write, read_json, write_json
from lgts.rl.evaluate import ChainEvaluation
from lgts.rl.integrity import DamagedRunFile, acquire, reading, release
from lgts.rl.rundir import (
    CHECKPOINT_DIR,
    CURVE_COLUMNS,
    CURVES_FILE,
    EVALUATED_CHAIN_KEY,
    POLICIES_DIR,
    RESULT_FILE,
    RUN_FILE,
    SINGLE_POLICY_APPROACHES,
    STATE_FILE,
    STATS_FILE,
    RunConfig,
    add_platform,
    checked_platforms,
    env_factory,
    policy_file,
    read_run,
    read_stats_for_update,
    record_evaluation,
    refuse_lost_checkpoint,
    run_seeds,
)
from lgts.rl.student import (
    EdgePolicy,
    build_ppo,
    global_rng_state,
    model_bytes,
    set_global_rng_state,
)
from lgts.validate import check_int

__all__ = ["PolicyRun", "create_run", "evaluate_policy", "evaluate_saved_run", "open_run"]

#: The ``format`` tag of a single-policy run's ``state.json``.
STATE_FORMAT = "lgts.policy-run/1"


def create_run(directory: str | os.PathLike[str], config: RunConfig,
               graph: SubgoalGraph | None = None, *,
               tensorboard: str | os.PathLike[str] | None = None) -> Any:
    """A new run of any approach: a :class:`PolicyRun` or a ``TrainingRun``.

    ``tensorboard``: a folder for stable-baselines3's TensorBoard logs (None: none).
    """
    if config.approach in SINGLE_POLICY_APPROACHES:
        return PolicyRun.create(directory, config, graph, tensorboard=tensorboard)
    from lgts.rl.run import TrainingRun

    return TrainingRun.create(directory, config, graph, tensorboard=tensorboard)


def full_horizon(config: RunConfig) -> int:
    """``T_full`` of a single-policy run: ``full_horizon``, else the environment's step limit.

    Raises:
        InputError: ``full_horizon`` is None and the environment states no step limit.
    """
    if config.full_horizon is not None:
        return config.full_horizon
    env = env_factory(config)()
    try:
        limit = env_step_limit(env)
    finally:
        env.close()
    if limit is None:
        raise InputError(f"{config.env} states no step limit; set full_horizon "
                         "(--full-horizon T)")
    return limit


def resolve_full_horizon(config: RunConfig) -> RunConfig:
    """``config`` with ``full_horizon`` set (:func:`full_horizon`).

    A new single-policy run stores the resolved value in ``run.json``.

    Raises:
        InputError: ``full_horizon`` is None and the environment states no step limit.
    """
    from dataclasses import replace

    if config.full_horizon is not None:
        return config
    return replace(config, full_horizon=full_horizon(config))


def open_run(directory: str | os.PathLike[str], *,
             tensorboard: str | os.PathLike[str] | None = None) -> Any:
    """The run in ``directory`` where its last checkpoint left it, of whatever approach."""
    config, _ = read_run(directory)
    if config.approach in SINGLE_POLICY_APPROACHES:
        return PolicyRun.open(directory, tensorboard=tensorboard)
    from lgts.rl.run import TrainingRun

    return TrainingRun.open(directory, tensorboard=tensorboard)


class TaskEpisodes(BaseCallback):
    """Records every finished episode in its task's window: ``(success, task return)``."""

    def __init__(self, run: PolicyRun) -> None:
        super().__init__(verbose=0)
        self.run = run

    def _on_step(self) -> bool:
        dones = self.locals["dones"]
        if dones.any():
            infos = self.locals["infos"]
            for i in np.flatnonzero(dones):
                self.run.record(infos[i])
        return True


class PolicyRun:
    """A single-policy training run kept in a directory (see the module docstring).

    Build one with :meth:`create` or :meth:`open`, then call :meth:`run`.

    Args:
        directory: the run directory.
        config: the settings (``approach`` one of ``lfs``, ``tscl``, ``agrs``, ``lgrs``).
        graph: the sub-goal graph (the shaping's, TSCL's tasks', the whole task's goal).
        tensorboard: a folder for the model's stable-baselines3 TensorBoard log, in its
            sub-folder ``00-START--GOAL`` (None: none; needs the ``tensorboard`` package).
    """

    def __init__(self, directory: str | os.PathLike[str], config: RunConfig,
                 graph: SubgoalGraph, *,
                 tensorboard: str | os.PathLike[str] | None = None) -> None:
        if config.approach not in SINGLE_POLICY_APPROACHES:
            raise InputError(f"a PolicyRun runs {', '.join(SINGLE_POLICY_APPROACHES)}, not "
                             f"{config.approach!r}")
        self.directory = Path(directory)
        self.config = config
        self.graph = graph
        seeds = run_seeds(config.seed)
        self.rng = np.random.default_rng(seeds.teacher)
        self.seed = seeds.student
        self.eval_seed = seeds.evaluation
        self.make_env: Callable[[], Any] = env_factory(config)
        self.teacher_config = config.teacher_settings()
        self.horizon = full_horizon(config)
        self.tasks = self._tasks()
        self.goal_tasks = [i for i, t in enumerate(self.tasks) if t.goal]
        self.strategy: TeacherStrategy | None = (
            make_strategy(config.teacher, self.teacher_config)
            if config.approach == "tscl" else None)
        self.counter = InteractionCounter()
        self.venv = DummyVecEnv([self._env_factory() for _ in range(config.n_envs)])
        self.model: PPO = build_ppo(self.venv, seed=self.seed, ppo_kwargs=config.ppo_kwargs)
        n = len(self.tasks)
        self.windows: list[deque[tuple[bool, float]]] = [deque(maxlen=config.window)
                                                         for _ in range(n)]
        self.goal_window: deque[bool] = deque(maxlen=config.window)
        self.totals = [[0, 0] for _ in range(n)]
        self.task_interactions = [0] * n
        self.q = [0.0] * n
        self.trained = [False] * n
        self.steps = 0
        self.curve: list[dict[str, Any]] = []
        self.finished = False
        self.reason: str | None = None
        self.converged_at: int | None = None
        self.wall_s = 0.0
        self.sessions = 0
        self.platforms: list[dict[str, Any]] = []
        self._saved: tuple[int, str, str] | None = None
        self._running_since: float | None = None
        self.tensorboard = None if tensorboard is None else Path(tensorboard)
        if self.tensorboard is not None:
            from lgts.rl.student import check_tensorboard

            check_tensorboard()
            self._log_to_tensorboard()

    def _log_to_tensorboard(self) -> None:
        if self.tensorboard is None:
            return
        from stable_baselines3.common.logger import configure

        name = policy_file(0, (self.graph.start, self.graph.goal)).removesuffix(".zip")
        self.model.set_logger(configure(str(self.tensorboard / name), ["tensorboard"]))

    # -- building --------------------------------------------------------------------
    @classmethod
    def create(cls, directory: str | os.PathLike[str], config: RunConfig,
               graph: SubgoalGraph | None = None, *,
               tensorboard: str | os.PathLike[str] | None = None) -> PolicyRun:
        """Start a new run in ``directory`` (which must be empty or absent).

        ``full_horizon`` is resolved (the environment's step limit when None) and
        written into ``run.json``.

        Raises:
            InputError: the directory is not empty, or a setting is bad.
        """
        from lgts.rl.run import prepare_new_run, run_file

        directory, graph = prepare_new_run(directory, config, graph)
        config = resolve_full_horizon(config)
        run = cls(directory, config, graph, tensorboard=tensorboard)
        run.sessions = 1
        run.platforms = add_platform([])
        directory.mkdir(parents=True, exist_ok=True)
        write_json(directory / RUN_FILE, run_file(config, graph))
        return run

    @classmethod
    def open(cls, directory: str | os.PathLike[str], *,
             tensorboard: str | os.PathLike[str] | None = None) -> PolicyRun:
        """Open the run in ``directory`` where its last checkpoint left it."""
        from lgts.rl.run import configure_torch

        directory = Path(directory)
        config, graph = read_run(directory)
        refuse_lost_checkpoint(directory)
        configure_torch(config.threads)
        run = cls(directory, config, graph, tensorboard=tensorboard)
        state_path = directory / CHECKPOINT_DIR / STATE_FILE
        if state_path.is_file():
            state = read_json(state_path)
            if state.get("format") != STATE_FORMAT:
                raise InputError(f"{state_path}: not a checkpoint of a single-policy run "
                                 f"(format {state.get('format')!r})")
            run.load_state_dict(state)
        run.sessions += 1
        run.platforms = add_platform(run.platforms)
        return run

    def _tasks(self) -> list[Task]:
        if self.config.approach == "tscl":
            return tscl_tasks(self.graph, self.config.tscl_tasks, self._oracle())
        return [whole_task(self.graph)]

    def _oracle(self) -> Any:
        from lgts.rl.run import oracle_spec

        return oracle_spec(self.config, self.directory)

    def _shaping(self) -> GraphShaping | None:
        approach = self.config.approach
        mode: ShapingMode
        if approach in ("agrs", "lgrs"):
            mode = self.config.shaping
        elif approach == "lfs" and self.config.observe_monitor:
            mode = "none"
        else:
            return None
        gamma = float(self.model_gamma())
        return GraphShaping(self.graph, mode, scale=self.config.shaping_scale, gamma=gamma)

    def model_gamma(self) -> float:
        """The discount of the PPO settings (the potential-based shaping's gamma)."""
        from lgts.rl.student import ppo_settings

        return float(ppo_settings(self.config.ppo_kwargs)["gamma"])

    def _env_factory(self) -> Callable[[], TaskEnv]:
        observe = self.config.observe_monitor and self.config.approach != "tscl"

        def make() -> TaskEnv:
            return TaskEnv(self.make_env(), self.tasks, horizon=self.horizon,
                           counter=self.counter, task_channel=self.config.approach == "tscl",
                           shaping=self._shaping(), observe_monitor=observe)

        return make

    # -- running ---------------------------------------------------------------------
    @property
    def interactions(self) -> int:
        """Training interactions so far (every environment step of training)."""
        return self.counter.count

    def goal_rate(self) -> float:
        """The success rate of the last ``window`` goal-task episodes (0 when none)."""
        window = self.goal_window
        return sum(window) / len(window) if window else 0.0

    def record(self, info: dict[str, Any]) -> None:
        """Record one finished episode (its last step's ``info``)."""
        task = int(info["task"])
        success = bool(info.get("is_success", False))
        self.windows[task].append((success, float(info.get("task_return", 0.0))))
        self.totals[task][0] += 1
        self.totals[task][1] += success
        if self.tasks[task].goal:
            self.goal_window.append(success)

    def select(self) -> int:
        """The task of the next step: the teacher's choice for TSCL, else the one task."""
        if self.strategy is None:
            return 0
        keys = self._keys()
        q = dict(zip(keys, self.q))
        chosen = self.strategy.select(keys, q, self.rng)
        return keys.index(chosen)

    def _keys(self) -> list[Edge]:
        # the teacher strategies key their statistics by edges: (name, index) pairs here
        return [(t.name, str(i)) for i, t in enumerate(self.tasks)]

    def step(self) -> None:
        """One step: choose the task, train for ``interactions_per_step``, record it."""
        config = self.config
        budget = config.budget
        if budget is not None and self.interactions >= budget:
            self._finish("budget")
            return
        self.steps += 1
        task = self.select()
        for env in cast("list[TaskEnv]", self.venv.envs):
            env.set_task(task)
        ask = config.interactions_per_step
        if budget is not None:
            ask = min(ask, budget - self.interactions)
        before = self.interactions
        self.model.learn(ask, reset_num_timesteps=False, callback=TaskEpisodes(self))
        used = self.interactions - before
        self.task_interactions[task] += used
        self.trained[task] = True
        rate, ret, stderr = window_stats(self.windows[task])
        alpha = self.teacher_config.alpha
        self.q[task] = alpha * ret + (1.0 - alpha) * self.q[task]
        if self.strategy is not None:
            report = StudentReport(ret, rate, max(used, 1), stderr)
            self.strategy.observe(self._keys()[task], report, self.task_interactions[task])
        t = self.tasks[task]
        self.curve.append({
            "step": self.steps, "interactions": self.interactions, "edge": t.name,
            "src": t.src, "dst": t.dst, "edge_interactions": self.task_interactions[task],
            "success_rate": rate, "average_return": ret, "q": self.q[task],
        })
        if len(self.goal_window) >= config.window and self.goal_rate() >= \
                self.teacher_config.eta:
            self.converged_at = self.interactions
            self._finish("goal")
        elif budget is not None and self.interactions >= budget:
            self._finish("budget")

    def _finish(self, reason: str) -> None:
        self.finished = True
        self.reason = reason

    def run(self, *, progress: bool = False, max_steps: int | None = None) -> dict[str, Any] | None:
        """Step until the run ends (or ``max_steps`` more steps), checkpointing.

        Returns:
            The result dict once the run has finished (see :meth:`finish`), else None.

        Raises:
            InputError: another process is training this run directory.
        """
        lock = acquire(self.directory)  # one process trains a run directory at a time
        try:
            return self._run(progress, max_steps)
        finally:
            release(lock)

    def _run(self, progress: bool, max_steps: int | None) -> dict[str, Any] | None:
        self._running_since = time.perf_counter()
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=self.config.budget, initial=self.interactions, unit="it",
                       unit_scale=True, dynamic_ncols=True, desc=self.config.approach,
                       smoothing=0.05)
        try:
            taken = 0
            every = self.config.checkpoint_every
            while not self.finished and (max_steps is None or taken < max_steps):
                self.step()
                taken += 1
                if bar is not None:
                    bar.update(self.interactions - bar.n)
                    bar.set_postfix_str(f"goal success {self.goal_rate():.2f} "
                                        f"({len(self.goal_window)} episodes)", refresh=False)
                if self.steps % every == 0 and not self.finished:
                    self.checkpoint()
            self.checkpoint()
        finally:
            self.wall_s = self.elapsed()
            self._running_since = None
            if bar is not None:
                bar.close()
        if self.finished:
            return self.finish()
        return None

    # -- checkpoints -------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Save the model and environments if changed; the run's JSON state."""
        folder = self.directory / CHECKPOINT_DIR
        folder.mkdir(parents=True, exist_ok=True)
        if self._saved is None or self._saved[0] != self.steps:
            stem = f"00-v{self.steps:06d}"
            model_file, envs_file = f"{stem}.zip", f"{stem}.envs.pkl"
            atomic_write(folder / model_file, model_bytes(self.model))
            atomic_write(folder / envs_file,
                         pickle.dumps(self.venv, protocol=pickle.HIGHEST_PROTOCOL))
            self._saved = (self.steps, model_file, envs_file)
        return {
            "format": STATE_FORMAT,
            "steps": self.steps,
            "interactions": self.interactions,
            "model": self._saved[1],
            "envs": self._saved[2],
            "windows": [[[int(s), r] for s, r in w] for w in self.windows],
            "goal_window": [int(s) for s in self.goal_window],
            "totals": self.totals,
            "task_interactions": self.task_interactions,
            "q": self.q,
            "trained": self.trained,
            "curve": self.curve,
            "finished": self.finished,
            "reason": self.reason,
            "converged_at": self.converged_at,
            "teacher_rng": self.rng.bit_generator.state,
            "strategy": None if self.strategy is None else self.strategy.state_dict(),
            "rng": global_rng_state(),
            "wall_s": self.elapsed(),
            "sessions": self.sessions,
            "platforms": self.platforms,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore :meth:`state_dict` output (model, environments, windows, RNGs)."""
        folder = self.directory / CHECKPOINT_DIR
        with open(folder / state["envs"], "rb") as fh:
            venv = pickle.load(fh)
        self.counter.count = int(state["interactions"])
        for env in venv.envs:
            env.attach(self.counter)
        self.venv = venv
        self.model = PPO.load(folder / state["model"], env=venv, device="cpu",
                              force_reset=False)
        self._log_to_tensorboard()
        window = self.config.window
        self.windows = [deque(((bool(s), float(r)) for s, r in w), maxlen=window)
                        for w in state["windows"]]
        self.goal_window = deque((bool(s) for s in state["goal_window"]), maxlen=window)
        self.totals = [[int(a), int(b)] for a, b in state["totals"]]
        self.task_interactions = [int(n) for n in state["task_interactions"]]
        self.q = [float(x) for x in state["q"]]
        self.trained = [bool(x) for x in state["trained"]]
        self.steps = int(state["steps"])
        self.curve = list(state["curve"])
        self.finished = bool(state["finished"])
        self.reason = state["reason"]
        self.converged_at = state["converged_at"]
        self.rng.bit_generator.state = state["teacher_rng"]
        if self.strategy is not None and state["strategy"] is not None:
            self.strategy.load_state_dict(state["strategy"])
        set_global_rng_state(state["rng"])
        self.wall_s = float(state.get("wall_s", 0.0))
        self.sessions = int(state.get("sessions", 0))
        with reading(folder / STATE_FILE, "checkpoint"):
            self.platforms = checked_platforms(state.get("platforms"))
        self._saved = (self.steps, state["model"], state["envs"])

    def checkpoint(self) -> None:
        """Write a checkpoint (model, environments, then ``state.json``) and ``curves.csv``."""
        folder = self.directory / CHECKPOINT_DIR
        state = self.state_dict()
        write_json(folder / STATE_FILE, state)
        keep = {state["model"], state["envs"], STATE_FILE}
        for path in folder.iterdir():
            if path.is_file() and path.name not in keep:
                path.unlink()
        self.write_curves()

    def write_curves(self) -> None:
        """Write ``curves.csv`` atomically."""
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=CURVE_COLUMNS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(self.curve)
        atomic_write(self.directory / CURVES_FILE, buffer.getvalue())

    # -- the end -----------------------------------------------------------------------
    def evaluation_task(self) -> int:
        """The goal task the evaluation plays: the one with the best window (first on ties)."""
        best, pick = -1.0, self.goal_tasks[0]
        for i in self.goal_tasks:
            rate = window_stats(self.windows[i])[0]
            if rate > best:
                best, pick = rate, i
        return pick

    def evaluate(self, episodes: int | None = None, *, seed: int | None = None,
                 deterministic: bool | None = None) -> ChainEvaluation:
        """Evaluate the policy: K episodes of the goal task from the environment's reset."""
        k = self.config.eval_episodes if episodes is None else episodes
        det = self.config.eval_deterministic if deterministic is None else deterministic
        env = self._env_factory()()
        env.counter = InteractionCounter()
        env.set_task(self.evaluation_task())
        try:
            return evaluate_policy(env, EdgePolicy(self.model, deterministic=det), episodes=k,
                                   seed=self.eval_seed if seed is None else seed,
                                   spec=self._oracle())
        finally:
            env.close()

    def result(self) -> CurriculumResult:
        """The run's result so far, with its one pseudo-edge ``start -> goal``."""
        graph = self.graph
        converged = self.reason == "goal"
        status: EdgeStatus = "learned" if converged else "active"
        rate = self.goal_rate()
        returns = [r for i in self.goal_tasks for _, r in self.windows[i]]
        record = EdgeRecord(src=graph.start, dst=graph.goal, status=status,
                            interactions=self.interactions, converged_at=self.converged_at,
                            success_rate=rate,
                            average_return=sum(returns) / len(returns) if returns else 0.0)
        return CurriculumResult(
            converged=converged, reason=self.reason or "running",
            interactions=self.interactions, steps=self.steps,
            chain=(graph.start, graph.goal) if converged else (), edges=(record,),
            success_estimate=rate)

    def finish(self) -> dict[str, Any]:
        """Save the policy, evaluate it, write ``result.json`` and ``stats.json``."""
        wall = self.elapsed()
        result = self.result()
        graph = self.graph
        atomic_write(self.directory / POLICIES_DIR / policy_file(0, (graph.start, graph.goal)),
                     model_bytes(self.model))
        evaluation = None
        rate = spec_rate = None
        if self.config.eval_episodes > 0:
            evaluation = self.evaluate()
            rate, spec_rate = evaluation.success_rate, evaluation.spec_success_rate
        data = result_dict(result, approach=self.config.approach, env=self.config.env,
                           graph=self.config.graph, seed=self.config.seed, success_rate=rate,
                           spec_success_rate=spec_rate)
        data[EVALUATED_CHAIN_KEY] = [graph.start, graph.goal] if evaluation is not None else []
        write_json(self.directory / RESULT_FILE, data)
        write_json(self.directory / STATS_FILE, {
            "wall_s": wall,
            "sessions": self.sessions,
            "platforms": self.platforms,
            "interactions": result.interactions,
            "interactions_per_s": result.interactions / max(wall, 1e-9),
            "teacher_steps": result.steps,
            "reason": result.reason,
            "full_horizon": self.horizon,
            "goal_window_success_rate": self.goal_rate(),
            "edges": [{"src": graph.start, "dst": graph.goal,
                       "episodes": sum(self.totals[i][0] for i in self.goal_tasks),
                       "successes": sum(self.totals[i][1] for i in self.goal_tasks),
                       "chain_attempts": 0, "chain_failures": 0}],
            "tasks": [{"task": t.name, "goal": t.goal, "interactions": self.task_interactions[i],
                       "episodes": self.totals[i][0], "successes": self.totals[i][1],
                       "window_success_rate": window_stats(self.windows[i])[0]}
                      for i, t in enumerate(self.tasks)],
            "evaluation": None if evaluation is None else evaluation.to_dict(),
        })
        return data

    def elapsed(self) -> float:
        """Wall-clock seconds spent on this run, over every session."""
        since = self._running_since
        return self.wall_s + (0.0 if since is None else time.perf_counter() - since)


def evaluate_policy(env: TaskEnv, policy: Any, *, episodes: int, seed: int | None,
                    spec: Any = None) -> ChainEvaluation:
    """Run ``policy`` on ``env``'s current task ``episodes`` times from the environment's reset.

    ``successes`` counts the episodes whose task monitor accepted; ``spec_successes``
    those whose label trace, the reset's letter first, the oracle spec's DFA accepts.

    Args:
        env: the task environment (its task set with :meth:`TaskEnv.set_task`).
        policy: ``policy(observation, rng) -> action``.
        episodes: K.
        seed: seeds the first reset and the policy's sampling.
        spec: the oracle spec (a formula or a monitor), or None.
    """
    check_int("episodes", episodes, low=1)
    oracle = spec if isinstance(spec, Monitor) or spec is None else Monitor(spec)
    rng = np.random.default_rng(seed)
    successes, spec_successes = 0, (None if oracle is None else 0)
    failures: dict[str, int] = {}
    task = env.tasks[env.next_task]
    for episode in range(episodes):
        observation, info = env.reset(seed=seed if episode == 0 else None)
        state = 0 if oracle is None else oracle.step(oracle.initial, info[PROPOSITIONS])
        while True:
            observation, _, terminated, truncated, info = env.step(policy(observation, rng))
            if oracle is not None:
                state = oracle.step(state, info[PROPOSITIONS])
            if terminated or truncated:
                break
        if info["is_success"]:
            successes += 1
        else:
            key = f"{task.name}: {info.get('outcome')}"
            failures[key] = failures.get(key, 0) + 1
        if oracle is not None and oracle.verdict(state) == "accept":
            spec_successes = (spec_successes or 0) + 1
    deterministic = bool(getattr(policy, "deterministic", False))
    return ChainEvaluation(episodes, successes, env.counter.count, failures, seed,
                           deterministic, spec_successes)


def evaluate_saved_run(
    directory: str | os.PathLike[str],
    *,
    episodes: int | None = None,
    seed: int | None = None,
    deterministic: bool | None = None,
    write: bool = True,
) -> tuple[ChainEvaluation, dict[str, Any]]:
    """Evaluate the policy of a finished single-policy run again (``lgts evaluate``).

    The arguments are those of :func:`lgts.rl.run.evaluate_run`; the policy is the one
    of the run's last checkpoint (the one saved in ``policies/``).

    Raises:
        InputError: the run has not finished.
    """
    from lgts.rl.evaluate import DEFAULT_EPISODES

    directory = Path(directory)
    result_path = directory / RESULT_FILE
    if not result_path.is_file():
        raise InputError(f"{directory}: the run has not finished (no {RESULT_FILE}); "
                         "finish it with lgts train --resume")
    run = PolicyRun.open(directory)
    result = read_json(result_path)  # both read before anything is written
    if not isinstance(result, dict):
        raise DamagedRunFile(f"{result_path}: not a result (a JSON object), got "
                             f"{type(result).__name__}")
    stats = read_stats_for_update(directory) if write else {}
    k = episodes if episodes is not None else (run.config.eval_episodes or DEFAULT_EPISODES)
    lock = acquire(directory) if write else None  # a resume writes the same two files
    try:
        evaluation = run.evaluate(k, seed=seed, deterministic=deterministic)
        record_evaluation(directory, result, stats, evaluation,
                          [run.graph.start, run.graph.goal], write)
    finally:
        release(lock)
    return evaluation, result
