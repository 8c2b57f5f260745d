"""Sweep files: the TOML description of an experiment, and the jobs it expands to.

A sweep file lists settings (an environment with its keywords, the oracle spec and the
LLM answers of one question of the paper), the approaches, the seeds and the budget,
and settings of the training runs, for every job or per approach::

    description = "Q1: doorkey, LgTS against AgTS"
    budget = 1_000_000
    seeds = [0, 1, 2]
    approaches = ["lgts", "agts"]

    [train]                      # RunConfig settings of every job
    eval_episodes = 100
    ppo_kwargs = { n_epochs = 4 }

    [overrides.agts]             # settings of one approach's jobs (budget included)
    budget = 2_000_000

    [axis]                       # optional: the settings are points of a sweep
    name = "grid size"           # lgts report plots interactions against their values

    [[settings]]
    name = "doorkey"
    env = "LgTS-DoorKey-v0"
    env_kwargs = { size = 10 }
    oracle = "../specs/doorkey/oracle.ltlf"
    llm = ["../specs/doorkey/llm.json"]
    domain = "doorkey"           # optional, as lgts train --domain
    axis = 10                    # this setting's value on the axis

Paths are relative to the sweep file. One job is one (setting, graph, approach, seed):
an approach that reads LLM graphs (:data:`lgts.rl.names.LLM_GRAPH_APPROACHES`) gets one
job per ``llm`` file, any other one job on the ``oracle`` graph. A job is a JSON-able dict (it
travels to pool and Ray workers): its id, where its run directory goes under the sweep's
output folder, its :class:`~lgts.rl.rundir.RunConfig` and its graph.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from lgts.errors import InputError, UnknownNameError
from lgts.validate import MAX_SEED, check_int

#: Top-level keys of a sweep file.
TOP_KEYS = ("description", "budget", "seeds", "approaches", "train", "overrides", "axis",
            "settings")
#: Keys of a ``[[settings]]`` entry.
SETTING_KEYS = ("name", "env", "env_kwargs", "domain", "oracle", "llm", "axis")
#: RunConfig fields a setting, a graph or the job itself fixes (not settable in ``[train]``).
FIXED_FIELDS = ("env", "graph", "approach", "env_kwargs", "domain", "seed", "budget")
#: The most seeds ``--seeds`` may list (a range expands to all of its seeds).
MAX_SEEDS = 10_000
#: RunConfig fields that are dicts: an approach's overrides are merged into ``[train]``'s.
MERGED_FIELDS = ("ppo_kwargs", "teacher_config")


@dataclass(frozen=True)
class GraphSource:
    """One graph of a setting.

    Attributes:
        name: the graph's short name in job ids (the llm file's stem, or ``oracle``).
        kind: ``"llm"`` or ``"oracle"``.
        path: the file, as resolved against the sweep file's folder.
    """

    name: str
    kind: str
    path: str


@dataclass(frozen=True)
class Setting:
    """One ``[[settings]]`` entry: an environment and its graphs.

    Attributes:
        name: the setting's name (a folder of the output).
        env: the Gymnasium id.
        env_kwargs: the environment's keywords.
        domain: the domain used to read the graphs, if given.
        oracle: the oracle spec, if any.
        llm: the LLM answers.
        axis: this setting's value on the sweep's axis, if any.
    """

    name: str
    env: str
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    domain: str | None = None
    oracle: GraphSource | None = None
    llm: tuple[GraphSource, ...] = ()
    axis: float | int | None = None

    def to_json(self) -> dict[str, Any]:
        """The setting as JSON (as ``sweep.json`` records it)."""
        return {"name": self.name, "env": self.env, "env_kwargs": dict(self.env_kwargs),
                "domain": self.domain, "axis": self.axis,
                "oracle": None if self.oracle is None else self.oracle.path,
                "llm": [g.path for g in self.llm]}


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file.

    Attributes:
        file: the sweep file.
        description: its description.
        budget: the default budget of every job (None: RunConfig's default).
        seeds: the seeds.
        approaches: the approaches, in the file's order.
        train: RunConfig settings of every job.
        overrides: approach -> RunConfig settings of its jobs (``budget`` included).
        settings: the settings.
        axis: the name of the axis the settings lie on, if any.
    """

    file: str
    description: str
    budget: int | None
    seeds: tuple[int, ...]
    approaches: tuple[str, ...]
    train: Mapping[str, Any]
    overrides: Mapping[str, Mapping[str, Any]]
    settings: tuple[Setting, ...]
    axis: str | None = None

    def jobs(self) -> list[dict[str, Any]]:
        """Every job, settings first, then approaches, graphs and seeds in file order.

        Raises:
            InputError: a graph does not load, or a setting lacks the graph an approach
                reads.
        """
        from lgts.loading import load_graph
        from lgts.rl.names import LLM_GRAPH_APPROACHES
        from lgts.rl.rundir import RunConfig

        loaded: dict[str, dict[str, Any]] = {}
        out = []
        for setting in self.settings:
            for approach in self.approaches:
                kind = "llm" if approach in LLM_GRAPH_APPROACHES else "oracle"
                sources = list(setting.llm) if kind == "llm" else \
                    [setting.oracle] if setting.oracle is not None else []
                if not sources:
                    key = "llm" if kind == "llm" else "oracle"
                    raise InputError(f"{self.file}: setting {setting.name!r} has no {key!r} "
                                     f"graph, which approach {approach!r} reads")
                for source in sources:
                    if source.path not in loaded:
                        try:
                            graph = load_graph(source.path, setting.domain).graph
                        except InputError as err:  # say which setting of which file
                            raise InputError(f"{self.file}: setting {setting.name!r}: {err}"
                                             ) from None
                        loaded[source.path] = graph.to_json()
                    for seed in self.seeds:
                        values = self.run_settings(approach)
                        config = RunConfig(env=setting.env, graph=source.path,
                                           approach=approach, env_kwargs=dict(setting.env_kwargs),
                                           domain=setting.domain, seed=seed, **values)
                        name = f"{approach}-{source.name}-seed{seed}"
                        out.append({
                            "id": f"{setting.name}/{name}",
                            "dir": f"{setting.name}/{name}",
                            "setting": setting.name, "approach": approach,
                            "graph_name": source.name, "graph_kind": source.kind,
                            "seed": seed, "config": config.to_dict(),
                            "graph": loaded[source.path],
                        })
        return out

    def run_settings(self, approach: str) -> dict[str, Any]:
        """The RunConfig settings of ``approach``'s jobs: ``[train]`` with its overrides."""
        values: dict[str, Any] = {key: (dict(v) if key in MERGED_FIELDS else v)
                                  for key, v in self.train.items()}
        if self.budget is not None:
            values["budget"] = self.budget
        for key, value in self.overrides.get(approach, {}).items():
            if key in MERGED_FIELDS:
                values[key] = {**values.get(key, {}), **value}
            else:
                values[key] = value
        return values

    def oracle_graphs(self) -> dict[str, dict[str, Any] | None]:
        """Setting name -> the oracle graph's JSON (None when the setting has none).

        Raises:
            InputError: an oracle spec does not load (names the setting).
        """
        from lgts.loading import load_graph

        out: dict[str, dict[str, Any] | None] = {}
        for setting in self.settings:
            if setting.oracle is None:
                out[setting.name] = None
                continue
            try:
                out[setting.name] = load_graph(setting.oracle.path,
                                               setting.domain).graph.to_json()
            except InputError as err:  # say which setting of which file
                raise InputError(f"{self.file}: setting {setting.name!r}: {err}") from None
        return out


