"""Running the jobs of a sweep: on a local process pool or as Ray tasks.

:func:`run_sweep` is the driver. It skips finished jobs, checks that started ones are
the same jobs (same settings and graph), hands the rest to a runner, records every
job's status in ``OUT/sweep.json`` (atomically, after each change; a failed job with
its error and traceback) and shows the sweep's progress. Every job writes its own run
directory ``OUT/SETTING/APPROACH-GRAPH-seedS``.

Runners:

- :class:`PoolRunner`: ``workers`` processes (default one per core), one job at a
  time each, torch at one thread per job (:func:`lgts.rl.run.default_threads`).
  Jobs run where their run directories are, so a job killed with its sweep resumes
  from its last checkpoint when the sweep is run again.
- :class:`RayRunner`: each job is a Ray task of one CPU on a running Ray cluster (or
  a local instance). Workers need no shared file system: a task receives the job and
  its run directory so far (bytes), trains for at most ``steps`` teacher steps in a
  private folder, and sends the directory back; the driver writes it under ``OUT``
  and sends the next segment until the run finishes. A sweep interrupted on Ray thus
  loses at most one segment per job. Ray is imported only by this runner.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

from lgts.errors import InputError
from lgts.experiments.jobs import check_directory, job_state, pack, run_job, unpack
from lgts.io import read_json, write_json
from lgts.validate import check_int

SWEEP_FILE = "sweep.json"
SWEEP_FORMAT = "lgts.sweep/1"
#: Teacher steps a Ray task runs before it sends its run directory back.
DEFAULT_RAY_STEPS = 50


def default_workers() -> int:
    """One worker per core this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


# -- runners -------------------------------------------------------------------------------
class PoolRunner:
    """Jobs on a local process pool (``spawn`` processes, one job at a time each).

    Args:
        workers: processes (default :func:`default_workers`).
        tensorboard: a folder for TensorBoard logs, one sub-folder per job.
    """

    def __init__(self, workers: int | None = None, *,
                 tensorboard: str | os.PathLike[str] | None = None) -> None:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        self.capacity = workers or default_workers()
        self.tensorboard = tensorboard
        context = multiprocessing.get_context("spawn")
        self._queue = context.Queue()
        self._pool = ProcessPoolExecutor(self.capacity, mp_context=context,
                                         initializer=_pool_init, initargs=(self._queue,))
        self._futures: dict[Any, str] = {}

    def submit(self, job: Mapping[str, Any], directory: Path) -> None:
        """Start ``job`` in ``directory``."""
        tb = None if self.tensorboard is None else Path(self.tensorboard) / job["dir"]
        future = self._pool.submit(_pool_job, dict(job), str(directory), tb)
        self._futures[future] = job["id"]

    def poll(self, timeout: float) -> tuple[list[dict[str, Any]], list[tuple[str, int]]]:
        """Finished jobs' outcomes and ``(job id, interactions)`` updates, within ``timeout``."""
        from concurrent.futures import FIRST_COMPLETED, wait

        done, _ = wait(list(self._futures), timeout=timeout, return_when=FIRST_COMPLETED)
        outcomes = []
        for future in done:
            job_id = self._futures.pop(future)
            try:
                outcomes.append(future.result())
            except Exception as err:
                outcomes.append({"id": job_id, "status": "failed", "interactions": 0,
                                 "converged": False, "wall_s": 0.0,
                                 "error": f"worker process failed: {type(err).__name__}: {err}",
                                 "traceback": None})
        updates = []
        while True:
            try:
                updates.append(self._queue.get_nowait())
            except Exception:
                break
        return outcomes, updates

    def close(self, *, cancel: bool = False) -> None:
        """Shut the pool down (``cancel``: without waiting for running jobs)."""
        if cancel:
            for process in list(getattr(self._pool, "_processes", {}).values()):
                with contextlib.suppress(Exception):
                    process.terminate()
        self._pool.shutdown(wait=not cancel, cancel_futures=cancel)
        self._queue.close()


_QUEUE: Any = None


def _pool_init(queue: Any) -> None:
    global _QUEUE
    _QUEUE = queue
    watch_parent(os.getppid())


def watch_parent(parent: int, interval: float = 1.0) -> threading.Thread:
    """End this process soon after ``parent`` ends (a daemon thread polls the parent pid).

    A pool worker outlives a driver killed with ``kill -9``; left running, it would go on
    writing its job's run directory while a rerun of the sweep resumes the same job.
    """
    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval)
        os._exit(3)

    thread = threading.Thread(target=watch, name="lgts-parent-watch", daemon=True)
    thread.start()
    return thread


