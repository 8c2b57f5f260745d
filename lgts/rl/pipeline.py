"""The main job (``lgts run DOMAIN``): from a domain to a trained, evaluated curriculum.

Six stages, each writing into one folder::

    job.json          the settings (JobConfig), written first
    llm.json          1. the LLM's paths: a replay of a recorded llm.json (the domain's
                         own by default) or a live OpenAI-compatible endpoint, recorded
    comparison.json   2. both graphs compared (the ``lgts compare --json`` document)
    graphs.png        3. the LLM graph and the oracle graph side by side, the edges only
                         one of them has drawn red and dashed
    run/              4. LgTS training on the LLM graph, a run directory of
                         :mod:`lgts.rl.run`, ending with the chained evaluation
    curves.png        5. the per-edge learning curves (:func:`lgts.rl.plot.plot_curves`)
    report.md         6. what was done, the comparison, the result, links to the rest

:meth:`MainJob.run` skips every stage whose file is already there, so a job killed at
any point continues with :meth:`MainJob.open` (``lgts run --resume DIR``): a live LLM
is never asked twice, and training continues from its last checkpoint. The API key of
a live endpoint is read from the environment and never written.

The default budget, :data:`DEFAULT_BUDGET`, is sized so that the job on ``doorkey``
ends in about ten minutes on 2 cores (the measured figure is in the README).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from lgts.errors import InputError, UnknownNameError
from lgts.graphs.subgoal import edge_name
from lgts.io import atomic_write, read_json, write_json
from lgts.names import LLM_BACKENDS, LlmBackend
from lgts.validate import check_float, check_int

__all__ = ["DEFAULT_BUDGET", "JobConfig", "MainJob", "env_for_domain"]

JOB_FORMAT = "lgts.job/1"
JOB_FILE = "job.json"
LLM_FILE = "llm.json"
COMPARISON_FILE = "comparison.json"
GRAPHS_FILE = "graphs.png"
RUN_DIR = "run"
CURVES_PNG = "curves.png"
REPORT_FILE = "report.md"

#: Interactions of the main job's training: LgTS on LgTS-DoorKey-v0 (size 10) reached
#: the goal in 273k-350k interactions on seeds 0-2 (bench/README.md), so 500k leaves room
#: for a slower seed and stops a run that is not learning within about ten minutes.
DEFAULT_BUDGET = 500_000

#: The LLM backends of the main job.


def env_for_domain(domain: str) -> str:
    """The registered environment id of a domain name (``doorkey`` -> ``LgTS-DoorKey-v0``).

    Raises:
        InputError: no environment is registered for the domain.

    Examples:
        >>> env_for_domain("doorkey")
        'LgTS-DoorKey-v0'
    """
    from lgts.envs import DOMAINS

    by_domain = {name: env_id for env_id, (_, name) in DOMAINS.items()}
    if domain not in by_domain:
        known = ", ".join(f"{env_id} ({name})" for name, env_id in by_domain.items())
        raise InputError(f"no environment is registered for domain {domain!r}; pass --env "
                         f"ENV_ID (registered: {known})")
    return by_domain[domain]


@dataclass(frozen=True)
class JobConfig:
    """The settings of a main job (stored in ``job.json``; JSON-able values only).

    Attributes:
        domain: a shipped domain name, or the path of a ``domain.toml`` or its folder.
        env: the Gymnasium id (default: the domain's registered environment).
        env_kwargs: keywords of the environment (``{"size": 7}``).
        llm: ``replay`` (recorded answers) or ``openai`` (a live endpoint).
        replay: the llm.json to replay (default: the domain's own ``llm.json``).
        base_url: the API root of the OpenAI-compatible server.
        model: the model name (required for ``openai``).
        api_key_env: the environment variable holding the API key (its name only).
        temperature: the first LLM attempt's temperature.
        max_attempts: the most LLM answers to ask for.
        budget: the training budget in interactions.
        seed: the training seed (and the first LLM attempt's).
        ppo_kwargs: PPO overrides.
        eval_episodes: episodes of the chained evaluation.
        threads: torch threads (None: the training default).
        ged_timeout: time limit of the edit distance (None: none).
    """

    domain: str
    env: str = ""
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    llm: LlmBackend = "replay"
    replay: str | None = None
    base_url: str | None = None
    model: str | None = None
    api_key_env: str | None = None
    temperature: float = 0.7
    max_attempts: int = 5
    budget: int = DEFAULT_BUDGET
    seed: int = 0
    ppo_kwargs: Mapping[str, Any] = field(default_factory=dict)
    eval_episodes: int = 100
    threads: int | None = None
    ged_timeout: float | None = None

    def __post_init__(self) -> None:
        if self.llm not in LLM_BACKENDS:
            raise UnknownNameError("LLM backend", self.llm, LLM_BACKENDS)
        if self.llm == "openai" and not self.model:
            raise InputError("--llm openai needs --model NAME")
        if self.llm == "replay" and (self.model or self.base_url):
            raise InputError("--model and --base-url are for --llm openai only")
        if self.llm == "openai" and self.replay:
            raise InputError("--replay is for --llm replay only")
        for name, low in (("budget", 1), ("seed", 0), ("eval_episodes", 0),
                          ("max_attempts", 1)):
            check_int(name, getattr(self, name), low=low)
        # the training run's own checks, made now: not after the LLM step and the pictures
        from lgts.rl.validate import RUN_CHECKS, check_env_kwargs, check_ppo_kwargs

        for name in ("seed", "eval_episodes", "threads"):
            RUN_CHECKS[name](name, getattr(self, name))
        check_env_kwargs(self.env_kwargs)
        check_ppo_kwargs(self.ppo_kwargs)
        if self.ged_timeout is not None:
            check_float("ged_timeout", self.ged_timeout, low=0, low_open=True)

    def to_dict(self) -> dict[str, Any]:
        """The settings as a JSON-able dict."""
        data = asdict(self)
        for key in ("env_kwargs", "ppo_kwargs"):
            data[key] = dict(data[key])
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> JobConfig:
        """Rebuild the settings; an unknown key is an error."""
        names = [f.name for f in fields(cls)]
        for key in data:
            if key not in names:
                raise UnknownNameError("job setting", key, names)
        return cls(**data)


class MainJob:
    """A main job kept in a folder (see the module docstring).

    Build one with :meth:`create` or :meth:`open`, then call :meth:`run`.

    Args:
        directory: the job's folder.
        config: the settings.
        say: where progress lines go (default: standard error).
    """

    def __init__(self, directory: str | os.PathLike[str], config: JobConfig,
                 say: Callable[[str], None] | None = None) -> None:
        from lgts.domain import load_domain

        self.directory = Path(directory)
        self.config = config
        self.domain = load_domain(config.domain)
        self.say = say or (lambda line: print(line, file=sys.stderr, flush=True))
        self.comparison: dict[str, Any] | None = None
        self.result: dict[str, Any] | None = None
        self._compared: Any = None

    @classmethod
    def create(cls, directory: str | os.PathLike[str], config: JobConfig,
               say: Callable[[str], None] | None = None) -> MainJob:
        """Start a new job in ``directory`` (empty or absent); fills in the env and paths.

        Raises:
            InputError: the folder is not empty, or a setting is bad.
        """
        from dataclasses import replace

        directory = Path(directory)
        if directory.exists() and not directory.is_dir():
            raise InputError(f"{directory}: not a folder; choose another folder for the job")
        if directory.exists() and any(directory.iterdir()):
            raise InputError(f"{directory}: the folder is not empty; continue the job in it "
                             "with --resume, or choose another folder")
        job = cls(directory, config, say)
        env = config.env or env_for_domain(job.domain.name)
        import lgts.envs
        from lgts.rl.validate import check_env, make_checked_env

        check_env(env, config.env_kwargs)  # an id training refuses, a keyword out of bounds
        make_checked_env(lambda: lgts.envs.make(env, **dict(config.env_kwargs)),
                         env, config.env_kwargs).close()  # a size below the minimum
        domain = config.domain
        if Path(domain).exists():  # a path: keep it valid from any working directory
            domain = str(Path(domain).resolve())
        replay = config.replay
        if config.llm == "replay":
            replay = replay or _domain_llm_json(job.domain)
            if not Path(replay).is_file():
                raise FileNotFoundError(2, "no such file", str(replay))
            replay = str(Path(replay).resolve())
        base_url = config.base_url
        if config.llm == "openai" and not base_url:
            from lgts.llm.openai_compat import DEFAULT_BASE_URL

            base_url = DEFAULT_BASE_URL
        job.config = replace(config, env=env, domain=domain, replay=replay, base_url=base_url)
        directory.mkdir(parents=True, exist_ok=True)
        write_json(directory / JOB_FILE, {"format": JOB_FORMAT, "config": job.config.to_dict()})
        return job

    @classmethod
    def open(cls, directory: str | os.PathLike[str],
             say: Callable[[str], None] | None = None) -> MainJob:
        """Open the job in ``directory`` to continue it.

        Raises:
            InputError: ``directory`` holds no job (no ``job.json``).
        """
        directory = Path(directory)
        path = directory / JOB_FILE
        if not path.is_file():
            raise InputError(f"{directory}: not a job folder (no {JOB_FILE})")
        data = read_json(path)
        if data.get("format") != JOB_FORMAT:
            raise InputError(f"{path}: not a job file (format {data.get('format')!r})")
        return cls(directory, JobConfig.from_dict(data["config"]), say)

    # -- the stages ----------------------------------------------------------------------
    def run(self, *, bar: bool = False) -> dict[str, Any]:
        """Run every stage not done yet; return the training result (``result.json``).

        Args:
            bar: draw the training progress bar (for a terminal); otherwise training
                reports each learned or discarded edge and every 50 teacher steps as
                lines.
        """
        self.propose()
        self.compare()
        self.draw_graphs()
        self.train(bar=bar)
        self.plot()
        self.write_report()
        return self.result or {}

    def propose(self) -> None:
        """Stage 1: the LLM's paths into ``llm.json`` (skipped when it exists)."""
        from lgts.llm.backends import make_backend
        from lgts.llm.propose import propose

        path = self.directory / LLM_FILE
        c = self.config
        if path.is_file():
            self.say(f"[1/6] LLM paths: {path} (already there)")
            return
        if c.llm == "replay":
            self.say(f"[1/6] LLM paths: replaying {_shown(c.replay)}")
            backend = make_backend("replay", path=c.replay)
        else:
            self.say(f"[1/6] LLM paths: asking {c.model} at {c.base_url}")
            backend = make_backend("openai", model=c.model, base_url=c.base_url,
                                   api_key_env=c.api_key_env)

        def attempt(k: int, data: dict[str, Any]) -> None:
            self.say(f"      attempt {k}: {len(data['paths'])} new valid paths, "
                     f"{len(data['errors'])} problems")

        record = propose(self.domain, backend, max_attempts=c.max_attempts,
                         temperature=c.temperature, seed=c.seed, on_attempt=attempt)
        record.save(path)
        self.say(f"      {len(record.paths)} paths -> {path}")

    def compare(self) -> None:
        """Stage 2: both graphs and their comparison into ``comparison.json``."""
        path = self.directory / COMPARISON_FILE
        if path.is_file():
            self.say(f"[2/6] comparison: {path} (already there)")
            self.comparison = read_json(path)
            return
        self.say("[2/6] comparison: LLM graph against the oracle graph (GED, paths, "
                 "languages)")
        result = self._comparison()
        self.comparison = result.to_json()
        write_json(path, self.comparison)
        lang = result.language.relation
        self.say(f"      GED {_fmt(result.ged.value)}, L(llm) {lang} L(oracle) -> {path}")

    def draw_graphs(self) -> None:
        """Stage 3: ``graphs.png``, the two graphs with the differing edges marked."""
        from lgts.graphs.draw import side_by_side_png

        path = self.directory / GRAPHS_FILE
        if path.is_file():
            self.say(f"[3/6] graph picture: {path} (already there)")
            return
        self.say("[3/6] graph picture: both graphs side by side")
        result = self._comparison()
        png = side_by_side_png(result.llm, result.oracle,
                               marked=(result.llm_only_edges, result.oracle_only_edges))
        atomic_write(path, png)
        self.say(f"      -> {path}")

    def train(self, *, bar: bool = False) -> None:
        """Stage 4: LgTS training and the chained evaluation in ``run/``."""
        from lgts.rl.run import TrainingRun
        from lgts.rl.rundir import RESULT_FILE, RUN_FILE, RunConfig

        c = self.config
        folder = self.directory / RUN_DIR
        if (folder / RESULT_FILE).is_file():
            self.say(f"[4/6] training: {folder} (finished)")
            self.result = read_json(folder / RESULT_FILE)
            return
        if (folder / RUN_FILE).is_file():
            self.say(f"[4/6] training: resuming {folder}")
            run = TrainingRun.open(folder)
        else:
            self.say(f"[4/6] training: LgTS on {c.env} {_kwargs(c.env_kwargs)}for at most "
                     f"{c.budget:,} interactions, seed {c.seed} -> {folder}")
            loaded = self._llm_graph()
            settings: dict[str, Any] = {
                "env": c.env, "env_kwargs": dict(c.env_kwargs),
                "graph": str((self.directory / LLM_FILE).resolve()), "approach": "lgts",
                "domain": c.domain, "budget": c.budget, "seed": c.seed,
                "ppo_kwargs": dict(c.ppo_kwargs), "eval_episodes": c.eval_episodes,
            }
            if c.threads is not None:
                settings["threads"] = c.threads
            run = TrainingRun.create(folder, RunConfig(**settings), loaded.graph)
        callbacks = [] if bar else [_LineProgress(run, self.say)]
        data = run.run(progress=bar, callbacks=callbacks)
        assert data is not None
        self.result = data
        rate = data.get("success_rate")
        self.say(f"      {'goal reached' if data['converged'] else 'goal not reached'} after "
                 f"{data['interactions']:,} interactions in {run.wall_s:,.0f} s"
                 + (f", chained success {rate:.2f}" if data["converged"] and rate is not None
                    else ""))

    def plot(self) -> None:
        """Stage 5: ``curves.png``, the per-edge learning curves."""
        from lgts.rl.plot import plot_curves

        path = self.directory / CURVES_PNG
        self.say("[5/6] learning curves")
        plot_curves(self.directory / RUN_DIR, path,
                    title=f"LgTS on {self.config.env}, seed {self.config.seed}")
        self.say(f"      -> {path}")

    def write_report(self) -> None:
        """Stage 6: ``report.md``."""
        path = self.directory / REPORT_FILE
        self.say("[6/6] report")
        atomic_write(path, self.report())
        self.say(f"      -> {path}")

    # -- the report ----------------------------------------------------------------------
    def report(self) -> str:
        """The text of ``report.md``."""
        from lgts.llm.record import load_llm_json
        from lgts.rl.rundir import STATS_FILE

        c = self.config
        comparison = self.comparison or read_json(self.directory / COMPARISON_FILE)
        result = self.result or read_json(self.directory / RUN_DIR / "result.json")
        record = load_llm_json(self.directory / LLM_FILE, domain=self.domain)
        stats_path = self.directory / RUN_DIR / STATS_FILE
        stats = read_json(stats_path) if stats_path.is_file() else {}
        source = (f"replay of `{_shown(c.replay)}`" if c.llm == "replay"
                  else f"model `{c.model}` at `{c.base_url}`")
        out = [f"# lgts run {self.domain.name}", ""]
        out += [f"LgTS on `{c.env}` {_kwargs(c.env_kwargs)}with the sub-goal graph of the "
                f"LLM's paths ({source}), compared with the oracle spec "
                f"`{_shown(self.domain.oracle_path)}`; seed {c.seed}, budget {c.budget:,} "
                "interactions. Settings: [`job.json`](job.json).", ""]
        out += ["## LLM paths", "", f"[`llm.json`](llm.json): {len(record.paths)} paths after "
                f"{len(record.attempts) or 1} attempt(s); model `{record.model or '-'}`; "
                f"source: {record.source or '-'}.", ""]
        verdicts = {tuple(v["path"]): v["accepted"] for v in comparison["paths"]}
        for path_ in record.path_strings():
            verdict = verdicts.get(tuple(path_))
            mark = "" if verdict is None else (" (satisfies the oracle)" if verdict
                                               else " (violates the oracle)")
            out.append(f"1. {' -> '.join(path_)}{mark}")
        out.append("")
        edges = comparison["edges"]
        lang = comparison["language"]
        exact = "proven optimal" if comparison["ged_exact"] else "best found, not proven"
        out += ["## Comparison", "", "[`comparison.json`](comparison.json), "
                "the `lgts compare --json` document.", "",
                "| | LLM graph | oracle graph |", "|---|---|---|",
                f"| nodes | {len(comparison['llm']['nodes'])} | "
                f"{len(comparison['oracle']['nodes'])} |",
                f"| edges | {len(comparison['llm']['edges'])} | "
                f"{len(comparison['oracle']['edges'])} |",
                f"| edges only here | {_edges(edges['llm_only'])} | "
                f"{_edges(edges['oracle_only'])} |", "",
                f"- graph edit distance: {_fmt(comparison['ged'])} ({exact})",
                f"- language: L(llm) {lang['relation']} L(oracle)"]
        for key, text in (("llm_not_oracle", "in L(llm), not in L(oracle)"),
                          ("oracle_not_llm", "in L(oracle), not in L(llm)")):
            trace = lang.get(key)
            shown = "none" if trace is None else " ".join(
                "{" + ", ".join(letter) + "}" for letter in trace)
            out.append(f"  - {text}: {shown}")
        out += ["", "![the LLM graph and the oracle graph](graphs.png)", "",
                "Edges only one graph has are red and dashed.", ""]
        out += ["## Training", "", "Run directory: [`run/`](run/) "
                "(`lgts train --resume`, `lgts evaluate` and `lgts plot` read it).", ""]
        reached = "yes" if result["converged"] else "no"
        out += [f"- goal reached: {reached}",
                f"- interactions: {result['interactions']:,}"]
        if result.get("chain"):
            out.append(f"- chain: {' -> '.join(result['chain'])}")
        if result["converged"] and result.get("success_rate") is not None:
            out.append(f"- chained success rate ({c.eval_episodes} episodes): "
                       f"{result['success_rate']:.3f}")
        if result.get("spec_success_rate") is not None:
            out.append(f"- episodes whose trace satisfies the oracle spec: "
                       f"{result['spec_success_rate']:.3f}")
        if stats.get("wall_s") is not None:
            out.append(f"- wall-clock time of training: {stats['wall_s']:,.0f} s "
                       f"({stats.get('interactions_per_s', 0):,.0f} interactions/s)")
        out += ["", "| edge | status | interactions | converged at |", "|---|---|---|---|"]
        for e in result["edges"]:
            at = "-" if e.get("converged_at") is None else f"{e['converged_at']:,}"
            out.append(f"| {edge_name((e['src'], e['dst']))} | {e['status']} | "
                       f"{e['interactions']:,} | {at} |")
        out += ["", "![per-edge learning curves](curves.png)", ""]
        return "\n".join(out)

    # -- helpers -------------------------------------------------------------------------
    def _llm_graph(self) -> Any:
        from lgts.loading import load_llm_graph

        return load_llm_graph(self.directory / LLM_FILE, self.domain)

    def _comparison(self) -> Any:
        from lgts.analysis.compare import compare
        from lgts.logic import parse_file

        if self._compared is None:
            loaded = self._llm_graph()
            if self.domain.oracle_path is None:
                raise InputError(f"domain {self.domain.name!r} has no oracle.ltlf to compare "
                                 "with")
            spec = parse_file(self.domain.oracle_path)
            self._compared = compare(loaded.graph, spec, paths=loaded.record.paths,
                                     start_label=self.domain.start,
                                     ged_timeout=self.config.ged_timeout)
        return self._compared


class _LineProgress:
    """Training progress as plain lines (for a log file): events and every 50 steps."""

    EVERY = 50

    def __init__(self, run: Any, say: Callable[[str], None]) -> None:
        self.run = run
        self.say = say

    def __call__(self, event: Any) -> None:

        if event.kind == "learned":
            self.say(f"      learned {edge_name(event.edge)} at {event.interactions:,} "
                     "interactions")
        elif event.kind == "discarded":
            self.say(f"      discarded {', '.join(edge_name(e) for e in event.edges)}")
        elif event.kind == "finished":
            self.say(f"      finished ({event.reason}) after {event.interactions:,} "
                     "interactions")
        elif event.kind == "step" and event.step % self.EVERY == 0:
            budget = "" if event.budget is None else f" of {event.budget:,}"
            self.say(f"      step {event.step}: {event.interactions:,}{budget} interactions, "
                     f"{self.run.elapsed():,.0f} s")


def _domain_llm_json(domain: Any) -> str:
    folder = domain.folder
    if folder is None or not (folder / LLM_FILE).is_file():
        raise InputError(f"domain {domain.name!r} ships no llm.json to replay; pass "
                         "--replay FILE or --llm openai")
    return str(folder / LLM_FILE)


def _shown(path: Any) -> str:
    """``path`` relative to the working directory when it lies below it."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _kwargs(kwargs: Mapping[str, Any]) -> str:
    if not kwargs:
        return ""
    return "(" + ", ".join(f"{k}={v}" for k, v in kwargs.items()) + ") "


def _edges(edges: list[list[str]]) -> str:
    return "<br>".join(edge_name((src, dst)) for src, dst in edges) or "none"


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    return f"{value:g}" if isinstance(value, float) else str(value)