def load_sweep(
    path: str | os.PathLike[str],
    *,
    budget: int | None = None,
    seeds: Sequence[int] | None = None,
    approaches: Sequence[str] | None = None,
    settings: Sequence[str] | None = None,
) -> Sweep:
    """Read a sweep file; ``budget``, ``seeds`` and ``approaches`` override the file's.

    ``budget`` replaces every budget of the file, the overrides' included. ``settings``
    keeps only the named settings, in the file's order.

    Raises:
        InputError: a syntax error (with TOML's line and column), an unknown key,
            approach or setting (with the nearest valid one), or a value of the wrong kind.
    """
    from lgts.io import read_toml
    from lgts.rl.names import APPROACHES
    from lgts.rl.rundir import RunConfig

    file = str(path)
    data = read_toml(path)
    base = Path(path).parent
    _known(data, TOP_KEYS, "key", file)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise InputError(f"{file}: description must be a string, got {description!r}")
    names = [f.name for f in fields(RunConfig)]
    settable = [n for n in names if n not in FIXED_FIELDS]
    train = _table(data.get("train", {}), "[train]", file)
    _known(train, settable, "run setting", f"{file}: [train]")
    for key in MERGED_FIELDS:
        if key in train:
            _table(train[key], f"[train] {key}", file)
    overrides = _overrides(data, settable, APPROACHES, file)
    listed = data.get("approaches")
    for approach in overrides:  # an override the file's jobs never read is a slip
        if isinstance(listed, list) and approach not in listed:
            raise InputError(f"{file}: [overrides.{approach}]: approach {approach!r} is not "
                             f"in the file's approaches ({', '.join(map(str, listed))})")
    if budget is not None:
        _check_int("--budget", budget, 0, file)
        for table in overrides.values():
            table.pop("budget", None)
    else:
        budget = data.get("budget")
        if budget is not None:
            _check_int("budget", budget, 0, file)
    seed_list = _seeds(list(seeds) if seeds is not None else data.get("seeds", [0]), file)
    approach_list = _approaches(
        list(approaches) if approaches is not None else data.get("approaches"), APPROACHES, file
    )
    axis = _table(data.get("axis", {}), "[axis]", file)
    _known(axis, ("name",), "key", f"{file}: [axis]")
    axis_name = axis.get("name")
    if axis_name is not None and not isinstance(axis_name, str):
        raise InputError(f"{file}: [axis] name must be a string, got {axis_name!r}")
    setting_list = _settings(data.get("settings"), base, file)
    if settings is not None:
        setting_list = _chosen(setting_list, settings, file)
    sweep = Sweep(file=file, description=description, budget=budget, seeds=tuple(seed_list),
                  approaches=tuple(approach_list), train=dict(train), overrides=overrides,
                  settings=tuple(setting_list), axis=axis_name)
    for approach in sweep.approaches:  # every job's settings are valid RunConfig values
        try:
            RunConfig(env="-", graph="-", **sweep.run_settings(approach))
        except (InputError, TypeError) as err:
            raise InputError(f"{file}: the settings of approach {approach!r}: {err}") from None
    return sweep


