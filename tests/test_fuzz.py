"""Fuzzing every reader and every numeric option through the command line (Hypothesis).

Each property feeds generated or mutated input to a command and asserts that it exits
0, 1 or 2, never prints a traceback, and never reaches the last-resort handler (an
"unexpected" error is a defect even though the handler keeps it to one line). The fast
tests run a few dozen examples each, derandomised so that every run tries the same
inputs; the ``slow`` ones (``pytest --runslow``) run many more, from a random seed.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import string
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lgts import cli
from lgts.resources import specs_dir

SPECS = specs_dir() / "doorkey"
SPEC, LLM, DOMAIN, STUDENT = (str(SPECS / n) for n in ("oracle.ltlf", "llm.json",
                                                        "domain.toml", "student.toml"))
FAST = settings(max_examples=12, derandomize=True, deadline=None, database=None,
                suppress_health_check=list(HealthCheck))
#: Fewer examples for the many numeric options and the run folders (each a few commands).
FEW = settings(FAST, max_examples=6)
SLOW = settings(max_examples=150, deadline=None, database=None,
                suppress_health_check=list(HealthCheck))


def lgts(*argv) -> tuple[int, str]:
    """Run ``lgts ARGV`` in this process; return (status, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = cli.main([str(a) for a in argv])
        except SystemExit as done:  # argparse's exit 2 on a bad option
            status = done.code
    return status, err.getvalue()


def held(status: int, err: str) -> None:
    assert status in (0, 1, 2), (status, err)
    assert "Traceback" not in err, err
    assert "run with --debug" not in err, err  # the last-resort handler: a defect to fix


# -- inputs ------------------------------------------------------------------------------

def mutated(original: bytes) -> st.SearchStrategy[bytes]:
    """``original`` with a few bytes flipped, deleted, inserted or the tail cut off."""
    def apply(edits: list[tuple[int, int, int]]) -> bytes:
        data = bytearray(original)
        for kind, where, value in edits:
            if not data:
                break
            i = where % len(data)
            if kind == 0:
                data[i] = value
            elif kind == 1:
                del data[i]
            elif kind == 2:
                data.insert(i, value)
            else:
                del data[i:]
        return bytes(data)

    edit = st.tuples(st.integers(0, 3), st.integers(0, 2**16), st.integers(0, 255))
    return st.lists(edit, min_size=1, max_size=6).map(apply)


def json_values() -> st.SearchStrategy:
    return st.recursive(
        st.none() | st.booleans() | st.integers(-2**70, 2**70) |
        st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=20),
        lambda inner: st.lists(inner, max_size=4) |
        st.dictionaries(st.text(max_size=8), inner, max_size=4),
        max_leaves=12)


def json_mutated(path: str) -> st.SearchStrategy[bytes]:
    """The JSON file with one value somewhere replaced by a generated one."""
    data = json.loads(Path(path).read_text())

    def places(value, trail=()):
        yield trail
        if isinstance(value, dict):
            for key, item in value.items():
                yield from places(item, (*trail, key))
        elif isinstance(value, list):
            for index, item in enumerate(value):
                yield from places(item, (*trail, index))

    trails = list(places(data))

    def replace(choice: tuple[int, object]) -> bytes:
        index, new = choice
        trail = trails[index % len(trails)]
        copy = json.loads(json.dumps(data))
        if not trail:
            return json.dumps(new).encode()
        target = copy
        for step in trail[:-1]:
            target = target[step]
        target[trail[-1]] = new
        return json.dumps(copy).encode()

    return st.tuples(st.integers(0, 10**6), json_values()).map(replace)


def file_input(path: str) -> st.SearchStrategy[bytes]:
    """Mutations of a shipped file, random bytes, and a few pathological shapes."""
    original = Path(path).read_bytes()
    shapes = st.sampled_from([b"", b"\xff\xfe\x00", b"[" * 50_000, b"9" * 5000,
                              b'{"a": NaN}', original * 50])
    pieces = [mutated(original), st.binary(max_size=200), shapes]
    if path.endswith(".json"):
        pieces.append(json_mutated(path))
    return st.one_of(*pieces)


LTL_TOKENS = ["F", "G", "X", "U", "R", "W", "M", "!", "&", "|", "->", "<->", "(", ")", "true",
              "false", "a", "At(Lava)", "Holding(Key_1)", " ", "X[!]", "WX", "%dialect ltlf\n",
              "#", "\n", "\"q\"", "Near(A, B)", "\x00", "é"]


def specs() -> st.SearchStrategy[bytes]:
    soup = st.lists(st.sampled_from(LTL_TOKENS), max_size=30).map(
        lambda ts: " ".join(ts).encode("utf-8"))
    return st.one_of(soup, file_input(SPEC))


def numbers() -> st.SearchStrategy[str]:
    """Option values: integers of any size and sign, floats, special values, junk."""
    return st.one_of(
        st.integers(-10**25, 10**25).map(str),
        st.integers(-3, 300).map(str),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.sampled_from(["nan", "inf", "-inf", "1e300", "-0", "0x10", "1_000", " 5", "",
                         "9" * 5000, "seven"]),
        st.text(string.printable, max_size=8),
    ).filter(lambda s: not s.startswith("-") or s[1:2].isdigit())