def _pool_job(job: dict[str, Any], directory: str, tensorboard: Path | None) -> dict[str, Any]:
    def progress(job_id: str, interactions: int) -> None:
        if _QUEUE is not None:
            _QUEUE.put((job_id, interactions))

    return run_job(job, directory, tensorboard=tensorboard, progress=progress)


#: Seconds :func:`check_ray_address` waits for a cluster's port to accept a connection.
RAY_CONNECT_TIMEOUT = 5.0


def check_ray_address(address: str, timeout: float = RAY_CONNECT_TIMEOUT) -> None:
    """Refuse a Ray address that is malformed or where nothing accepts a connection.

    ``ray.init`` given a port where no cluster runs retries for minutes before it gives
    up, and takes text that is no address as a ValueError; this answers in at most
    ``timeout`` seconds.

    Raises:
        InputError: ``address`` is not ``HOST:PORT`` (or ``ray://HOST:PORT``), or a TCP
            connection to it fails; names the address.

    Examples:
        >>> check_ray_address("head-node")
        Traceback (most recent call last):
        ...
        lgts.errors.InputError: --ray: expected auto or a cluster's address HOST:PORT \
(or ray://HOST:PORT), got 'head-node'
    """
    import socket

    host, _, port = address.removeprefix("ray://").rpartition(":")
    host = host.strip("[]")  # an IPv6 address in brackets
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"--ray: expected auto or a cluster's address HOST:PORT (or "
                         f"ray://HOST:PORT), got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as err:
        reason = "timed out" if isinstance(err, TimeoutError) else err.strerror or str(err)
        raise InputError(f"--ray {address}: no Ray cluster answers there ({reason}); start "
                         "one with ray start --head, or use --ray auto") from None


class RayRunner:
    """Jobs as Ray tasks of one CPU each; run directories travel as bytes.

    Args:
        address: ``"auto"`` (connect to the Ray instance on this machine if one runs,
            else start one) or a cluster address (``HOST:PORT``, ``ray://HOST:PORT``);
            ignored when Ray is already initialised (``ray.init`` called by the caller).
        workers: jobs at once (default: the cluster's CPUs).
        steps: teacher steps per task (:data:`DEFAULT_RAY_STEPS`).
        tensorboard: a folder for TensorBoard logs, one sub-folder per job (the
            workers' logs travel back with the run directories).

    Raises:
        InputError: Ray is not installed, or ``address`` is not ``HOST:PORT`` or nothing
            answers there (:func:`check_ray_address`).
    """

    def __init__(self, address: str | None = "auto", *, workers: int | None = None,
                 steps: int = DEFAULT_RAY_STEPS,
                 tensorboard: str | os.PathLike[str] | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise InputError("--ray needs Ray: pip install 'lgts[ray]' (plain ray; not "
                             "ray[rllib], which downgrades gymnasium)") from None
        check_int("--ray-steps", steps, low=1)
        self._ray = ray
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"log_to_driver": False}
            if address not in (None, "auto"):
                check_ray_address(address)
                kwargs["address"] = address
            ray.init(**kwargs)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.capacity = workers or max(1, cpus)
        self.steps = steps
        self.tensorboard = None if tensorboard is None else Path(tensorboard)
        self._task = ray.remote(num_cpus=1, max_retries=0)(_ray_job)
        # the tasks' progress reports: a mailbox actor they post to without waiting
        self._queue = ray.remote(num_cpus=0)(ProgressBox).remote()
        self._pending: dict[Any, tuple[dict[str, Any], Path, float]] = {}

    def submit(self, job: Mapping[str, Any], directory: Path,
               started: float | None = None) -> None:
        """Send the next segment of ``job``, with its run directory so far."""
        blob = pack(directory) if (directory / "run.json").is_file() else None
        ref = self._task.remote(dict(job), blob, self.steps, self._queue,
                                self.tensorboard is not None)
        self._pending[ref] = (dict(job), directory,
                              time.perf_counter() if started is None else started)

    def poll(self, timeout: float) -> tuple[list[dict[str, Any]], list[tuple[str, int]]]:
        """Finished jobs' outcomes and progress updates; unfinished jobs go on."""
        ray = self._ray
        ready, _ = ray.wait(list(self._pending), num_returns=1, timeout=timeout)
        outcomes = []
        for ref in ready:
            job, directory, started = self._pending.pop(ref)
            try:
                outcome, blob, tb_blob = ray.get(ref)
            except Exception as err:
                outcome, blob, tb_blob = ({"id": job["id"], "status": "failed",
                                           "interactions": 0, "converged": False,
                                           "error": f"Ray task failed: {type(err).__name__}: "
                                                    f"{str(err).strip().splitlines()[0]}",
                                           "traceback": str(err)}, None, None)
            if blob is not None:
                unpack(blob, directory)
            if tb_blob is not None and self.tensorboard is not None:
                unpack(tb_blob, self.tensorboard / job["dir"], prune=False)
            if outcome["status"] == "partial":
                self.submit(job, directory, started)
                continue
            outcome["wall_s"] = time.perf_counter() - started
            outcomes.append(outcome)
        updates: list[tuple[str, int]] = []
        with contextlib.suppress(Exception):  # progress is best effort
            # Ray types an actor handle's methods as the class's plain methods, without
            # their .remote
            reports = ray.get(self._queue.take.remote(), timeout=5)  # type: ignore[attr-defined]
            updates = [(job_id, interactions) for job_id, interactions in reports]
        return outcomes, updates

    def close(self, *, cancel: bool = False) -> None:
        """Cancel pending tasks when ``cancel``; the Ray instance is left running."""
        if cancel:
            for ref in list(self._pending):
                with contextlib.suppress(Exception):
                    self._ray.cancel(ref, force=True)
        self._pending.clear()
        with contextlib.suppress(Exception):
            # Ray types the handle of a remote class as the handle or the class itself
            self._ray.kill(self._queue)  # type: ignore[arg-type]


