"""Domains: the symbolic information Σ of a task, read from ``specs/<name>/domain.toml``.

A domain names the entities and predicates the LLM may speak of, the start state, the
goal, the avoid condition (the lava), the number n of paths to ask for, optional
synonyms (the names shown to the LLM instead of the canonical ones, for the paper's
modified-prompt experiment) and optional predicate types (which entities a predicate
takes, the paper's Discussion). The canonical names are the ones the environments'
labellers report and the ``oracle.ltlf`` files use.

A ``domain.toml``::

    name = "doorkey"
    sentence = "Pick up a key, unlock the door and reach the green goal."
    entities = ["Key_1", "Key_2", "Door", "OutsideRoom", "Green_Goal", "Lava"]
    predicates = ["Holding", "At", "Unlocked"]
    start = "At(OutsideRoom)"
    goal = "At(Green_Goal)"
    avoid = "At(Lava)"
    n = 4

    [synonyms]            # shown to the LLM = canonical word
    Code = "Key"          # Key_1 is shown as Code_1

    [entity_types]        # optional type name = entities
    key = ["Key_1", "Key_2"]

    [types]               # optional predicate = entities or entity types it takes
    Holding = ["key"]

Synonyms act on the ``_``-separated words of entity and predicate names: with
``Code = "Key"`` the entity ``Key_1`` is shown as ``Code_1``, and ``Code_1`` in an
answer is read back as ``Key_1``.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lgts.errors import InputError, SpecSyntaxError, UnknownNameError
from lgts.io import read_text, read_toml
from lgts.logic import formula as F
from lgts.logic.printer import to_string
from lgts.validate import check_int

#: The keys a ``domain.toml`` may have; the first group is required.
REQUIRED_KEYS = ("sentence", "entities", "predicates", "start", "goal", "n")
OPTIONAL_KEYS = ("name", "avoid", "synonyms", "entity_types", "types")

#: Words a name may not be: the formula keywords and the answer grammar's words.
RESERVED = F.KEYWORDS | {"and", "not", "AND", "NOT"}

#: The most paths a domain's ``n`` (or ``-n``) may ask for: the prompt lists one line
#: per path, and more than this many distinct paths is no sub-goal graph to train on.
MAX_PATHS = 1000
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_WORD = re.compile(r"[A-Za-z0-9]+\Z")


@dataclass(frozen=True)
class Domain:
    """The symbolic information Σ of one task.

    Attributes:
        name: the domain's name (its folder name unless ``name`` says otherwise).
        sentence: the goal sentence shown to the LLM, as written.
        entities: the canonical entity names, in file order.
        predicates: the canonical predicate names (all unary), in file order.
        start: the start state, a conjunction of atoms.
        goal: the goal, a conjunction of atoms.
        avoid: the global avoid condition, a propositional formula (``false`` if none).
        n: the number of distinct paths to ask for.
        synonyms: shown word -> canonical word (``{"Code": "Key"}``).
        entity_types: type name -> entities.
        types: predicate -> the entities it takes (entity types expanded); a predicate
            not listed takes every entity.
        type_entries: predicate -> the entries as written (entity or type names).
        folder: the folder holding ``domain.toml``, or None for a domain built in code.
    """

    name: str
    sentence: str
    entities: tuple[str, ...]
    predicates: tuple[str, ...]
    start: F.Formula
    goal: F.Formula
    avoid: F.Formula = F.FALSE
    n: int = 1
    synonyms: Mapping[str, str] = field(default_factory=dict)
    entity_types: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    types: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    type_entries: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    folder: Path | None = None

    # -- vocabulary ---------------------------------------------------------------
    def atoms(self) -> tuple[F.Atom, ...]:
        """The ground atoms the domain can speak of: predicate x entity, filtered by types.

        Examples:
            >>> d = load_domain("doorkey")
            >>> [a.name for a in d.atoms()][:3]
            ['Holding(Key_1)', 'Holding(Key_2)', 'Holding(Door)']
        """
        return tuple(
            F.Atom(F.ground_name(pred, [ent]))
            for pred in self.predicates
            for ent in self.types.get(pred, self.entities)
        )

    def atom_names(self) -> frozenset[str]:
        """The names of :meth:`atoms`."""
        return frozenset(atom.name for atom in self.atoms())

    def takes(self, predicate: str) -> tuple[str, ...]:
        """The entities ``predicate`` takes."""
        return tuple(self.types.get(predicate, self.entities))

    @property
    def oracle_path(self) -> Path | None:
        """The domain's ``oracle.ltlf``, or None when it has none."""
        if self.folder is None:
            return None
        path = self.folder / "oracle.ltlf"
        return path if path.is_file() else None

    # -- synonyms -----------------------------------------------------------------
    def shown(self, name: str) -> str:
        """The name shown to the LLM for a canonical entity or predicate name.

        Examples:
            >>> load_domain("doorkey_synonyms").shown("Key_1")
            'Code_1'
        """
        if not self.synonyms:
            return name
        back = {canonical: shown for shown, canonical in self.synonyms.items()}
        return "_".join(back.get(word, word) for word in name.split("_"))

    def canonical(self, name: str) -> str:
        """The canonical name of an entity or predicate name as the LLM wrote it.

        Examples:
            >>> load_domain("doorkey_synonyms").canonical("Gate")
            'Door'
        """
        if not self.synonyms:
            return name
        return "_".join(self.synonyms.get(word, word) for word in name.split("_"))

    def show_atom(self, atom: F.Atom) -> F.Atom:
        """The atom with shown names (identity when the domain has no synonyms)."""
        pred = atom.predicate
        if pred is None or not self.synonyms:
            return atom
        return F.Atom(F.ground_name(self.shown(pred), [self.shown(a) for a in atom.arguments]))

    def show(self, formula: F.Formula) -> str:
        """The text of ``formula`` with the names shown to the LLM.

        Examples:
            >>> d = load_domain("doorkey_synonyms")
            >>> d.show(d.goal), d.show(F.Atom("Unlocked(Door)"))
            ('At(Green_Goal)', 'Unlocked(Gate)')
        """
        return to_string(rename_atoms(formula, self.show_atom))