# -- the properties ----------------------------------------------------------------------

def _with_file(data: bytes, name: str):
    folder = Path(tempfile.mkdtemp(prefix="lgts-fuzz-"))
    path = folder / name
    path.write_bytes(data)
    return folder, path


def _spec(data: bytes) -> None:
    folder, path = _with_file(data, "spec.ltlf")
    try:
        held(*lgts("dfa", path, "--timeout", "20"))
        trace = folder / "trace.json"
        trace.write_text('[["At(Lava)"], []]')
        held(*lgts("check", path, trace, "--timeout", "20"))
    finally:
        shutil.rmtree(folder)


def _domain(data: bytes) -> None:
    folder, path = _with_file(data, "domain.toml")
    try:
        held(*lgts("prompt", path))
        held(*lgts("propose", path, "--llm", "replay", "--replay", LLM, "-q", "-o",
                   folder / "out.json"))
    finally:
        shutil.rmtree(folder)


def _llm_json(data: bytes) -> None:
    folder, path = _with_file(data, "llm.json")
    try:
        held(*lgts("graph", path, "--domain", "doorkey"))
        held(*lgts("compare", path, SPEC, "--domain", "doorkey", "--ged-timeout", "2"))
        held(*lgts("propose", "doorkey", "--llm", "replay", "--replay", path, "-q", "-o",
                   folder / "out.json"))
    finally:
        shutil.rmtree(folder)


def _trace(data: bytes) -> None:
    folder, path = _with_file(data, "trace.json")
    try:
        held(*lgts("check", SPEC, path))
    finally:
        shutil.rmtree(folder)


def _student(data: bytes) -> None:
    folder, path = _with_file(data, "student.toml")
    try:
        held(*lgts("simulate", LLM, "--student", path, "--budget", "200000"))
    finally:
        shutil.rmtree(folder)


TRACE = json.dumps([["At(OutsideRoom)"], ["Holding(Key_1)"]]).encode()


@FAST
@given(specs())
def test_fuzz_spec(data):
    _spec(data)


@FAST
@given(file_input(DOMAIN))
def test_fuzz_domain(data):
    _domain(data)


@FAST
@given(file_input(LLM))
def test_fuzz_llm_json(data):
    _llm_json(data)


@FAST
@given(st.one_of(json_values().map(lambda v: json.dumps(v).encode()), file_input(LLM),
                 mutated(TRACE)))
def test_fuzz_trace(data):
    _trace(data)


@FAST
@given(file_input(STUDENT))
def test_fuzz_student(data):
    _student(data)


#: Every numeric option, with the rest of a command line that is otherwise valid and
#: quick (train's --out is a non-empty folder, so a valid setting stops there).
NUMERIC = {
    "prompt -n": ["prompt", "doorkey", "-n"],
    "dfa --timeout": ["dfa", SPEC, "--timeout"],
    "equiv --timeout": ["equiv", SPEC, SPEC, "--timeout"],
    "compare --ged-timeout": ["compare", LLM, SPEC, "--ged-timeout"],
    "simulate --seed": ["simulate", LLM, "--student", STUDENT, "--seed"],
    "simulate --budget": ["simulate", LLM, "--student", STUDENT, "--budget"],
    "propose -n": ["propose", "doorkey", "--llm", "replay", "--replay", LLM, "-q", "-n"],
    "propose --max-attempts": ["propose", "doorkey", "--llm", "replay", "--replay", LLM, "-q",
                               "--max-attempts"],
    "propose --temperature": ["propose", "doorkey", "--llm", "replay", "--replay", LLM, "-q",
                              "--temperature"],
    "propose --temperature-step": ["propose", "doorkey", "--llm", "replay", "--replay", LLM,
                                   "-q", "--temperature-step"],
    "propose --seed": ["propose", "doorkey", "--llm", "replay", "--replay", LLM, "-q",
                       "--seed"],
    "propose --timeout": ["propose", "doorkey", "--llm", "openai", "--model", "m",
                          "--base-url", "http://[bad", "--timeout"],
    "propose --retries": ["propose", "doorkey", "--llm", "openai", "--model", "m",
                          "--base-url", "http://[bad", "--retries"],
    "propose --max-tokens": ["propose", "doorkey", "--llm", "openai", "--model", "m",
                             "--base-url", "http://[bad", "--max-tokens"],
    "evaluate --episodes": ["evaluate", "{tmp}", "--episodes"],
    "evaluate --seed": ["evaluate", "{tmp}", "--seed"],
    "render --seed": ["render", "LgTS-DoorKey-v0", "--size", "7", "--tile-size", "1", "-o",
                      "{tmp}/x.png", "--seed"],
    "render --size": ["render", "LgTS-DoorKey-v0", "--tile-size", "1", "-o", "{tmp}/x.png",
                      "--size"],
    "render --tile-size": ["render", "LgTS-DoorKey-v0", "--size", "7", "-o", "{tmp}/x.png",
                           "--tile-size"],
    "report --ged-timeout": ["report", "{tmp}", "--ged-timeout"],
    "experiment --workers": ["experiment", "{tmp}/none.toml", "--workers"],
    "experiment --ray-steps": ["experiment", "{tmp}/none.toml", "--ray-steps"],
    "experiment --budget": ["experiment", "{tmp}/none.toml", "--budget"],
}
for _flag in ("--budget", "--seed", "--interactions-per-step", "--horizon", "--n-envs",
              "--window", "--eval-episodes", "--checkpoint-every", "--threads"):
    NUMERIC[f"train {_flag}"] = ["train", "--env", "LgTS-DoorKey-v0", "--graph", LLM,
                                 "--out", "{full}", _flag]
