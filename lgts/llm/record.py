"""The ``llm.json`` format (``"format": "lgts.llm/1"``): reading and writing.

A file holds an LLM's proposal for a domain::

    {"format": "lgts.llm/1", "domain": "doorkey", "source": "where this came from",
     "model": "llama3.1:70b", "prompt": "...", "n": 4,
     "attempts": [{"response": "raw text", "paths": [["..."]], "errors": ["..."]}],
     "paths": [["At(OutsideRoom)", "Holding(Key_2)", "Unlocked(Door)", "At(Green_Goal)"]]}

A reader needs either ``paths`` (lists of state strings such as
``"Holding(Key_2) & At(Door)"``) or ``responses`` (raw LLM answers, read with the
answer grammar; the ``response`` of each of the ``attempts`` serves when neither is
there). Every other key is optional.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from lgts.domain import MAX_PATHS, Domain, list_domains, load_domain
from lgts.errors import InputError, SpecSyntaxError, UnknownNameError
from lgts.io import read_json, write_json
from lgts.llm.answer import read_state
from lgts.llm.check import check_paths, judge_answer
from lgts.logic import formula as F
from lgts.logic.printer import to_string
from lgts.validate import check_int

if TYPE_CHECKING:
    from lgts.graphs.subgoal import SubgoalGraph

FORMAT = "lgts.llm/1"

#: The keys a file may have, in the order they are written.
KEYS = (
    "format", "domain", "source", "model", "backend", "settings", "created", "prompt", "n",
    "sampling", "attempts", "responses", "paths", "notes",
)


@dataclass
class LLMRecord:
    """An LLM proposal: the paths and where they came from.

    Attributes:
        paths: the valid distinct paths, each a list of state Formulas in canonical names.
        domain: the domain's name, when known.
        source: where the proposal came from (free text).
        model: the model that answered, when known.
        prompt: the first message sent, when recorded.
        n: the number of paths asked for, when known.
        backend: the backend name (``openai``, ``replay``), when recorded.
        settings: the backend's recorded settings (base URL, timeout; never a key).
        sampling: the sampling parameters (temperature, step, seed, max attempts).
        attempts: one dict per answer: ``response``, ``temperature``, ``seed``,
            ``paths``, ``errors``, and ``feedback`` (the reprompt sent after it).
        problems: what reading the file found wrong but could drop (repeated paths,
            invalid paths among ``responses``).
        created: when the proposal was recorded (ISO 8601), when known.
        notes: free text.
        file: the file it was read from, if any.
        checked_domain: the Domain the paths were checked against, if any.
    """

    paths: list[list[F.Formula]]
    domain: str | None = None
    source: str = ""
    model: str | None = None
    prompt: str | None = None
    n: int | None = None
    backend: str | None = None
    settings: dict[str, Any] = field(default_factory=dict)
    sampling: dict[str, Any] = field(default_factory=dict)
    attempts: list[dict[str, Any]] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    created: str | None = None
    notes: str | None = None
    file: Path | None = None
    checked_domain: Domain | None = field(default=None, repr=False, compare=False)

    def path_strings(self) -> list[list[str]]:
        """The paths as lists of state strings."""
        return [[to_string(state) for state in path] for path in self.paths]

    def graph(self, domain: Domain | str | os.PathLike[str] | None = None) -> SubgoalGraph:
        """The sub-goal graph of the paths (union of paths; docs/architecture.md).

        Args:
            domain: gives the avoid condition and the goal node; by default the domain
                the paths were checked against. Paths not checked against this domain
                are checked now.

        Raises:
            InputError: the paths do not fit ``domain``.

        Examples:
            >>> from lgts.resources import specs_dir
            >>> record = load_llm_json(specs_dir() / "doorkey" / "llm.json")
            >>> g = record.graph()
            >>> len(g.nodes), len(g.edges), str(g.avoid)
            (5, 7, 'At(Lava)')
        """
        from lgts.graphs.subgoal import SubgoalGraph

        chosen = self.checked_domain if domain is None else load_domain(domain)
        if chosen is None:
            return SubgoalGraph.from_paths(self.paths, source="llm")
        paths = self.paths
        if chosen != self.checked_domain:
            result = check_paths([_literals_of(p) for p in paths], chosen)
            if result.errors:
                raise InputError(
                    f"the paths{f' of {self.file}' if self.file else ''} do not fit domain "
                    f"{chosen.name!r}: " + "; ".join(result.errors)
                )
            paths = result.valid
        return SubgoalGraph.from_paths(paths, avoid=chosen.avoid, goal=chosen.goal, source="llm")

    def to_json(self) -> dict[str, Any]:
        """The record as an ``llm.json`` object (keys in :data:`KEYS` order)."""
        out: dict[str, Any] = {"format": FORMAT}
        values = {
            "domain": self.domain, "source": self.source, "model": self.model,
            "backend": self.backend, "settings": self.settings or None,
            "created": self.created, "prompt": self.prompt, "n": self.n,
            "sampling": self.sampling or None, "attempts": self.attempts or None,
            "paths": self.path_strings(), "notes": self.notes,
        }
        for key in KEYS:
            if values.get(key) is not None:
                out[key] = values[key]
        return out

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the record to ``path`` atomically."""
        write_json(path, self.to_json())


def _literals_of(path: Sequence[F.Formula]) -> list[tuple[F.Formula, ...]]:
    return [tuple(F.conjuncts(state)) for state in path]


