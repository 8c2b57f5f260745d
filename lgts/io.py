"""Small I/O helpers: safe output, atomic writes, JSON and TOML loading with located errors.

Every file lgts writes goes through :func:`write_file` (or :func:`atomic_write`, the same
thing under its older name), so one set of rules holds for every command's ``-o`` and
every file of a run directory:

- a regular file (or a new path) is replaced atomically: the data goes to a temporary
  file in the same folder, which is renamed over the target only once it is complete,
  so a crash or a full disk leaves the old file or the new one, never a torn one;
- a symbolic link is followed: its target is written (atomically, when a regular file);
- a character device or a FIFO (``/dev/stdout``, ``/dev/null``, a named pipe) is
  written to directly, never replaced; a socket or a block device is refused;
- ``-`` is standard output (:func:`write_output`);
- a directory, a parent that is a file, a read-only folder, a full disk: an
  :class:`~lgts.errors.OutputError` naming the path given, and no partial file.
"""

from __future__ import annotations

import json
import os
import stat
import sys
import tempfile
from pathlib import Path
from typing import Any

from lgts.errors import InputError, OutputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.10 only
    import tomli as tomllib

#: The largest JSON file the readers take, in bytes (a run's files and llm.json files are
#: a few megabytes at most).
MAX_JSON_BYTES = 256 * 2**20


def _describe(err: OSError) -> str:
    return err.strerror or type(err).__name__


def output_error(path: str | os.PathLike[str], err: OSError) -> OutputError:
    """The :class:`OutputError` for an ``OSError`` raised while writing ``path``."""
    return OutputError(f"{os.fspath(path)}: cannot write: {_describe(err)}")


def write_file(path: str | os.PathLike[str], data: str | bytes) -> None:
    """Write ``data`` (text as UTF-8) to ``path`` by the rules of the module docstring.

    Raises:
        OutputError: ``path`` is a directory, a socket or a block device, or writing
            failed (a missing permission, a full disk, a parent that is a file); the
            message names ``path``.
    """
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    given = os.fspath(path)
    try:
        try:
            mode: int | None = os.stat(given).st_mode  # follows links
        except FileNotFoundError:
            mode = None
        if mode is not None and stat.S_ISDIR(mode):
            raise OutputError(f"{given}: is a directory; name a file to write")
        if mode is not None and (stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)):
            with open(given, "wb") as fh:  # /dev/stdout, /dev/null, a named pipe
                fh.write(raw)
            return
        if mode is not None and not stat.S_ISREG(mode):
            raise OutputError(f"{given}: not a regular file, a character device or a FIFO; "
                              "refusing to replace it")
        # A link (even a dangling one) is replaced at its target, never by a file.
        _replace(Path(os.path.realpath(given)), raw)
    except OSError as err:
        raise output_error(given, err) from None


def _replace(path: Path, raw: bytes) -> None:
    if path.parent.exists() and not path.parent.is_dir():
        raise NotADirectoryError(20, "a parent folder is a file", str(path.parent))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp makes the file owner-only; give it the mode a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write(path: str | os.PathLike[str], data: str | bytes) -> None:
    """Write ``data`` to ``path`` atomically (:func:`write_file`: a link's target is written).

    A crash leaves either the old file or the new one, never a torn one.

    Raises:
        OutputError: writing failed; the message names ``path``.
    """
    write_file(path, data)


def write_stdout(data: str | bytes) -> None:
    """Write ``data`` to standard output and flush it.

    Raises:
        OutputError: standard output cannot take it (a full device, a closed pipe).
    """
    try:
        if isinstance(data, bytes):
            sys.stdout.flush()
            sys.stdout.buffer.write(data)
            sys.stdout.buffer.flush()
        else:
            sys.stdout.write(data)
            sys.stdout.flush()
    except OSError as err:
        raise output_error("standard output", err) from None


def write_output(data: str | bytes, path: str | os.PathLike[str] | None) -> None:
    """Write ``data`` to ``path``, or to standard output when path is None or ``"-"``.

    Text written to standard output ends with a newline.

    Raises:
        OutputError: writing failed; the message names the path.
    """
    if path is None or os.fspath(path) == "-":
        if isinstance(data, str) and not data.endswith("\n"):
            data += "\n"
        write_stdout(data)
        return
    write_file(path, data)


def write_json(path: str | os.PathLike[str], obj: Any) -> None:
    """Write ``obj`` as indented JSON to ``path`` atomically (NaN and infinities refused)."""
    try:
        text = json.dumps(obj, indent=2, sort_keys=False, allow_nan=False)
    except ValueError as err:
        raise InputError(f"{os.fspath(path)}: cannot write as JSON: {err}") from None
    atomic_write(path, text + "\n")


def read_text(path: str | os.PathLike[str], *, limit: int | None = None) -> str:
    """The UTF-8 text of ``path``.

    Raises:
        FileNotFoundError: no such file (the CLI names it and exits 2).
        InputError: the file is not UTF-8 text, is larger than ``limit`` bytes, or
            cannot be read; the message names the file.
    """
    path = Path(path)
    try:
        with path.open("rb") as fh:
            raw = fh.read() if limit is None else fh.read(limit + 1)
    except FileNotFoundError:
        raise
    except OSError as err:
        raise InputError(f"{path}: cannot read: {_describe(err)}") from None
    if limit is not None and len(raw) > limit:
        raise InputError(f"{path}: larger than the limit of {limit:,} bytes")
    return decode_text(raw, str(path))


def decode_text(raw: bytes, source: str) -> str:
    """``raw`` decoded as UTF-8; an error names ``source``."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"{source}: not a UTF-8 text file ({err.reason} at byte "
                         f"{err.start})") from None
    return text


def loads_json(text: str, source: str) -> Any:
    """Parse JSON text; an error names ``source`` (with line and column where known).

    Integers of more than Python's digit limit, NaN and infinities, a key given twice in
    one object (JSON leaves its meaning open; Python would keep the last silently), and
    nesting deeper than the parser's recursion limit are errors, not tracebacks.
    """
    def no_constant(name: str) -> Any:
        raise InputError(f"{source}: invalid JSON: {name} is not a JSON number")

    def unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        obj = dict(pairs)
        if len(obj) < len(pairs):
            keys = [key for key, _ in pairs]
            twice = next(key for i, key in enumerate(keys) if key in keys[:i])
            raise InputError(f"{source}: invalid JSON: key {twice!r} appears twice in one object")
        return obj

    try:
        return json.loads(text, parse_constant=no_constant, object_pairs_hook=unique)
    except json.JSONDecodeError as err:
        raise InputError(f"{source}:{err.lineno}:{err.colno}: invalid JSON: {err.msg}") from None
    except RecursionError:
        raise InputError(f"{source}: invalid JSON: nested too deeply") from None
    except InputError:  # NaN or an infinity (no_constant): already names the source
        raise
    except ValueError as err:  # an integer over sys.get_int_max_str_digits() digits
        raise InputError(f"{source}: invalid JSON: {err}") from None


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read a JSON file; a syntax error names the file, line and column."""
    return loads_json(read_text(path, limit=MAX_JSON_BYTES), str(path))


def read_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a TOML file; a syntax error names the file and the position TOML reports."""
    path = Path(path)
    text = read_text(path, limit=MAX_JSON_BYTES)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"{path}: invalid TOML: {err}") from None
    except RecursionError:
        raise InputError(f"{path}: invalid TOML: nested too deeply") from None
    except ValueError as err:  # an integer over Python's digit limit
        raise InputError(f"{path}: invalid TOML: {err}") from None