class ProgressBox:
    """A mailbox (made a Ray actor by :class:`RayRunner`) for ``(job id, interactions)``."""

    def __init__(self) -> None:
        self.items: list[tuple[str, int]] = []

    def put(self, item: tuple[str, int]) -> None:
        """Add a report."""
        self.items.append(item)

    def take(self) -> list[tuple[str, int]]:
        """The reports so far, emptying the box."""
        items, self.items = self.items, []
        return items


def _ray_job(job: dict[str, Any], blob: bytes | None, steps: int, queue: Any,
             tensorboard: bool) -> tuple[dict[str, Any], bytes | None, bytes | None]:
    import tempfile

    with tempfile.TemporaryDirectory(prefix="lgts-job-") as tmp:
        directory = Path(tmp) / "run"
        directory.mkdir()
        if blob is not None:
            unpack(blob, directory)
        tb = Path(tmp) / "tensorboard" if tensorboard else None

        def progress(job_id: str, interactions: int) -> None:
            with contextlib.suppress(Exception):  # fire and forget: never wait on the box
                queue.put.remote((job_id, interactions))

        outcome = run_job(job, directory, tensorboard=tb, progress=progress, max_steps=steps)
        back = pack(directory) if (directory / "run.json").is_file() else None
        tb_back = pack(tb) if tb is not None and tb.is_dir() else None
        return outcome, back, tb_back


# -- the driver ----------------------------------------------------------------------------
def run_sweep(
    jobs: Sequence[Mapping[str, Any]],
    out: str | os.PathLike[str],
    runner: Any,
    *,
    sweep: Mapping[str, Any] | None = None,
    view: SweepView | None = None,
) -> list[dict[str, Any]]:
    """Run every unfinished job of ``jobs`` on ``runner``; record them in ``sweep.json``.

    Args:
        jobs: the jobs (:meth:`lgts.experiments.spec.Sweep.jobs`).
        out: the sweep's output folder.
        runner: a :class:`PoolRunner` or :class:`RayRunner` (closed at the end).
        sweep: what ``sweep.json`` records besides the jobs (the file, settings, axis).
        view: the live view (None: none).

    Returns:
        Every job's record (``id``, ``dir``, ..., ``status``: done or failed,
        ``error``, ``traceback``), in the order of ``jobs``.

    Raises:
        InputError: a job's run directory holds a run with other settings.
    """
    out = Path(out)
    records = _initial_records(jobs, out)
    previous = _previous(out)
    for job_id, record in records.items():
        old = previous.get(job_id)
        if old is not None and record["status"] == "queued" and old.get("status") == "failed":
            record["last_error"] = old.get("error")
    header = dict(sweep or {})
    _write_sweep(out, header, records, previous)
    queued = [job for job in jobs if records[job["id"]]["status"] == "queued"]
    by_id = {job["id"]: job for job in jobs}
    running: dict[str, float] = {}
    if view is not None:
        view.start(records)
    try:
        while queued or running:
            _submit_ready(queued, running, records, out, runner, view)
            outcomes, updates = runner.poll(0.5)
            if view is not None:
                for job_id, interactions in updates:
                    view.progress(job_id, interactions)
            for outcome in outcomes:
                running.pop(outcome["id"], None)
                record = _finish(records[outcome["id"]], outcome)
                _write_sweep(out, header, records, previous)
                if view is not None:
                    view.finished(by_id[outcome["id"]], record)
            if view is not None:
                view.draw()
    except BaseException:
        runner.close(cancel=True)
        for record in records.values():
            if record["status"] == "running":
                record["status"] = "queued"
        _write_sweep(out, header, records, previous)
        if view is not None:
            view.close()
        raise
    runner.close()
    if view is not None:
        view.close()
    return [records[job["id"]] for job in jobs]


