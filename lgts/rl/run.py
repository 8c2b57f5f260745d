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
``state.json`` records the SHA-256 of every file it names and the settings of
``run.json``; a damaged file or an edited ``run.json`` is refused on resume, naming the
file (:mod:`lgts.rl.integrity`). A run without ``state.json`` starts over on resume,
unless ``curves.csv`` or ``result.json`` shows it had one (then the lost checkpoint is an
error, not a reason to replace the run). One process at a time runs a run directory (a lock on
``.lock`` in it, held while :meth:`TrainingRun.run` runs).

Seeds: the run's seed is split (numpy ``SeedSequence.spawn``) into the teacher's, the
student's (each edge derives its own from it) and the evaluation's.
"""

from __future__ import annotations

import csv
import io
import os
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from lgts.curriculum import Teacher, result_dict
from lgts.curriculum.edges import resolve_node
from lgts.errors import InputError, LgtsError
from lgts.graphs.subgoal import Edge, SubgoalGraph, edge_name
from lgts.io import atomic_write, read_json, write_json
from lgts.logic.formula import Formula
from lgts.rl.evaluate import DEFAULT_EPISODES, ChainEvaluation, budget_chain, evaluate_chain
from lgts.rl.integrity import acquire, reading, release
from lgts.rl.rundir import (
    CHECKPOINT_DIR,
    CHECKPOINT_FORMAT,
    CURVE_COLUMNS,
    CURVES_FILE,
    EVALUATED_CHAIN_KEY,
    POLICIES_DIR,
    RESULT_FILE,
    RUN_FILE,
    RUN_FORMAT,
    SINGLE_POLICY_APPROACHES,
    STATE_FILE,
    STATS_FILE,
    RunConfig,
    add_platform,
    check_graph_kind,
    checked_platforms,
    env_factory,
    load_graph,
    policy_file,
    read_curves,
    read_run,
    read_stats_for_update,
    record_evaluation,
    refuse_lost_checkpoint,
    run_seeds,
)
from lgts.rl.student import EdgePolicy, PPOStudent
from lgts.rl.validate import check_env, make_checked_env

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


def prepare_new_run(directory: str | os.PathLike[str], config: RunConfig,
                    graph: SubgoalGraph | None) -> tuple[Path, SubgoalGraph]:
    """What every new run does first: check the directory, read the graph, set up torch.

    Raises:
        InputError: ``directory`` exists and is not an empty directory.
    """
    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise InputError(f"{directory}: not a directory; choose another run directory")
    if directory.exists() and any(directory.iterdir()):
        raise InputError(f"{directory}: the run directory is not empty; continue the run "
                         "in it with --resume, or choose another directory")
    if graph is None:
        graph, kind = load_graph(config.graph, config.domain)
        check_graph_kind(config.approach, kind, config.graph)
    configure_torch(config.threads)
    return directory, graph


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
        if config.approach in SINGLE_POLICY_APPROACHES:
            raise InputError(f"approach {config.approach!r} trains one policy, not the teacher "
                             "over the graph's edges: run it with "
                             "lgts.rl.approaches.create_run / open_run")
        check_env(config.env, config.env_kwargs)  # an LgTS environment (lgts.rl.validate)
        self.directory = Path(directory)
        self.config = config
        self.graph = graph
        seeds = run_seeds(config.seed)
        self._teacher_seed = seeds.teacher
        self.eval_seed = seeds.evaluation
        self.make_env: Callable[[], Any] = env_factory(config)
        self.student = PPOStudent(
            self.make_env, graph, n_envs=config.n_envs, horizon=config.horizon,
            window=config.window, seed=seeds.student,
            ppo_kwargs=config.ppo_kwargs, checkpoint_dir=self.directory / CHECKPOINT_DIR,
            tensorboard_dir=tensorboard,
        )
        self.teacher: Teacher | None = None
        self.wall_s = 0.0
        self.sessions = 0
        self.platforms: list[dict[str, Any]] = []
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
        directory, graph = prepare_new_run(directory, config, graph)
        run = cls(directory, config, graph, tensorboard=tensorboard)
        run._check_atoms()
        run.sessions = 1
        run.platforms = add_platform([])
        run.teacher = run._new_teacher()
        directory.mkdir(parents=True, exist_ok=True)
        write_json(directory / RUN_FILE, run_file(config, graph))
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
        with reading(directory / RUN_FILE, "run file"):
            check_env(config.env, config.env_kwargs)
        refuse_lost_checkpoint(directory)
        configure_torch(config.threads)
        run = cls(directory, config, graph, tensorboard=tensorboard)
        state_path = directory / CHECKPOINT_DIR / STATE_FILE
        if state_path.is_file():
            state = read_json(state_path)
            with reading(state_path, "checkpoint"):
                if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
                    found = state.get("format") if isinstance(state, dict) else state
                    raise InputError(f"not a checkpoint (format {found!r})")
                run._check_settings(state, state_path)
                run.teacher = Teacher.from_state(graph, run.student, state["teacher"],
                                                 callbacks=[run.student.observe])
                run.wall_s = float(state.get("wall_s", 0.0))
                run.sessions = int(state.get("sessions", 0))
                run.platforms = checked_platforms(state.get("platforms"))
        else:  # killed before its first checkpoint: start over
            run.teacher = run._new_teacher()
        run.sessions += 1
        run.platforms = add_platform(run.platforms)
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
        lock = acquire(self.directory)  # one process trains a run directory at a time
        try:
            return self._run(teacher, progress, max_steps, callbacks)
        finally:
            release(lock)

    def _run(self, teacher: Teacher, progress: bool, max_steps: int | None,
             callbacks: Sequence[Callable[[Any], Any]]) -> dict[str, Any] | None:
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
            "platforms": self.platforms,
            "run": self._settings_record(),
        })
        keep = self.student.checkpoint_files(teacher_state["student"]) | {STATE_FILE}
        for path in folder.iterdir():
            if path.is_file() and path.name not in keep:
                path.unlink()
        self.write_curves()

    def finish(self) -> dict[str, Any]:
        """Save the policies, evaluate the chain, write ``result.json`` and ``stats.json``.

        Returns:
            The result dict. ``success_rate`` is the chained evaluation's (when
            ``eval_episodes > 0``): of the learned chain when the run converged, else of
            the path its policies do best on (:func:`~lgts.rl.evaluate.budget_chain`;
            ``evaluated_chain`` names the path evaluated); 0.0, with no evaluation, when
            the run did not converge and some edge of every path was never trained.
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
        evaluated = list(result.chain) if result.converged else budget_chain(
            self.graph, {r.edge: r.success_rate for r in result.edges})
        if evaluated and self.config.eval_episodes > 0:
            policies = {edge: EdgePolicy(self.student.model(edge),
                                         deterministic=self.config.eval_deterministic)
                        for edge in zip(evaluated, evaluated[1:])}
            evaluation = evaluate_chain(self.make_env, self.graph, evaluated, policies,
                                        episodes=self.config.eval_episodes,
                                        horizon=self.config.horizon, seed=self.eval_seed,
                                        spec=oracle_spec(self.config, self.directory))
            rate = evaluation.success_rate
            spec_rate = evaluation.spec_success_rate
        elif not result.converged:
            rate = 0.0
        data = result_dict(result, approach=self.config.approach, env=self.config.env,
                           graph=self.config.graph, seed=self.config.seed, success_rate=rate,
                           spec_success_rate=spec_rate)
        data[EVALUATED_CHAIN_KEY] = evaluated if evaluation is not None else []
        write_json(self.directory / RESULT_FILE, data)
        chain = self.student.chain_stats()
        write_json(self.directory / STATS_FILE, {
            "wall_s": wall,
            "sessions": self.sessions,
            "platforms": self.platforms,
            "interactions": result.interactions,
            "interactions_per_s": result.interactions / max(wall, 1e-9),
            "teacher_steps": result.steps,
            "reason": result.reason,
            "edges": [
                {"src": e[0], "dst": e[1], "episodes": self.student.episodes(e)[0],
                 "successes": self.student.episodes(e)[1],
                 "outcomes": self.student.outcomes(e),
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

    def _settings_record(self) -> dict[str, Any]:
        """What a checkpoint records of ``run.json``: the settings and the graph's digest."""
        import json

        from lgts.rl.integrity import digest

        graph = json.dumps(self.graph.to_json(), sort_keys=True).encode("utf-8")
        config = json.loads(json.dumps(self.config.to_dict()))  # as run.json holds it
        return {"config": config, "graph_sha256": digest(graph)}

    def _check_settings(self, state: dict[str, Any], state_path: Path) -> None:
        """Refuse a ``run.json`` changed since the checkpoint was written.

        Raises:
            InputError: a setting or the graph differs; the message names them.
        """
        recorded = state.get("run")
        if recorded is None:  # a checkpoint written before settings were recorded
            return
        now = self._settings_record()
        changed = sorted(key for key in set(now["config"]) | set(recorded["config"])
                         if now["config"].get(key) != recorded["config"].get(key))
        if recorded.get("graph_sha256") != now["graph_sha256"]:
            changed.append("graph")
        if changed:
            raise InputError(
                f"{self.directory / RUN_FILE}: differs from the run's checkpoint "
                f"{state_path} in {', '.join(changed)}; a run continues with the settings "
                "it started with: restore run.json, or start a new run with the new settings")

    def _new_teacher(self) -> Teacher:
        """A fresh teacher over the run's graph and student, seeded from the run's seed."""
        return Teacher(self.graph, self.student, self.config.teacher_settings(),
                       strategy=self.config.teacher, seed=self._teacher_seed,
                       callbacks=[self.student.observe])

    def _teacher(self) -> Teacher:
        if self.teacher is None:
            raise RuntimeError("build a TrainingRun with TrainingRun.create or TrainingRun.open")
        return self.teacher

    def _index(self, edge: Edge) -> int:
        return list(self.graph.edges).index(edge)

    def _check_atoms(self) -> None:
        env = make_checked_env(self.make_env, self.config.env, self.config.env_kwargs)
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


def oracle_spec(config: RunConfig, directory: str | os.PathLike[str] | None = None
                ) -> Formula | None:
    """The oracle spec of a run's task, None when there is none.

    The spec that ``directory``'s ``run.json`` recorded when the run was made (see
    :func:`run_file`), so a run resumed or evaluated from another working directory, or
    after its graph file moved, reads the spec it started with. Without that record (no
    ``directory``, or a run made before runs kept it): the spec graph's own formula, else
    the ``oracle.ltlf`` of the run's domain, read again from ``config.graph``; None also
    when the graph file is gone.

    Raises:
        InputError: the recorded spec is not a string or does not parse (naming the file).
    """
    from lgts.loading import load_oracle

    if directory is not None:
        path = Path(directory) / RUN_FILE
        data = read_json(path) if path.is_file() else None
        if isinstance(data, dict) and ORACLE_KEY in data:
            return _recorded_oracle(data[ORACLE_KEY], path)
    try:
        return load_oracle(config.graph, config.domain)
    except (OSError, LgtsError):
        return None


#: the key of ``run.json`` that holds the oracle spec's text (null: the task has none)
ORACLE_KEY = "oracle"


def run_file(config: RunConfig, graph: SubgoalGraph) -> dict[str, Any]:
    """The contents of a new run's ``run.json``: its settings, its graph and its oracle spec.

    The spec is kept as text (the project's own syntax, which parses back to the same
    formula), read once here, where ``config.graph`` is known to resolve.
    """
    from lgts.logic.printer import to_string

    spec = oracle_spec(config)
    return {"format": RUN_FORMAT, "config": config.to_dict(), "graph": graph.to_json(),
            ORACLE_KEY: None if spec is None else to_string(spec)}


def _recorded_oracle(text: object, path: Path) -> Formula | None:
    from lgts.logic import parse

    if text is None:
        return None
    with reading(path, "run file"):
        if not isinstance(text, str):
            raise InputError(f"'{ORACLE_KEY}' must be the text of an LTLf spec or null, "
                             f"got {type(text).__name__}")
        return parse(text, "default", file=f"{path} ({ORACLE_KEY})")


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
    directory = Path(directory)
    config, graph = read_run(directory)
    _check_run_env(config, directory)
    if config.approach in SINGLE_POLICY_APPROACHES:
        from lgts.rl.approaches import evaluate_saved_run

        return evaluate_saved_run(directory, episodes=episodes, seed=seed,
                                  deterministic=deterministic, write=write)
    result_path = directory / RESULT_FILE
    if not result_path.is_file():
        raise InputError(f"{directory}: the run has not finished (no {RESULT_FILE}); "
                         "finish it with lgts train --resume")
    result = read_json(result_path)
    with reading(result_path, "result file"):
        if not isinstance(result, dict):
            raise InputError(f"not a result (a JSON object), got {type(result).__name__}")
        chain = result.get("chain") or result.get(EVALUATED_CHAIN_KEY) or []
        if not isinstance(chain, list) or not all(isinstance(node, str) for node in chain):
            raise InputError(f"'chain' must be a list of node names, got {chain!r}")
    if not chain:  # a run that did not converge, finished before runs named the path
        chain = budget_chain(graph, _last_success(directory)) or []
    if not chain:
        raise InputError(f"{directory}: the run did not reach the goal, and every path to "
                         "it has an edge that was never trained: there is no chain to "
                         "evaluate")
    edges = set(graph.edges)
    for edge in zip(chain, chain[1:]):
        if edge not in edges:
            raise InputError(f"{result_path}: the chain's edge {edge_name(edge)} is not in the "
                             "run's graph")
    policies = _saved_policies(directory, config, graph, chain, deterministic)
    stats = read_stats_for_update(directory) if write else {}
    lock = acquire(directory) if write else None
    try:
        evaluation = evaluate_chain(env_factory(config), graph, chain, policies,
                                    **_evaluation_settings(config, episodes, seed),
                                    spec=oracle_spec(config, directory))
        record_evaluation(directory, result, stats, evaluation, chain, write)
    finally:
        release(lock)
    return evaluation, result


def evaluate_path(
    directory: str | os.PathLike[str],
    *,
    path: Sequence[str] | None = None,
    to: str | None = None,
    episodes: int | None = None,
    seed: int | None = None,
    deterministic: bool | None = None,
) -> tuple[ChainEvaluation, list[str]]:
    """Evaluate the saved policies of a path of a finished run's graph (writes nothing).

    A look inside a run: how often the policies of ``path``, chained from the
    environment's start state under their edge tasks' rules, reach its last node, and
    where and how the others fail (:attr:`ChainEvaluation.failures`: the edge and the
    outcome, such as ``sibling`` for an episode that reached another successor of the
    edge's source first). ``path`` runs from the graph's start; ``to`` instead picks the
    path to that node whose edges all have a policy and whose product of their last
    training success rates is highest (:func:`~lgts.rl.evaluate.budget_chain`). No
    oracle spec is checked: the path need not end at the goal.

    Args:
        directory: the run directory (a finished curriculum run: its policies are saved).
        path: the path's nodes, the graph's start first.
        to: the node to reach, instead of ``path``.
        episodes: K (default: the run's ``eval_episodes``, or 100 when that is 0).
        seed: the evaluation seed (default: the run's evaluation seed).
        deterministic: most likely actions (default: the run's setting).

    Returns:
        The evaluation and the path evaluated.

    Raises:
        InputError: not exactly one of ``path`` and ``to``; a node or edge the graph does
            not have (the nearest named); a path that does not start at the start; an
            edge without a saved policy; a single-policy run.
    """
    directory = Path(directory)
    config, graph = read_run(directory)
    _check_run_env(config, directory)
    if config.approach in SINGLE_POLICY_APPROACHES:
        raise InputError(f"{directory}: approach {config.approach!r} trains one policy from "
                         "the start to the goal; it has no path of edge policies to choose")
    if (path is None) == (to is None):
        raise InputError("give the path to evaluate or the node to reach, not both or neither")
    if path is not None:
        chain = [resolve_node(node, graph.nodes, where=f"{directory}: --path") for node in path]
        if not chain or chain[0] != graph.start:
            raise InputError(f"a path starts at the graph's start {graph.start!r}, got "
                             f"{' -> '.join(chain) or 'no node'}")
        for edge in zip(chain, chain[1:]):
            graph.check_edge(edge)
    else:
        assert to is not None
        to = resolve_node(to, graph.nodes, where=f"{directory}: --to")
        found = budget_chain(graph, _last_success(directory), to=to)
        if found is None:
            raise InputError(f"{directory}: every path to {to!r} has an edge that was never "
                             "trained")
        chain = found
    if len(chain) < 2:
        raise InputError(f"{chain[0]!r} is the start: a path to evaluate has at least one edge")
    policies = _saved_policies(directory, config, graph, chain, deterministic)
    evaluation = evaluate_chain(env_factory(config), graph, chain, policies, partial=True,
                                **_evaluation_settings(config, episodes, seed))
    return evaluation, chain


def _check_run_env(config: RunConfig, directory: Path) -> None:
    """Refuse a run whose ``run.json`` names an environment lgts does not have."""
    where = f"{directory / RUN_FILE}: "
    check_env(config.env, config.env_kwargs, where=f"{where}env_kwargs", env_where=f"{where}env")


def _last_success(directory: Path) -> dict[Edge, float]:
    """The success rate each trained edge last reported, from ``curves.csv``."""
    return {(row["src"], row["dst"]): row["success_rate"] for row in read_curves(directory)}


def _saved_policies(directory: Path, config: RunConfig, graph: SubgoalGraph,
                    chain: Sequence[str], deterministic: bool | None
                    ) -> dict[Edge, EdgePolicy]:
    """The policies of ``chain``'s edges, read from the run's ``policies`` folder.

    Raises:
        InputError: an edge has no saved policy (never trained, or the run not finished).
    """
    from stable_baselines3 import PPO

    configure_torch(config.threads)
    index = {edge: i for i, edge in enumerate(graph.edges)}
    det = config.eval_deterministic if deterministic is None else bool(deterministic)
    policies = {}
    for edge in zip(chain, chain[1:]):
        path = directory / POLICIES_DIR / policy_file(index[edge], edge)
        if not path.is_file():
            raise InputError(f"{path}: missing policy of {edge_name(edge)} (the edge was never "
                             "trained, or the run has not finished)")
        with reading(path, "policy"):
            model = PPO.load(io.BytesIO(path.read_bytes()), device="cpu")
        policies[edge] = EdgePolicy(model, deterministic=det)
    return policies


def _evaluation_settings(config: RunConfig, episodes: int | None, seed: int | None
                         ) -> dict[str, Any]:
    """The episodes, horizon and seed of an evaluation (the run's unless given)."""
    return {"episodes": episodes if episodes is not None else
            (config.eval_episodes or DEFAULT_EPISODES),
            "horizon": config.horizon,
            "seed": run_seeds(config.seed).evaluation if seed is None else seed}