def _overrides(data: Mapping[str, Any], settable: Sequence[str], approaches: Sequence[str],
               file: str) -> dict[str, dict[str, Any]]:
    """The ``[overrides.APPROACH]`` tables, checked."""
    overrides = {}
    for approach, table in _table(data.get("overrides", {}), "[overrides]", file).items():
        if approach not in approaches:
            raise UnknownNameError("approach", approach, approaches, f"{file}: [overrides]")
        table = _table(table, f"[overrides.{approach}]", file)
        _known(table, [*settable, "budget"], "run setting", f"{file}: [overrides.{approach}]")
        for key in MERGED_FIELDS:
            if key in table:
                _table(table[key], f"[overrides.{approach}] {key}", file)
        overrides[approach] = dict(table)
    return overrides


def _seeds(seed_list: Any, file: str) -> list[int]:
    """The seeds, checked: a non-empty list of distinct integers >= 0."""
    if not isinstance(seed_list, list) or not seed_list:
        raise InputError(f"{file}: seeds must be a non-empty list of integers, got {seed_list!r}")
    for seed in seed_list:
        _check_int("seed", seed, 0, file, high=MAX_SEED)
    if len(set(seed_list)) != len(seed_list):
        raise InputError(f"{file}: seeds repeat: {seed_list!r}")
    return seed_list