def rename_atoms(formula: F.Formula, rename) -> F.Formula:
    """Rebuild ``formula`` with every atom replaced by ``rename(atom)``."""
    if isinstance(formula, F.Atom):
        return rename(formula)
    if isinstance(formula, F.UNARY):
        return type(formula)(rename_atoms(formula.arg, rename))
    if isinstance(formula, F.BINARY):
        left = rename_atoms(formula.left, rename)
        return type(formula)(left, rename_atoms(formula.right, rename))
    return formula


# -- loading ----------------------------------------------------------------------
def list_domains() -> list[str]:
    """The names of the shipped domains (folders of ``specs/`` with a ``domain.toml``).

    Examples:
        >>> "doorkey" in list_domains()
        True
    """
    from lgts.resources import specs_dir

    root = specs_dir()
    return sorted(p.name for p in root.iterdir() if (p / "domain.toml").is_file())


def resolve_domain_file(name_or_path: str | os.PathLike[str]) -> Path:
    """Return the ``domain.toml`` a shipped name, a folder or a file path designates.

    Raises:
        UnknownNameError: a bare name that is no shipped domain (with did-you-mean).
        InputError: a path that holds no ``domain.toml``.
    """
    from lgts.resources import specs_dir

    text = os.fspath(name_or_path)
    path = Path(text)
    if path.is_file():
        return path
    if path.is_dir():
        if (path / "domain.toml").is_file():
            return path / "domain.toml"
        raise InputError(f"{path}: no domain.toml in this folder")
    if _IDENT.match(text):
        candidate = specs_dir() / text / "domain.toml"
        if candidate.is_file():
            return candidate
        raise UnknownNameError("domain", text, list_domains())
    raise InputError(f"{text}: no such domain file or folder")


def load_domain(name_or_path: str | os.PathLike[str] | Domain) -> Domain:
    """Load a domain by shipped name (``"doorkey"``), folder, or ``domain.toml`` path.

    Raises:
        UnknownNameError: an unknown domain name, or an unknown name inside the file.
        InputError: the file is malformed; the message names the file, line and key.

    Examples:
        >>> d = load_domain("doorkey")
        >>> d.name, d.n, str(d.start), str(d.avoid)
        ('doorkey', 4, 'At(OutsideRoom)', 'At(Lava)')
    """
    if isinstance(name_or_path, Domain):
        return name_or_path
    path = resolve_domain_file(name_or_path)
    data = read_toml(path)
    return _DomainReader(path, read_text(path), data).build()


