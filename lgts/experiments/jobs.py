"""One job of a sweep: run (or resume) its training run, wherever the worker is.

:func:`run_job` is what a pool process or a Ray task calls: it creates the job's run
directory, or resumes the run in it (``lgts train --resume`` underneath, so a job killed
at any point loses only the steps since its last checkpoint), and returns an outcome
dict instead of raising, so that one failed job does not stop the sweep.

:func:`pack` and :func:`unpack` move a run directory as bytes (a gzipped tar), which
is how Ray tasks send their run directories back to the driver when the machines share
no file system. :func:`unpack` writes in the order checkpoints are written (models,
then ``checkpoint/state.json``, then ``result.json`` and ``stats.json``) and each file
atomically, so a driver killed while unpacking leaves a run that resumes.

Imports neither torch nor stable-baselines3 until a job runs.
"""

from __future__ import annotations

import io
import os
import tarfile
import time
import traceback
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from lgts.io import atomic_write, read_json
from lgts.rl.rundir import (
    CHECKPOINT_DIR,
    RESULT_FILE,
    RUN_FILE,
    SINGLE_POLICY_APPROACHES,
    STATE_FILE,
    STATS_FILE,
    RunConfig,
)

#: Job statuses, as the live view and ``sweep.json`` show them.
STATUSES = ("done", "running", "failed", "queued")


def job_state(directory: str | os.PathLike[str]) -> str:
    """``done`` (result.json and stats.json written), ``started`` (run.json) or ``new``."""
    directory = Path(directory)
    if (directory / RESULT_FILE).is_file() and (directory / STATS_FILE).is_file():
        return "done"
    if (directory / RUN_FILE).is_file():
        return "started"
    return "new"


def check_directory(job: Mapping[str, Any], directory: str | os.PathLike[str]) -> None:
    """Check that a started run in ``directory`` is ``job``'s (the same settings and graph).

    Raises:
        InputError: the directory holds a run with other settings, or is not a run.
    """
    from lgts.errors import InputError

    directory = Path(directory)
    if not directory.exists():
        return
    if not (directory / RUN_FILE).is_file():
        if directory.is_dir() and not any(directory.iterdir()):
            return
        raise InputError(f"{directory}: job {job['id']}'s run directory holds something "
                         f"other than a run (no {RUN_FILE}); move it away or use another --out")
    from lgts.rl.integrity import reading

    data = read_json(directory / RUN_FILE)
    with reading(directory / RUN_FILE, "run file"):
        if not isinstance(data, dict) or not isinstance(data.get("config", {}), dict):
            raise InputError("not a run file (a JSON object with a table 'config')")
    have = dict(data.get("config", {}))
    want = dict(job["config"])
    have.pop("graph", None)
    want.pop("graph", None)
    if want.get("full_horizon") is None and have.get("full_horizon") is not None \
            and want.get("approach") in SINGLE_POLICY_APPROACHES:
        # a new baseline run stores the horizon it resolved (the environment's limit)
        from lgts.rl.approaches import resolve_full_horizon

        want["full_horizon"] = resolve_full_horizon(RunConfig.from_dict(job["config"])).full_horizon
    differ = sorted(k for k in set(have) | set(want) if have.get(k) != want.get(k))
    if data.get("graph") != job["graph"]:
        differ.append("graph")
    if differ:
        first = differ[0]
        detail = "" if first == "graph" else \
            f" ({first}: {have.get(first)!r} there, {want.get(first)!r} now)"
        raise InputError(f"{directory}: job {job['id']} was started with other settings: "
                         f"{', '.join(differ)}{detail}; use another --out, or the settings "
                         "it was started with")