def _resolve_domain(
    domain: Domain | str | os.PathLike[str] | None, declared: Any, path: Path
) -> Domain | None:
    if domain is not None:
        return load_domain(domain)
    if not isinstance(declared, str) or not declared:
        return None
    sibling = path.parent / "domain.toml"
    if sibling.is_file():
        found = load_domain(sibling)
        if found.name == declared:
            return found
    if declared in list_domains():
        return load_domain(declared)
    relative = path.parent / declared
    if relative.exists():
        return load_domain(relative)
    return None


def load_llm_json(
    path: str | os.PathLike[str], domain: Domain | str | os.PathLike[str] | None = None
) -> LLMRecord:
    """Read an ``llm.json`` file.

    Args:
        path: the file.
        domain: the domain to check the paths against (a Domain, a shipped name or a
            path). By default the file's ``domain`` key: a ``domain.toml`` next to the
            file with that name, else the shipped domain of that name, else a path
            relative to the file; a name none of these resolves is recorded unchecked.

    Returns:
        The record. Paths from ``paths`` must all be valid (repeats are dropped); from
        ``responses``, invalid paths are dropped into ``problems`` as the proposer does.

    Raises:
        InputError: the file is no JSON object, a key is unknown or of the wrong type,
            or the paths are invalid; the message names the file and the key.

    Examples:
        >>> from lgts.resources import specs_dir
        >>> record = load_llm_json(specs_dir() / "doorkey" / "llm.json")
        >>> record.domain, len(record.paths), str(record.paths[2][1])
        ('doorkey', 4, 'Unlocked(Door)')
    """
    path = Path(path)
    data = read_json(path)
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a JSON object, got a {type(data).__name__}")
    for key in data:
        if key not in KEYS:
            raise UnknownNameError("key", key, KEYS, where=str(path))
    fmt = data.get("format", FORMAT)
    if fmt != FORMAT:
        raise InputError(f"{path}: key 'format': unknown format {fmt!r}; expected {FORMAT!r}")
    for key in ("domain", "source", "model", "backend", "prompt", "created", "notes"):
        if key in data and data[key] is not None and not isinstance(data[key], str):
            raise InputError(f"{path}: key {key!r} must be a string, got {data[key]!r}")
    for key in ("settings", "sampling"):
        if key in data and not isinstance(data[key], dict):
            raise InputError(f"{path}: key {key!r} must be an object, got {data[key]!r}")
    n = data.get("n")
    if n is not None:
        n = check_int(f"{path}: key 'n'", n, low=1, high=MAX_PATHS)
    attempts = data.get("attempts", [])
    if not isinstance(attempts, list) or not all(isinstance(a, dict) for a in attempts):
        raise InputError(f"{path}: key 'attempts' must be a list of objects")
    checked = _resolve_domain(domain, data.get("domain"), path)
    record = LLMRecord(
        paths=[], domain=checked.name if checked else data.get("domain"),
        source=data.get("source") or "", model=data.get("model"), prompt=data.get("prompt"),
        n=n, backend=data.get("backend"), settings=dict(data.get("settings", {})),
        sampling=dict(data.get("sampling", {})), attempts=list(attempts),
        created=data.get("created"), notes=data.get("notes"), file=path,
        checked_domain=checked,
    )
    if "paths" in data:
        _read_paths(record, data["paths"], checked, path)
    else:
        if "responses" in data:
            responses, key = data["responses"], "responses"
            if not isinstance(responses, list) or not responses or \
                    not all(isinstance(r, str) for r in responses):
                raise InputError(f"{path}: key 'responses' must be a non-empty list of strings")
        else:
            key = "attempts"
            responses = [a.get("response") for a in attempts]
            if not responses or not all(isinstance(r, str) for r in responses):
                raise InputError(
                    f"{path}: needs key 'paths' (lists of state strings) or 'responses' "
                    "(raw LLM answers)"
                )
        _read_responses(record, responses, checked, path, key)
    return record


def _read_paths(record: LLMRecord, value: Any, domain: Domain | None, path: Path) -> None:
    if not isinstance(value, list) or not value:
        raise InputError(f"{path}: key 'paths' must be a non-empty list of paths")
    raw = []
    for i, states in enumerate(value):
        if not isinstance(states, list) or not all(isinstance(s, str) for s in states):
            raise InputError(f"{path}: key 'paths[{i}]' must be a list of state strings")
        parsed = []
        for j, text in enumerate(states):
            try:
                parsed.append(read_state(text, file=f"{path}: key 'paths[{i}][{j}]'"))
            except SpecSyntaxError as err:
                raise InputError(str(err)) from None
        raw.append(parsed)
    result = check_paths(raw, domain)
    if result.errors:
        raise InputError(f"{path}: key 'paths': " + "; ".join(result.errors))
    record.paths = result.valid
    record.problems = list(result.repeats)


def _read_responses(
    record: LLMRecord, responses: list[str], domain: Domain | None, path: Path, key: str
) -> None:
    need = record.n if record.n is not None else (domain.n if domain else None)
    for k, text in enumerate(responses, 1):
        result = judge_answer(text, domain, known=record.paths)
        record.problems += [f"{key}[{k - 1}]: {p}" for p in result.problems]
        record.paths += result.valid
        if need is not None and len(record.paths) >= need:
            record.paths = record.paths[:need]
            break
    if not record.paths:
        raise InputError(
            f"{path}: key {key!r}: no valid path in {len(responses)} answer(s): "
            + "; ".join(record.problems)
        )


__all__ = ["FORMAT", "KEYS", "LLMRecord", "load_llm_json"]