def _initial_records(jobs: Sequence[Mapping[str, Any]], out: Path) -> dict[str, dict[str, Any]]:
    """Each job's record: queued, or done when its run directory holds a finished run.

    Raises:
        InputError: a job's run directory holds a run with other settings.
    """
    records = {job["id"]: _record(job) for job in jobs}
    for job in jobs:
        directory = out / job["dir"]
        check_directory(job, directory)
        state = job_state(directory)
        if state == "done":
            result = read_json(directory / "result.json")
            records[job["id"]].update(status="done", interactions=result["interactions"],
                                      converged=result["converged"])
    return records


def _submit_ready(queued: list[Mapping[str, Any]], running: dict[str, float],
                  records: Mapping[str, dict[str, Any]], out: Path, runner: Any,
                  view: SweepView | None) -> None:
    """Hand queued jobs to the runner while it has room."""
    while queued and len(running) < runner.capacity:
        job = queued.pop(0)
        records[job["id"]]["status"] = "running"
        running[job["id"]] = time.perf_counter()
        runner.submit(job, out / job["dir"])
        if view is not None:
            view.started(job["id"])


def _finish(record: dict[str, Any], outcome: Mapping[str, Any]) -> dict[str, Any]:
    """A job's record updated with its outcome (done or failed); the record."""
    record.update(status=outcome["status"], error=outcome.get("error"),
                  traceback=outcome.get("traceback"),
                  interactions=outcome.get("interactions"),
                  converged=outcome.get("converged"),
                  wall_s=outcome.get("wall_s"))
    if record["status"] == "done":
        record.pop("last_error", None)
    return record


def _record(job: Mapping[str, Any]) -> dict[str, Any]:
    return {"id": job["id"], "dir": job["dir"], "setting": job["setting"],
            "approach": job["approach"], "graph": job["graph_name"],
            "graph_kind": job["graph_kind"], "seed": job["seed"],
            "budget": job["config"].get("budget"), "status": "queued", "error": None,
            "traceback": None}


def _previous(out: Path) -> dict[str, dict[str, Any]]:
    path = out / SWEEP_FILE
    if not path.is_file():
        return {}
    with contextlib.suppress(Exception):
        data = read_json(path)
        if data.get("format") == SWEEP_FORMAT:
            return {item["id"]: item for item in data.get("jobs", [])}
    return {}


def _write_sweep(out: Path, header: Mapping[str, Any], records: Mapping[str, dict[str, Any]],
                 previous: Mapping[str, dict[str, Any]]) -> None:
    """``sweep.json``: this run's jobs, then those of other runs it did not name.

    The other jobs' records are read from the file as it is now (``previous``, what it
    held when this run started, where it cannot be read), so a second ``lgts
    experiment`` on the same folder with other jobs (``--settings``, ``--seeds``) does
    not write back stale records of the jobs the first one is running.
    """
    old_header: dict[str, Any] = {}
    path = out / SWEEP_FILE
    if path.is_file():
        with contextlib.suppress(Exception):
            old_header = read_json(path)
    settings = dict(old_header.get("settings") or {})
    settings.update(header.get("settings") or {})
    now = {r["id"]: r for r in old_header.get("jobs") or []
           if isinstance(r, dict) and isinstance(r.get("id"), str)}
    jobs = [dict(r) for r in records.values()]
    jobs += [dict(r) for job_id, r in (now or previous).items() if job_id not in records]
    data = {"format": SWEEP_FORMAT, **{k: v for k, v in header.items() if k != "settings"},
            "settings": settings, "jobs": jobs}
    write_json(path, data)