def _approaches(approach_list: Any, approaches: Sequence[str], file: str) -> list[str]:
    """The approaches, checked: a non-empty list of distinct known names."""
    if not isinstance(approach_list, list) or not approach_list:
        raise InputError(f"{file}: approaches must be a non-empty list of names "
                         f"({', '.join(approaches)}), got {approach_list!r}")
    for approach in approach_list:
        if not isinstance(approach, str) or approach not in approaches:
            raise UnknownNameError("approach", str(approach), approaches, file)
    if len(set(approach_list)) != len(approach_list):
        raise InputError(f"{file}: approaches repeat: {approach_list!r}")
    return approach_list


def _settings(raw_settings: Any, base: Path, file: str) -> list[Setting]:
    """The ``[[settings]]``, checked: at least one, with distinct names."""
    if not isinstance(raw_settings, list) or not raw_settings:
        raise InputError(f"{file}: no [[settings]]: a sweep needs at least one setting")
    settings = [_setting(item, i, base, file) for i, item in enumerate(raw_settings, 1)]
    seen: set[str] = set()
    for setting in settings:
        if setting.name in seen:
            raise InputError(f"{file}: two settings are named {setting.name!r}")
        seen.add(setting.name)
    return settings


def _chosen(settings: list[Setting], names: Sequence[str], file: str) -> list[Setting]:
    """The settings named in ``names`` (``--settings``), in the file's order."""
    known = [setting.name for setting in settings]
    for name in names:
        if name not in known:
            raise UnknownNameError("setting", name, known, f"{file}: --settings")
    if len(set(names)) != len(names):
        raise InputError(f"--settings: settings repeat: {', '.join(names)}")
    return [setting for setting in settings if setting.name in names]


def parse_list(text: str, flag: str) -> list[str]:
    """The items of a comma-separated list (``--approaches lgts,agts``).

    Examples:
        >>> parse_list("lgts, agts", "--approaches")
        ['lgts', 'agts']
    """
    items = [item.strip() for item in text.split(",")]
    if not all(items):
        raise InputError(f"{flag}: expected a comma-separated list, got {text!r}")
    return items


def parse_seeds(text: str) -> list[int]:
    """Seeds from ``0,1,2``, ``0-4`` or a mix (``0-2,7``).

    Examples:
        >>> parse_seeds("0-2,7")
        [0, 1, 2, 7]
    """
    seeds: list[int] = []
    for item in parse_list(text, "--seeds"):
        match = re.fullmatch(r"(\d+)(?:-(\d+))?", item)
        if match is None:
            raise InputError(f"--seeds: expected integers or ranges like 0-4, got {item!r}")
        low = int(match.group(1))
        high = int(match.group(2)) if match.group(2) else low
        if high < low:
            raise InputError(f"--seeds: empty range {item!r}")
        if high > MAX_SEED:
            raise InputError(f"--seeds: seeds are at most {MAX_SEED}, got {item!r}")
        if len(seeds) + high - low + 1 > MAX_SEEDS:
            raise InputError(f"--seeds: more than {MAX_SEEDS:,} seeds ({text!r})")
        seeds.extend(range(low, high + 1))
    return seeds


