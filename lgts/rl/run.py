"""Training runs on disk: the teacher and the PPO student, checkpoints, resume, results.

A run directory holds::

    run.json            the settings (RunConfig) and the sub-goal graph, written first
    checkpoint/         state.json (teacher + student state, written last, atomically)
                        and the files it names: NN-vCCCCCC.zip (SB3 model of edge NN
                        after CCCCCC train calls) and NN-vCCCCCC.envs.pkl (its
                        environments); files no state.json names are deleted
    curves.csv          one row per teacher step: step, interactions, edge, src, dst,
                        edge_interactions, success_rate, average_return, q
    policies/           NN-SRC--DST.zip: the final SB3 model of every trained edge
    result.json         the result (the schema of ``lgts simulate --json``), at the end
    stats.json          wall-clock time, chaining statistics, the evaluation's details

A checkpoint is written every ``checkpoint_every`` teacher steps and at the end: the
model and environments of every edge trained since the previous one (the pickled
environments keep their mid-episode states and RNGs), then ``state.json`` naming them
(the teacher's state with its RNG, the student's counters, episode windows and the
global RNG states of torch, numpy and ``random``). A run killed at any moment resumes
from its last ``state.json`` with the same counters, curves and models, and, on the
same machine with the same torch thread count, continues exactly as the uninterrupted
run would have: the same seed gives the same ``result.json``, resumed or not.

The environment pickles are loaded on resume: resume only runs you trust (your own).

Seeds: the run's seed is split (numpy ``SeedSequence.spawn``) into the teacher's, the
student's (each edge derives its own from it) and the evaluation's.
"""

from __future__ import annotations

import csv
import functools
import io
import os
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lgts.curriculum import Teacher, result_dict
from lgts.curriculum.edges import edge_name
from lgts.envs.edge_task import Edge
from lgts.errors import InputError, LgtsError
from lgts.graphs.subgoal import SubgoalGraph
from lgts.io import atomic_write, read_json, write_json
from lgts.logic.formula import Formula
from lgts.rl.evaluate import DEFAULT_EPISODES, ChainEvaluation, evaluate_chain
from lgts.rl.rundir import (
    CHECKPOINT_DIR,
    CHECKPOINT_FORMAT,
    CURVE_COLUMNS,
    CURVES_FILE,
    POLICIES_DIR,
    RESULT_FILE,
    RUN_FILE,
    RUN_FORMAT,
    STATE_FILE,
    STATS_FILE,
    RunConfig,
    load_graph,
    policy_file,
    read_run,
)
from lgts.rl.student import EdgePolicy, PPOStudent

__all__ = ["TrainingRun", "configure_torch", "default_threads", "evaluate_run"]


def default_threads() -> int:
    """Torch threads for training: 1, measured fastest with ``DummyVecEnv`` on 2 cores.

    The environments step in the main thread between small forward passes, so extra
    intra-op threads mostly wait, and on a shared 2-core machine they contend: plain
    PPO ran at 0.11x the steps/s with 2 threads (``bench/train.py --compare-threads 2``).
    """
    return 1


def configure_torch(threads: int | None) -> None:
    """Set torch's thread count and ask for deterministic algorithms (CPU runs)."""
    import torch

    torch.set_num_threads(threads or default_threads())
    torch.use_deterministic_algorithms(True, warn_only=True)