# -- the live view -------------------------------------------------------------------------
class SweepView:
    """The sweep's progress on a stream: a status line, and a line per finished job.

    The status line (redrawn in place on a terminal, at most twice a second) counts
    the jobs done, running, failed and queued, the interactions so far and an
    estimate of the time left: from the jobs finished in this session (their mean
    wall-clock time, spread over the workers) once there are some, before that an
    upper bound from the interactions rate and the budgets still open.

    Args:
        workers: jobs at once.
        file: the stream (standard error by default).
        live: redraw the status line (default: when ``file`` is a terminal).
        every: when not ``live``, write the status line as a line of its own every
            ``every`` seconds (None: only at the end), for logs of long sweeps.
    """

    def __init__(self, workers: int, *, file: IO[str] | None = None,
                 live: bool | None = None, every: float | None = None) -> None:
        self.workers = max(1, workers)
        self.file = file or sys.stderr
        self.live = self.file.isatty() if live is None else live
        self.every = every
        self.records: dict[str, dict[str, Any]] = {}
        self.current: dict[str, int] = {}
        self.begun = time.perf_counter()
        self.first: dict[str, int] = {}
        self.walls: list[float] = []
        self._drawn = 0.0
        self._width = 0

    def start(self, records: Mapping[str, dict[str, Any]]) -> None:
        """Begin with the jobs' records (finished ones count as done)."""
        self.records = dict(records)
        self.begun = time.perf_counter()
        done = sum(1 for r in records.values() if r["status"] == "done")
        if done:
            self._line(f"{done} of {len(records)} jobs already finished")

    def started(self, job_id: str) -> None:
        """A job was handed to a worker."""
        self.current.setdefault(job_id, 0)

    def progress(self, job_id: str, interactions: int) -> None:
        """A running job reported its interactions."""
        self.first.setdefault(job_id, interactions)
        self.current[job_id] = interactions

    def finished(self, job: Mapping[str, Any], record: Mapping[str, Any]) -> None:
        """A job ended: write its line."""
        self.current.pop(job["id"], None)
        self.records[job["id"]] = dict(record)
        wall = float(record.get("wall_s") or 0.0)
        counts = self.counts()
        total = sum(counts.values())
        where = f"[{counts['done'] + counts['failed']}/{total}]"
        if record["status"] == "done":
            self.walls.append(wall)
            goal = "goal reached" if record.get("converged") else "goal not reached"
            self._line(f"{where} done    {job['id']}: {goal}, "
                       f"{int(record.get('interactions') or 0):,} interactions, "
                       f"{_duration(wall)}")
        else:
            self._line(f"{where} FAILED  {job['id']}: {record.get('error')}")

    def counts(self) -> dict[str, int]:
        """Jobs done, running, failed and queued."""
        out = dict.fromkeys(("done", "running", "failed", "queued"), 0)
        for record in self.records.values():
            status = record["status"]
            if status == "done" or status == "failed":
                out[status] += 1
            elif record["id"] in self.current:
                out["running"] += 1
            else:
                out["queued"] += 1
        return out

    def interactions(self) -> int:
        """Interactions of the finished jobs plus the running jobs' so far."""
        done = sum(int(r.get("interactions") or 0) for r in self.records.values()
                   if r["status"] == "done")
        return done + sum(self.current.values())

    def time_left(self) -> float | None:
        """Seconds left (estimate), or None before there is anything to go by."""
        counts = self.counts()
        if counts["running"] + counts["queued"] == 0:
            return 0.0
        if self.walls:
            mean = sum(self.walls) / len(self.walls)
            return mean * (counts["queued"] + 0.5 * counts["running"]) / self.workers
        gained = sum(n - self.first.get(j, n) for j, n in self.current.items())
        elapsed = time.perf_counter() - self.begun
        if gained <= 0 or elapsed <= 0:
            return None
        left = 0
        for record in self.records.values():
            if record["status"] in ("done", "failed") or record.get("budget") is None:
                continue
            left += max(0, int(record["budget"]) - self.current.get(record["id"], 0))
        return left / (gained / elapsed)

    def status_line(self) -> str:
        """``jobs: 3 done, 2 running, 0 failed, 7 queued | 1.2M interactions | ~4m left``."""
        c = self.counts()
        left = self.time_left()
        if left is None:
            eta = "time left: -"
        elif self.walls or left == 0:
            eta = f"~{_duration(left)} left"
        else:
            eta = f"at most ~{_duration(left)} left"
        return (f"jobs: {c['done']} done, {c['running']} running, {c['failed']} failed, "
                f"{c['queued']} queued | {self.interactions():,} interactions | {eta}")

    def draw(self, *, force: bool = False) -> None:
        """Redraw the status line (on a terminal, at most twice a second)."""
        now = time.perf_counter()
        if not self.live:
            if self.every is not None and now - max(self._drawn, self.begun) >= self.every:
                self._drawn = now
                self._line(self.status_line())
            return
        if not force and now - self._drawn < 0.5:
            return
        self._drawn = now
        text = self.status_line()
        self.file.write("\r" + text.ljust(self._width))
        self._width = len(text)
        self.file.flush()

    def close(self) -> None:
        """End the status line."""
        if self.live:
            self.draw(force=True)
            self.file.write("\n")
            self.file.flush()
        else:
            self._line(self.status_line())

    def _line(self, text: str) -> None:
        if self.live and self._width:
            self.file.write("\r" + " " * self._width + "\r")
            self._width = 0
        self.file.write(text + "\n")
        self.file.flush()