def _setting(item: Any, index: int, base: Path, file: str) -> Setting:
    where = f"{file}: settings[{index}]"
    item = _table(item, f"settings[{index}]", file)
    _known(item, SETTING_KEYS, "setting key", where)
    for key in ("name", "env"):
        if not isinstance(item.get(key), str) or not item[key]:
            raise InputError(f"{where}: {key!r} (a non-empty string) is required")
    name = item["name"]
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name) or name in (".", ".."):
        raise InputError(f"{where}: name {name!r} must use only letters, digits, '_', '.' "
                         "and '-', and not be '.' or '..' (it names a folder in the output)")
    where = f"{file}: setting {name!r}"
    env_kwargs = _table(item.get("env_kwargs", {}), f"setting {name!r} env_kwargs", file)
    domain = item.get("domain")
    if domain is not None and not isinstance(domain, str):
        raise InputError(f"{where}: domain must be a string, got {domain!r}")
    if domain is not None and ("/" in domain or domain.endswith(".toml")):
        domain = os.path.normpath(base / domain)
    oracle = None
    if item.get("oracle") is not None:
        if not isinstance(item["oracle"], str):
            raise InputError(f"{where}: oracle must be a path, got {item['oracle']!r}")
        oracle = GraphSource("oracle", "oracle", _resolve(base, item["oracle"], where, "oracle"))
    llm_items = item.get("llm", [])
    if isinstance(llm_items, str):
        llm_items = [llm_items]
    if not isinstance(llm_items, list) or not all(isinstance(p, str) for p in llm_items):
        raise InputError(f"{where}: llm must be a path or a list of paths, got {llm_items!r}")
    paths = [_resolve(base, p, where, "llm") for p in llm_items]
    for i, path in enumerate(paths):
        if path in paths[:i]:
            raise InputError(f"{where}: llm lists {llm_items[i]} twice (as {path})")
    llm = tuple(GraphSource(n, "llm", p) for n, p in zip(_graph_names(paths), paths))
    axis = item.get("axis")
    if axis is not None and (isinstance(axis, bool) or not isinstance(axis, (int, float))
                             or (isinstance(axis, float) and not math.isfinite(axis))):
        raise InputError(f"{where}: axis must be a finite number, got {axis!r}")
    return Setting(name=name, env=item["env"], env_kwargs=env_kwargs, domain=domain,
                   oracle=oracle, llm=llm, axis=axis)


def _graph_names(paths: Sequence[str]) -> list[str]:
    """Short names of llm files: their stems, with the folder's name when stems repeat."""
    stems = [_slug(Path(p).stem) for p in paths]
    if len(set(stems)) < len(stems):
        stems = [_slug(f"{Path(p).parent.name}-{Path(p).stem}") for p in paths]
    if len(set(stems)) < len(stems):
        stems = [f"{s}{i}" for i, s in enumerate(stems, 1)]
    return [s if s != "oracle" else "oracle-llm" for s in stems]


def _resolve(base: Path, path: str, where: str, key: str) -> str:
    """``path`` against the sweep file's folder; ``key``: ``oracle`` (a spec) or ``llm``.

    The kind is the file's suffix, as :func:`lgts.loading.load_graph` reads it: a
    ``*.json`` file is an LLM answer, any other an LTLf spec.
    """
    full = Path(os.path.normpath(base / path))
    if full.is_dir():
        raise InputError(f"{where}: {key} {path}: a folder, not a file")
    if not full.is_file():
        raise InputError(f"{where}: {path}: no such file (paths are relative to the sweep "
                         f"file's folder, {base})")
    is_llm = full.suffix.lower() == ".json"
    if key == "llm" and not is_llm:
        raise InputError(f"{where}: llm {path}: an LTLf spec, not an LLM answer (an "
                         "llm.json); a spec is the setting's oracle")
    if key == "oracle" and is_llm:
        raise InputError(f"{where}: oracle {path}: an LLM answer (a .json file), not an "
                         "LTLf spec; LLM answers go in llm")
    return str(full)


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "graph"


def _table(value: Any, what: str, file: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise InputError(f"{file}: {what} must be a table, got {value!r}")
    return value


def _known(table: Mapping[str, Any], valid: Iterable[str], kind: str, where: str) -> None:
    valid = list(valid)
    for key in table:
        if key not in valid:
            raise UnknownNameError(kind, key, valid, where)


def _check_int(name: str, value: Any, low: int, file: str, high: int | None = None) -> None:
    check_int(f"{file}: {name}", value, low=low, high=high)