class TrainingRun:
    """A teacher-student training run kept in a directory (see the module docstring).

    Build one with :meth:`create` (a new run) or :meth:`open` (resume one), then
    call :meth:`run`.

    Args:
        directory: the run directory.
        config: the settings.
        graph: the sub-goal graph.
        tensorboard: a folder for stable-baselines3's TensorBoard logs, one sub-folder
            (TensorBoard run) per edge; not a setting of the run, so a resumed run may
            log elsewhere or not at all.
    """

    def __init__(self, directory: str | os.PathLike[str], config: RunConfig,
                 graph: SubgoalGraph, *,
                 tensorboard: str | os.PathLike[str] | None = None) -> None:
        import lgts.envs

        self.directory = Path(directory)
        self.config = config
        self.graph = graph
        teacher_seed, student_seed, eval_seed = np.random.SeedSequence(config.seed).spawn(3)
        self._teacher_seed = teacher_seed
        self.eval_seed = int(eval_seed.generate_state(1)[0] % 2**31)
        self.make_env: Callable[[], Any] = functools.partial(
            lgts.envs.make, config.env, **dict(config.env_kwargs))
        self.student = PPOStudent(
            self.make_env, graph, n_envs=config.n_envs, horizon=config.horizon,
            window=config.window, seed=int(student_seed.generate_state(1)[0] % 2**31),
            ppo_kwargs=config.ppo_kwargs, checkpoint_dir=self.directory / CHECKPOINT_DIR,
            tensorboard_dir=tensorboard,
        )
        self.teacher: Teacher | None = None
        self.wall_s = 0.0
        self.sessions = 0
        self._running_since: float | None = None

    # -- building --------------------------------------------------------------------
    @classmethod
    def create(cls, directory: str | os.PathLike[str], config: RunConfig,
               graph: SubgoalGraph | None = None, *,
               tensorboard: str | os.PathLike[str] | None = None) -> TrainingRun:
        """Start a new run in ``directory`` (which must be empty or absent).

        Args:
            directory: the run directory.
            config: the settings.
            graph: the sub-goal graph; read from ``config.graph`` when None.
            tensorboard: where the edges' TensorBoard logs go (None: nowhere).

        Raises:
            InputError: the directory is not empty, or a setting is bad.
        """
        directory = Path(directory)
        if directory.exists() and (not directory.is_dir() or any(directory.iterdir())):
            raise InputError(f"{directory}: the run directory is not empty; continue the run "
                             "in it with --resume, or choose another directory")
        if graph is None:
            graph, _ = load_graph(config.graph, config.domain)
        configure_torch(config.threads)
        run = cls(directory, config, graph, tensorboard=tensorboard)
        run._check_atoms()
        run.sessions = 1
        run.teacher = Teacher(graph, run.student, config.teacher_settings(),
                              strategy=config.teacher, seed=run._teacher_seed,
                              callbacks=[run.student.observe])
        directory.mkdir(parents=True, exist_ok=True)
        write_json(directory / RUN_FILE, {"format": RUN_FORMAT, "config": config.to_dict(),
                                          "graph": graph.to_json()})
        return run

    @classmethod
    def open(cls, directory: str | os.PathLike[str], *,
             tensorboard: str | os.PathLike[str] | None = None) -> TrainingRun:
        """Open the run in ``directory`` where its last checkpoint left it.

        Args:
            directory: the run directory.
            tensorboard: where the edges' TensorBoard logs go (None: nowhere).

        Raises:
            InputError: ``directory`` holds no run (no ``run.json``).
        """
        directory = Path(directory)
        config, graph = read_run(directory)
        configure_torch(config.threads)
        run = cls(directory, config, graph, tensorboard=tensorboard)
        state_path = directory / CHECKPOINT_DIR / STATE_FILE
        if state_path.is_file():
            state = read_json(state_path)
            if state.get("format") != CHECKPOINT_FORMAT:
                raise InputError(f"{state_path}: not a checkpoint (format "
                                 f"{state.get('format')!r})")
            run.teacher = Teacher.from_state(graph, run.student, state["teacher"],
                                             callbacks=[run.student.observe])
            run.wall_s = float(state.get("wall_s", 0.0))
            run.sessions = int(state.get("sessions", 0))
        else:  # killed before its first checkpoint: start over
            run.teacher = Teacher(graph, run.student, config.teacher_settings(),
                                  strategy=config.teacher, seed=run._teacher_seed,
                                  callbacks=[run.student.observe])
        run.sessions += 1
        return run

    # -- running ---------------------------------------------------------------------
    def run(self, *, progress: bool = False, max_steps: int | None = None,
            callbacks: Sequence[Callable[[Any], Any]] = ()) -> dict[str, Any] | None:
        """Step the teacher until the run ends (or ``max_steps`` more steps), checkpointing.

        Args:
            progress: draw a progress bar on standard error.
            max_steps: stop after this many teacher steps (a checkpoint is written).
            callbacks: more teacher callbacks for this call.

        Returns:
            The result dict once the run has finished (see :meth:`finish`), else None.
        """
        teacher = self._teacher()
        self._running_since = time.perf_counter()
        added: list[Callable[[Any], Any]] = list(callbacks)
        bar = None
        if progress:
            from lgts.rl.progress import TeacherProgress

            bar = TeacherProgress(teacher)
            added.append(bar)
        teacher.callbacks.extend(added)
        try:
            taken = 0
            every = self.config.checkpoint_every
            while not teacher.finished and (max_steps is None or taken < max_steps):
                teacher.step()
                taken += 1
                if teacher.steps % every == 0 and not teacher.finished:
                    self.checkpoint()
            self.checkpoint()
        finally:
            self.wall_s = self.elapsed()
            self._running_since = None
            for callback in added:
                teacher.callbacks.remove(callback)
            if bar is not None:
                bar.close()
        if teacher.finished:
            return self.finish()
        return None

    def checkpoint(self) -> None:
        """Write a checkpoint (models, environments, then ``state.json``) and ``curves.csv``."""
        teacher = self._teacher()
        folder = self.directory / CHECKPOINT_DIR
        folder.mkdir(parents=True, exist_ok=True)
        teacher_state = teacher.state_dict(include_student=True)
        write_json(folder / STATE_FILE, {
            "format": CHECKPOINT_FORMAT,
            "teacher": teacher_state,
            "wall_s": self.elapsed(),
            "sessions": self.sessions,
        })
        keep = self.student.checkpoint_files(teacher_state["student"]) | {STATE_FILE}
        for path in folder.iterdir():
            if path.is_file() and path.name not in keep:
                path.unlink()
        self.write_curves()

    def finish(self) -> dict[str, Any]:
        """Save the policies, evaluate the chain, write ``result.json`` and ``stats.json``.

        Returns:
            The result dict (``success_rate``: the chained evaluation's, when the run
            converged and ``eval_episodes > 0``; 0.0 when it did not converge).
        """
        teacher = self._teacher()
        wall = self.elapsed()
        result = teacher.result()
        folder = self.directory / POLICIES_DIR
        for edge in self.student.learners:
            self.student.save_policy(edge, folder / policy_file(self._index(edge), edge))
        evaluation: ChainEvaluation | None = None
        rate: float | None = None
        spec_rate: float | None = None
        if result.converged and self.config.eval_episodes > 0:
            policies = {edge: EdgePolicy(self.student.model(edge),
                                         deterministic=self.config.eval_deterministic)
                        for edge in result.chain_edges}
            evaluation = evaluate_chain(self.make_env, self.graph, result.chain, policies,
                                        episodes=self.config.eval_episodes,
                                        horizon=self.config.horizon, seed=self.eval_seed,
                                        spec=oracle_spec(self.config))
            rate = evaluation.success_rate
            spec_rate = evaluation.spec_success_rate
        elif not result.converged:
            rate = 0.0
        data = result_dict(result, approach=self.config.approach, env=self.config.env,
                           graph=self.config.graph, seed=self.config.seed, success_rate=rate,
                           spec_success_rate=spec_rate)
        write_json(self.directory / RESULT_FILE, data)
        chain = self.student.chain_stats()
        write_json(self.directory / STATS_FILE, {
            "wall_s": wall,
            "sessions": self.sessions,
            "interactions": result.interactions,
            "interactions_per_s": result.interactions / max(wall, 1e-9),
            "teacher_steps": result.steps,
            "reason": result.reason,
            "edges": [
                {"src": e[0], "dst": e[1], "episodes": self.student.episodes(e)[0],
                 "successes": self.student.episodes(e)[1],
                 "chain_attempts": chain[e][0], "chain_failures": chain[e][1],
                 "chain_aborts": chain[e][2]}
                for e in self.student.learners
            ],
            "evaluation": None if evaluation is None else evaluation.to_dict(),
        })
        return data

    # -- queries ---------------------------------------------------------------------
    def elapsed(self) -> float:
        """Wall-clock seconds spent on this run, over every session."""
        since = self._running_since
        return self.wall_s + (0.0 if since is None else time.perf_counter() - since)

    def curve_rows(self) -> list[dict[str, Any]]:
        """The learning-curve rows of ``curves.csv``."""
        rows = []
        for point in self._teacher().curve:
            rows.append({"step": point.step, "interactions": point.interactions,
                         "edge": edge_name(point.edge), "src": point.src, "dst": point.dst,
                         "edge_interactions": point.edge_interactions,
                         "success_rate": point.success_rate,
                         "average_return": point.average_return, "q": point.q})
        return rows

    def write_curves(self) -> None:
        """Write ``curves.csv`` atomically."""
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=CURVE_COLUMNS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(self.curve_rows())
        atomic_write(self.directory / CURVES_FILE, buffer.getvalue())

    def _teacher(self) -> Teacher:
        if self.teacher is None:
            raise RuntimeError("build a TrainingRun with TrainingRun.create or TrainingRun.open")
        return self.teacher

    def _index(self, edge: Edge) -> int:
        return list(self.graph.edges).index(edge)

    def _check_atoms(self) -> None:
        env = self.make_env()
        try:
            known = getattr(env, "atoms", None)
        finally:
            env.close()
        if known is None:
            return
        unknown = sorted(self.graph.atoms() - frozenset(known))
        if unknown:
            warnings.warn(f"{self.config.env} never reports the atoms {unknown} that the graph "
                          f"uses; edges that need them cannot succeed", stacklevel=3)