class _DomainReader:
    """Validate the table of one ``domain.toml`` and build the :class:`Domain`."""

    def __init__(self, path: Path, text: str, data: dict[str, Any]) -> None:
        self.path = path
        self.lines = text.splitlines()
        self.data = data

    # Errors name the file, the line of the key (found in the text) and the key.
    def loc(self, key: str, table: str | None = None) -> str:
        line = self._line_of(key, table)
        return f"{self.path}:{line}" if line else str(self.path)

    def where(self, key: str, table: str | None = None) -> str:
        shown = f"{table}.{key}" if table else key
        return f"{self.loc(key, table)}: key {shown!r}"

    def _line_of(self, key: str, table: str | None) -> int | None:
        current: str | None = None
        pattern = re.compile(rf"\s*(?:{re.escape(key)}|\"{re.escape(key)}\")\s*=")
        for number, line in enumerate(self.lines, 1):
            header = re.match(r"\s*\[\s*([^\]\s]+)\s*\]", line)
            if header:
                current = header.group(1)
                continue
            if current == table and pattern.match(line):
                return number
        return None

    def fail(self, key: str, message: str, table: str | None = None) -> InputError:
        return InputError(f"{self.where(key, table)}: {message}")

    def build(self) -> Domain:
        data = self.data
        known = REQUIRED_KEYS + OPTIONAL_KEYS
        for key in data:
            if key not in known:
                raise UnknownNameError("key", key, known, where=self.loc(key))
        for key in REQUIRED_KEYS:
            if key not in data:
                raise InputError(f"{self.path}: missing key {key!r}")
        name = data.get("name", self.path.parent.name)
        if not isinstance(name, str) or not _IDENT.match(name):
            raise self.fail("name", f"must be an identifier, got {name!r}")
        sentence = self._string("sentence")
        entities = self._names("entities")
        predicates = self._names("predicates")
        clash = set(entities) & set(predicates)
        if clash:
            raise self.fail("predicates", f"{sorted(clash)[0]!r} is both an entity and a predicate")
        n = data["n"]
        try:
            check_int("", n, low=1, high=MAX_PATHS)
        except InputError as err:
            raise self.fail("n", str(err)) from None
        entity_types = self._entity_types(entities)
        types, entries = self._types(entities, predicates, entity_types)
        synonyms = self._synonyms(entities, predicates)
        draft = Domain(
            name=name, sentence=sentence, entities=entities, predicates=predicates,
            start=F.TRUE, goal=F.TRUE, n=n, synonyms=synonyms, entity_types=entity_types,
            types=types, type_entries=entries, folder=self.path.parent.resolve(),
        )
        valid = draft.atom_names()
        start = self._state("start", valid)
        goal = self._state("goal", valid)
        if goal == start:
            raise self.fail("goal", f"is the start {to_string(start)}: no path leads anywhere")
        avoid = self._formula("avoid", valid) if "avoid" in data else F.FALSE
        for key, state in (("start", start), ("goal", goal)):
            if avoid == state:
                raise self.fail("avoid", f"is the {key} {to_string(state)}: every path would "
                                "have to avoid it")
        return Domain(
            name=name, sentence=sentence, entities=entities, predicates=predicates,
            start=start, goal=goal, avoid=avoid, n=n, synonyms=synonyms,
            entity_types=entity_types, types=types, type_entries=entries,
            folder=draft.folder,
        )

    def _string(self, key: str) -> str:
        value = self.data[key]
        if not isinstance(value, str) or not value.strip():
            raise self.fail(key, f"must be a non-empty string, got {value!r}")
        return value.strip()

    def _names(self, key: str, value: Any = None, table: str | None = None) -> tuple[str, ...]:
        value = self.data[key] if value is None else value
        if not isinstance(value, list) or not value:
            raise self.fail(key, f"must be a non-empty list of names, got {value!r}", table)
        seen: list[str] = []
        for item in value:
            if not isinstance(item, str) or not _IDENT.match(item):
                raise self.fail(key, f"{item!r} is not a name (letters, digits, _)", table)
            if item in RESERVED:
                raise self.fail(key, f"{item!r} is a reserved word", table)
            if item in seen:
                raise self.fail(key, f"{item!r} is listed twice", table)
            seen.append(item)
        return tuple(seen)

    def _table(self, key: str) -> dict[str, Any]:
        value = self.data.get(key, {})
        if not isinstance(value, dict):
            raise self.fail(key, f"must be a table ([{key}]), got {value!r}")
        return value

    def _entity_types(self, entities: tuple[str, ...]) -> dict[str, tuple[str, ...]]:
        result: dict[str, tuple[str, ...]] = {}
        for type_name, members in self._table("entity_types").items():
            if not _IDENT.match(type_name) or type_name in entities:
                raise self.fail(type_name, "an entity type needs a name no entity has",
                                "entity_types")
            names = self._names(type_name, members, "entity_types")
            for member in names:
                if member not in entities:
                    raise UnknownNameError("entity", member, entities,
                                           where=self.where(type_name, "entity_types"))
            result[type_name] = names
        return result

    def _types(
        self,
        entities: tuple[str, ...],
        predicates: tuple[str, ...],
        entity_types: dict[str, tuple[str, ...]],
    ) -> tuple[dict[str, tuple[str, ...]], dict[str, tuple[str, ...]]]:
        types: dict[str, tuple[str, ...]] = {}
        entries: dict[str, tuple[str, ...]] = {}
        for pred, value in self._table("types").items():
            if pred not in predicates:
                raise UnknownNameError("predicate", pred, predicates,
                                       where=self.where(pred, "types"))
            names = self._names(pred, value, "types")
            expanded: list[str] = []
            for item in names:
                if item in entity_types:
                    members = entity_types[item]
                elif item in entities:
                    members = (item,)
                else:
                    raise UnknownNameError("entity or entity type", item,
                                           list(entities) + list(entity_types),
                                           where=self.where(pred, "types"))
                expanded.extend(m for m in members if m not in expanded)
            types[pred] = tuple(e for e in entities if e in expanded)
            entries[pred] = names
        return types, entries

    def _synonyms(
        self, entities: tuple[str, ...], predicates: tuple[str, ...]
    ) -> dict[str, str]:
        table = self._table("synonyms")
        words = {w for name in entities + predicates for w in name.split("_")}
        result: dict[str, str] = {}
        for shown, canonical in table.items():
            if not isinstance(canonical, str) or not _WORD.match(canonical):
                raise self.fail(shown, f"must be a word (letters and digits), got {canonical!r}",
                                "synonyms")
            if not _WORD.match(shown):
                raise self.fail(shown, "a shown name must be a word (letters and digits)",
                                "synonyms")
            if canonical not in words:
                raise UnknownNameError("word of an entity or predicate name", canonical,
                                       sorted(words), where=self.where(shown, "synonyms"))
            if shown in words:
                raise self.fail(shown, f"{shown!r} is already a word of a canonical name; "
                                "the shown name must differ from every canonical word",
                                "synonyms")
            if canonical in result.values():
                raise self.fail(shown, f"{canonical!r} has two shown names", "synonyms")
            result[shown] = canonical
        return result

    def _parse(self, key: str, valid: frozenset[str]) -> F.Formula:
        from lgts.logic import parse

        value = self.data[key]
        if not isinstance(value, str):
            raise self.fail(key, f"must be a formula string, got {value!r}")
        try:
            formula = parse(value, file=self.where(key))
        except SpecSyntaxError as err:
            raise InputError(str(err)) from None
        if not F.is_propositional(formula):
            raise self.fail(key, f"must be propositional, got {value!r}")
        for atom in sorted(F.atoms(formula)):
            if atom not in valid:
                raise UnknownNameError("atom", atom, valid, where=self.where(key))
        return formula

    def _formula(self, key: str, valid: frozenset[str]) -> F.Formula:
        return self._parse(key, valid)

    def _state(self, key: str, valid: frozenset[str]) -> F.Formula:
        formula = self._parse(key, valid)
        lits = F.literals(formula)
        if lits is None or lits[1] or not lits[0]:
            raise self.fail(key, "must be a conjunction of atoms, such as "
                            f"'At(Door) & Holding(Key_1)'; got {self.data[key]!r}")
        return formula


__all__ = ["Domain", "list_domains", "load_domain", "rename_atoms", "resolve_domain_file"]