def _duration(seconds: float) -> str:
    """``42s``, ``3m05s``, ``2h07m``.

    Examples:
        >>> _duration(42.4), _duration(185), _duration(7620)
        ('42s', '3m05s', '2h07m')
    """
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds}s"
    if seconds < 3600:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"


def summarise(records: Iterable[Mapping[str, Any]]) -> tuple[int, int, int]:
    """(jobs, finished, failed) of the records :func:`run_sweep` returns."""
    records = list(records)
    return (len(records), sum(1 for r in records if r["status"] == "done"),
            sum(1 for r in records if r["status"] != "done"))


#: RunConfig settings -> the ``lgts train`` flag that sets them (values, then switches).
_TRAIN_FLAGS = {
    "teacher": "--teacher", "interactions_per_step": "--interactions-per-step",
    "horizon": "--horizon", "n_envs": "--n-envs", "window": "--window",
    "eval_episodes": "--eval-episodes", "checkpoint_every": "--checkpoint-every",
    "threads": "--threads", "full_horizon": "--full-horizon", "shaping": "--shaping",
    "shaping_scale": "--shaping-scale", "tscl_tasks": "--tscl-tasks",
}
_TRAIN_SWITCHES = {"eval_deterministic": "--deterministic", "observe_monitor": "--observe-monitor"}


def job_command(job: Mapping[str, Any], out: str | os.PathLike[str],
                quote: Callable[[str], str] | None = None) -> str:
    """The ``lgts train`` command line that runs ``job`` on its own (for ``--dry-run``)."""
    import json
    import shlex

    quote = quote or shlex.quote
    c = job["config"]
    args = ["lgts", "train", "--env", c["env"], "--graph", c["graph"], "--approach",
            c["approach"], "--seed", str(c["seed"])]
    if c.get("budget") is not None:
        args += ["--budget", str(c["budget"])]
    if c.get("env_kwargs"):
        args += ["--env-kwargs", *[f"{k}={json.dumps(v)}" for k, v in c["env_kwargs"].items()]]
    if c.get("domain"):
        args += ["--domain", c["domain"]]
    from lgts.rl.rundir import RunConfig

    # against the defaults of the job's own approach: lgts train gives TSCL its own teacher
    defaults = RunConfig(env="-", graph="-", approach=c["approach"]).to_dict()
    for key, flag in _TRAIN_FLAGS.items():
        if c.get(key) is not None and c.get(key) != defaults.get(key):
            args += [flag, str(c[key])]
    for key, flag in _TRAIN_SWITCHES.items():
        if c.get(key):
            args.append(flag)
    if c.get("ppo_kwargs"):
        args += ["--ppo", *[f"{k}={json.dumps(v)}" for k, v in c["ppo_kwargs"].items()]]
    if c.get("teacher_config"):
        args += ["--teacher-set",
                 *[f"{k}={json.dumps(v)}" for k, v in c["teacher_config"].items()]]
    args += ["--out", str(Path(out) / job["dir"])]
    return " ".join(quote(a) for a in args)