def oracle_spec(config: RunConfig) -> Formula | None:
    """The oracle spec of a run's task, None when there is none.

    The spec graph's own formula, else the ``oracle.ltlf`` of the run's domain; None
    also when the graph file is gone.
    """
    from lgts.loading import load_graph as load

    try:
        return load(config.graph, config.domain).oracle()
    except (OSError, LgtsError):
        return None


def evaluate_run(
    directory: str | os.PathLike[str],
    *,
    episodes: int | None = None,
    seed: int | None = None,
    deterministic: bool | None = None,
    write: bool = True,
) -> tuple[ChainEvaluation, dict[str, Any]]:
    """Evaluate the chain of a finished run from its saved policies.

    Args:
        directory: the run directory.
        episodes: K (default: the run's ``eval_episodes``, or 100 when that is 0).
        seed: the evaluation seed (default: the run's evaluation seed, so the
            figure is the one ``lgts train`` wrote when K is the same).
        deterministic: most likely actions (default: the run's setting).
        write: store the success rate in ``result.json`` and the details in
            ``stats.json`` (atomically).

    Returns:
        The evaluation and the updated result dict.

    Raises:
        InputError: the run has not finished or did not reach the goal.
    """
    from stable_baselines3 import PPO

    import lgts.envs

    directory = Path(directory)
    config, graph = read_run(directory)
    result_path = directory / RESULT_FILE
    if not result_path.is_file():
        raise InputError(f"{directory}: the run has not finished (no {RESULT_FILE}); "
                         "finish it with lgts train --resume")
    result = read_json(result_path)
    chain = list(result.get("chain") or [])
    if not chain:
        raise InputError(f"{directory}: the run did not reach the goal; there is no chain "
                         "to evaluate")
    configure_torch(config.threads)
    index = {edge: i for i, edge in enumerate(graph.edges)}
    det = config.eval_deterministic if deterministic is None else bool(deterministic)
    policies = {}
    for edge in zip(chain, chain[1:]):
        if edge not in index:
            raise InputError(f"{result_path}: the chain's edge {edge_name(edge)} is not in the "
                             "run's graph")
        path = directory / POLICIES_DIR / policy_file(index[edge], edge)
        if not path.is_file():
            raise InputError(f"{path}: missing policy of {edge_name(edge)}")
        policies[edge] = EdgePolicy(PPO.load(path, device="cpu"), deterministic=det)
    if seed is None:
        seed = int(np.random.SeedSequence(config.seed).spawn(3)[2].generate_state(1)[0] % 2**31)
    k = episodes if episodes is not None else (config.eval_episodes or DEFAULT_EPISODES)
    make_env = functools.partial(lgts.envs.make, config.env, **dict(config.env_kwargs))
    evaluation = evaluate_chain(make_env, graph, chain, policies, episodes=k,
                                horizon=config.horizon, seed=seed, spec=oracle_spec(config))
    result["success_rate"] = evaluation.success_rate
    result["spec_success_rate"] = evaluation.spec_success_rate
    if write:
        write_json(result_path, result)
        stats_path = directory / STATS_FILE
        stats = read_json(stats_path) if stats_path.is_file() else {}
        stats["evaluation"] = evaluation.to_dict()
        write_json(stats_path, stats)
    return evaluation, result