def run_job(
    job: Mapping[str, Any],
    directory: str | os.PathLike[str],
    *,
    tensorboard: str | os.PathLike[str] | None = None,
    progress: Callable[[str, int], Any] | None = None,
    max_steps: int | None = None,
    interval: float = 1.0,
) -> dict[str, Any]:
    """Run ``job`` in ``directory`` until it finishes (or ``max_steps`` teacher steps).

    Args:
        job: the job (see :meth:`lgts.experiments.spec.Sweep.jobs`).
        directory: its run directory: created, or resumed when it holds the run.
        tensorboard: a folder for the edges' TensorBoard logs (None: none).
        progress: called with ``(job id, interactions)`` at most every ``interval``
            seconds while the job trains.
        max_steps: stop after this many teacher steps (with a checkpoint).
        interval: seconds between two ``progress`` calls.

    Returns:
        ``{"id", "status", "interactions", "converged", "wall_s", "error",
        "traceback"}`` with status ``done``, ``partial`` (``max_steps`` reached) or
        ``failed``; never raises for a failed run (KeyboardInterrupt passes).
    """
    started = time.perf_counter()
    outcome: dict[str, Any] = {"id": job["id"], "status": "failed", "interactions": 0,
                               "converged": False, "wall_s": 0.0, "error": None,
                               "traceback": None}
    directory = Path(directory)
    try:
        if job_state(directory) == "done":
            data = read_json(directory / RESULT_FILE)
        else:
            data = _train(job, directory, tensorboard, progress, max_steps, interval)
        if data is None:
            outcome["status"] = "partial"
            state = read_json(directory / CHECKPOINT_DIR / STATE_FILE)
            outcome["interactions"] = int(state["teacher"].get("interactions", 0))
        else:
            outcome.update(status="done", interactions=int(data["interactions"]),
                           converged=bool(data["converged"]))
    except KeyboardInterrupt:
        raise
    except Exception as err:
        message = str(err).strip().splitlines()[0] if str(err).strip() else ""
        outcome["error"] = f"{type(err).__name__}: {message}" if message else type(err).__name__
        outcome["traceback"] = "".join(traceback.format_exception(err))
    outcome["wall_s"] = time.perf_counter() - started
    return outcome


def _train(job: Mapping[str, Any], directory: Path, tensorboard: Any,
           progress: Callable[[str, int], Any] | None, max_steps: int | None,
           interval: float) -> dict[str, Any] | None:
    from lgts.graphs.subgoal import SubgoalGraph
    from lgts.rl.approaches import PolicyRun, create_run, open_run

    if (directory / RUN_FILE).is_file():
        run = open_run(directory, tensorboard=tensorboard)
    else:
        config = RunConfig.from_dict(job["config"])
        graph = SubgoalGraph.from_json(job["graph"], file=f"job {job['id']}")
        run = create_run(directory, config, graph, tensorboard=tensorboard)
    if isinstance(run, PolicyRun):  # a single policy: no teacher events to follow
        data = run.run(progress=False, max_steps=max_steps)
        if progress is not None:
            progress(job["id"], int(run.interactions))
        return data
    callbacks = []
    if progress is not None:
        last = [0.0]
        job_id = job["id"]

        def report(event: Any) -> None:
            now = time.monotonic()
            if event.kind == "step" and now - last[0] >= interval:
                last[0] = now
                progress(job_id, int(event.interactions))

        callbacks.append(report)
    return run.run(progress=False, max_steps=max_steps, callbacks=callbacks)


# -- moving run directories as bytes -------------------------------------------------------
def pack(directory: str | os.PathLike[str]) -> bytes:
    """The files under ``directory`` as a gzipped tar (paths relative to it)."""
    directory = Path(directory)
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz", compresslevel=1) as tar:
        if directory.is_dir():
            for path in sorted(p for p in directory.rglob("*") if p.is_file()):
                tar.add(path, arcname=path.relative_to(directory).as_posix())
    return buffer.getvalue()


def unpack(data: bytes, directory: str | os.PathLike[str], *, prune: bool = True) -> None:
    """Write the files of :func:`pack` output into ``directory``, each atomically.

    Files go in the order a run writes them: everything else, then
    ``checkpoint/state.json``, then ``result.json`` and ``stats.json``; with ``prune``,
    files of ``directory`` the archive lacks are deleted after that (stale checkpoint
    models).
    """
    directory = Path(directory)
    last = {f"{CHECKPOINT_DIR}/{STATE_FILE}": 1, RESULT_FILE: 2, STATS_FILE: 3}
    names = []
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as tar:
        members = [m for m in tar.getmembers() if m.isfile()]
        for member in members:
            name = Path(member.name)
            if name.is_absolute() or ".." in name.parts:
                raise ValueError(f"unsafe path in a run archive: {member.name!r}")
        members.sort(key=lambda m: last.get(m.name, 0))
        for member in members:
            fh = tar.extractfile(member)
            assert fh is not None
            atomic_write(directory / member.name, fh.read())
            names.append(member.name)
    if prune and directory.is_dir():
        keep = set(names)
        for path in directory.rglob("*"):
            if path.is_file() and path.relative_to(directory).as_posix() not in keep:
                path.unlink()