for _key in ("size", "max_steps"):
    NUMERIC[f"train --env-kwargs {_key}"] = ["train", "--env", "LgTS-DoorKey-v0", "--graph",
                                             LLM, "--out", "{full}", "--env-kwargs",
                                             f"{_key}="]
for _key in ("learning_rate", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda",
             "clip_range", "ent_coef", "vf_coef", "max_grad_norm", "target_kl"):
    NUMERIC[f"train --ppo {_key}"] = ["train", "--env", "LgTS-DoorKey-v0", "--graph", LLM,
                                      "--out", "{full}", "--ppo", f"{_key}="]


def _numeric(argv: list[str], value: str) -> None:
    folder = Path(tempfile.mkdtemp(prefix="lgts-fuzz-"))
    try:
        (folder / "full").mkdir()
        (folder / "full" / "something").write_text("")
        line = [a.format(tmp=folder, full=folder / "full") for a in argv]
        if line[-1].endswith("="):
            line[-1] += value
        else:
            line.append(value)
        held(*lgts(*line))
    finally:
        shutil.rmtree(folder)


@pytest.mark.parametrize("option", NUMERIC, ids=list(NUMERIC))
def test_fuzz_numeric_option(option):
    given(numbers())(FEW(lambda value: _numeric(NUMERIC[option], value)))()


# -- run folders -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """A finished-looking run: run.json, a checkpoint of one trained edge, curves.csv."""
    from lgts.rl.run import TrainingRun
    from lgts.rl.rundir import RunConfig

    base = tmp_path_factory.mktemp("fuzz-run")
    graph = base / "llm.json"
    graph.write_text(json.dumps({"format": "lgts.llm/1", "source": "test", "paths": [
        ["At(OutsideRoom)", "!Holding(Key_1)", "Holding(Key_2)"]]}))
    config = RunConfig(env="LgTS-DoorKey-v0", graph=str(graph), env_kwargs={"size": 7},
                       n_envs=2, interactions_per_step=64, budget=100_000, threads=1,
                       ppo_kwargs={"n_steps": 32, "batch_size": 64, "n_epochs": 1},
                       checkpoint_every=1, eval_episodes=1)
    TrainingRun.create(base / "run", config).run(max_steps=1)
    return base / "run"


RUN_FILES = ("run.json", "checkpoint/state.json", "curves.csv")


def _run_file(run_folder: Path, name: str, data: bytes) -> None:
    from lgts.errors import InputError
    from lgts.rl.run import TrainingRun

    folder = Path(tempfile.mkdtemp(prefix="lgts-fuzz-"))
    try:
        copy = folder / "run"
        shutil.copytree(run_folder, copy)
        (copy / name).write_bytes(data)
        held(*lgts("plot", copy, "-o", folder / "x.png"))
        held(*lgts("evaluate", copy, "--episodes", "1"))
        try:  # what lgts train --resume does before it trains
            TrainingRun.open(copy)
        except InputError:
            pass
    finally:
        shutil.rmtree(folder)


@pytest.mark.parametrize("name", RUN_FILES)
def test_fuzz_run_folder(run_folder, name):
    original = str(run_folder / name)
    given(file_input(original))(FEW(lambda data: _run_file(run_folder, name, data)))()


# -- the slow part: many more examples, a random seed -----------------------------------

SLOW_READERS = {"spec": (specs, _spec), "domain": (lambda: file_input(DOMAIN), _domain),
                "llm.json": (lambda: file_input(LLM), _llm_json),
                "trace": (lambda: mutated(TRACE) | json_values().map(
                    lambda v: json.dumps(v).encode()), _trace),
                "student": (lambda: file_input(STUDENT), _student)}


@pytest.mark.slow
@pytest.mark.parametrize("reader", SLOW_READERS)
def test_fuzz_reader_slow(reader):
    strategy, check = SLOW_READERS[reader]
    given(strategy())(SLOW(check))()


@pytest.mark.slow
@pytest.mark.parametrize("option", NUMERIC, ids=list(NUMERIC))
def test_fuzz_numeric_option_slow(option):
    given(numbers())(settings(SLOW, max_examples=40)(
        lambda value: _numeric(NUMERIC[option], value)))()


@pytest.mark.slow
@pytest.mark.parametrize("name", RUN_FILES)
def test_fuzz_run_folder_slow(run_folder, name):
    original = str(run_folder / name)
    given(file_input(original))(settings(SLOW, max_examples=100)(
        lambda data: _run_file(run_folder, name, data)))()
