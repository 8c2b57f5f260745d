"""Reading the files of a run directory without trusting them.

Every file of a run can be damaged (a disk, a kill, an editor): reading one goes
through :func:`reading`, which turns whatever the malformed content raises into one
:class:`DamagedRunFile` error naming the file. The checkpoint records the SHA-256 of
every model and environment pickle it names (:func:`digest`), and :func:`read_checked`
refuses a file whose bytes differ before it is unpickled. A digest only detects
damage or a swapped file; a pickle can still run code, so resume only your own runs.

A lock (:func:`lock_run`) keeps two processes from training (or evaluating) one run
directory at once.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from lgts.errors import InputError

#: The lock file in a run directory (holds the pid of the process training it).
LOCK_FILE = ".lock"


class DamagedRunFile(InputError):
    """A file of a run directory is damaged, hand-edited or does not match its checkpoint."""


def digest(data: bytes) -> str:
    """The SHA-256 of ``data``, in hex."""
    return hashlib.sha256(data).hexdigest()


@contextmanager
def reading(path: str | os.PathLike[str], what: str) -> Iterator[None]:
    """Turn any error of reading malformed content inside the block into one naming ``path``.

    Args:
        path: the file being read.
        what: what it is ("run file", "checkpoint", "model"), for the message.

    Raises:
        DamagedRunFile: the block raised on malformed content (an InputError that
            does not name a file yet gets ``path`` in front).
    """
    try:
        yield
    except DamagedRunFile:
        raise
    except InputError as err:
        raise DamagedRunFile(f"{path}: {err}") from None
    except FileNotFoundError as err:
        missing = err.filename or path
        raise DamagedRunFile(f"{missing}: missing (the {what} {path} needs it)") from None
    except (KeyError, IndexError, TypeError, ValueError, AttributeError, EOFError,
            OverflowError, RecursionError, AssertionError) as err:
        detail = _detail(err)
        raise DamagedRunFile(f"{path}: damaged or hand-edited {what} ({type(err).__name__}"
                             f"{': ' + detail if detail else ''})") from None


#: A Python object's default repr (``<_io.BytesIO object at 0x7f...>``), which a loader's
#: message may quote for the in-memory file it was given.
_OBJECT_REPR = re.compile(r"<[\w.]+ object at 0x[0-9a-fA-F]+>")


def _detail(err: BaseException) -> str:
    """``err``'s message on one line, at most 200 characters, with no object reprs."""
    return " ".join(_OBJECT_REPR.sub("", str(err)).split())[:200]


def read_checked(path: Path, expected: str | None, what: str) -> bytes:
    """The bytes of ``path``, checked against the SHA-256 the checkpoint recorded.

    Raises:
        DamagedRunFile: the file is missing, unreadable or differs from ``expected``.
    """
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise DamagedRunFile(f"{path}: missing ({what} named by the checkpoint)") from None
    except OSError as err:
        raise DamagedRunFile(f"{path}: cannot read: {err.strerror or err}") from None
    if expected is not None and digest(data) != expected:
        raise DamagedRunFile(f"{path}: its SHA-256 differs from the one the checkpoint "
                             f"recorded: the {what} is damaged or was replaced")
    return data


def unpickle(data: bytes, path: Path, what: str) -> Any:
    """Unpickle ``data`` read from ``path``; anything it raises names the file.

    Raises:
        DamagedRunFile: the pickle does not load.
    """
    import pickle

    try:
        return pickle.loads(data)
    except Exception as err:
        raise DamagedRunFile(f"{path}: damaged {what} ({type(err).__name__}: "
                             f"{_detail(err)})") from None


@contextmanager
def lock_run(directory: str | os.PathLike[str]) -> Iterator[IO[str] | None]:
    """Hold the run directory's lock for the block (no-op where ``fcntl`` is missing).

    Raises:
        InputError: another process holds it; the message names its pid.
    """
    handle = acquire(directory)
    try:
        yield handle
    finally:
        release(handle)


def acquire(directory: str | os.PathLike[str]) -> IO[str] | None:
    """Take the run directory's lock and return its open file (keep it open to hold it).

    The lock is ``flock`` on ``DIR/.lock``, which holds the owner's pid while it is
    held and is removed by :func:`release`; a lock file left by a killed process
    holds no lock, so it never blocks a resume.

    Raises:
        InputError: another process holds the lock.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on POSIX
        return None
    path = Path(directory) / LOCK_FILE
    for _ in range(5):
        try:
            handle = open(path, "a+", encoding="utf-8")
        except OSError as err:
            raise InputError(f"{path}: cannot create the run's lock: "
                             f"{err.strerror or err}") from None
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.seek(0)
            owner = handle.read().strip() or "unknown"
            handle.close()
            raise InputError(f"{directory}: another process (pid {owner}) is using this run "
                             "directory; wait for it to end or stop it, then try "
                             "again") from None
        try:
            same = os.stat(path).st_ino == os.fstat(handle.fileno()).st_ino
        except FileNotFoundError:
            same = False
        if same:  # not a file its last holder removed after this one opened it
            handle.seek(0)
            handle.truncate()
            handle.write(f"{os.getpid()}\n")
            handle.flush()
            return handle
        handle.close()
    raise InputError(f"{path}: cannot take the run's lock (the file keeps changing)")


def release(handle: IO[str] | None) -> None:
    """Give the lock of :func:`acquire` back and remove the lock file."""
    if handle is None:
        return
    try:
        os.unlink(handle.name)
    except OSError:
        pass
    handle.close()


__all__ = ["LOCK_FILE", "DamagedRunFile", "acquire", "digest", "lock_run", "read_checked",
           "reading", "release", "unpickle"]
