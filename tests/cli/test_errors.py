"""Every command on bad input and failing output: exit 2, one line naming what, no traceback."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from lgts import cli
from lgts.resources import specs_dir

SPECS = specs_dir()
SPEC = str(SPECS / "doorkey" / "oracle.ltlf")
LLM = str(SPECS / "doorkey" / "llm.json")
STUDENT = str(SPECS / "doorkey" / "student.toml")


def lgts(capsys, *argv):
    """Run ``lgts ARGV`` in this process; return (status, stdout, stderr)."""
    try:
        status = cli.main([str(a) for a in argv])
    except SystemExit as done:  # argparse
        status = done.code
    out, err = capsys.readouterr()
    return status, out, err


def lgts_process(*argv, stdout=None):
    """Run ``lgts ARGV`` as a process; return (status, stderr)."""
    proc = subprocess.run([sys.executable, "-c", "from lgts.cli import run; run()",
                           *map(str, argv)], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, timeout=120,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"})
    return proc.returncode, proc.stderr


# -- the last-resort handler -------------------------------------------------------------

def test_an_unexpected_error_is_one_line_and_debug_shows_the_traceback(capsys, monkeypatch):
    import lgts.cli.prompt as prompt

    def broken(args):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(prompt, "_run", broken)
    monkeypatch.setattr(cli, "build_parser", _parser_with(prompt, broken))
    status, _, err = lgts(capsys, "prompt", "doorkey")
    assert status == 2
    assert err == ("lgts prompt: error: unexpected ZeroDivisionError: division by zero "
                   "(run with --debug for the traceback)\n")
    for argv in (("--debug", "prompt", "doorkey"), ("prompt", "doorkey", "--debug")):
        status, _, err = lgts(capsys, *argv)
        assert status == 2 and "Traceback" in err and err.endswith("division by zero "
                                                                     "(run with --debug for "
                                                                     "the traceback)\n")


def _parser_with(module, func):
    build = cli.build_parser

    def parser():
        p = build()
        sub = next(a for a in p._actions if a.dest == "command")
        sub.choices["prompt"].set_defaults(func=func)
        return p

    return parser


@pytest.mark.parametrize("error,message", [
    (OSError(5, "Input/output error", "/some/file"), "/some/file: Input/output error"),
    (UnicodeDecodeError("utf-8", b"\xff", 0, 1, "invalid start byte"), "not UTF-8 text"),
    (RecursionError("maximum recursion depth exceeded"), "nested too deeply"),
    (MemoryError(), "out of memory"),
    (BrokenPipeError(32, "Broken pipe"), "standard output: the reader closed the pipe"),
    (FileExistsError(17, "File exists", "run/checkpoint"),
     "run/checkpoint: exists and is not a folder"),
], ids=["oserror", "unicode", "recursion", "memory", "pipe", "file-exists"])
def test_standard_errors_are_described(error, message):
    assert message in cli.describe_error(error)


# -- output ------------------------------------------------------------------------------

@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize("argv", [("prompt", "doorkey"), ("dfa", SPEC)], ids=["prompt", "dfa"])
def test_stdout_on_a_full_device_is_an_error(argv):
    with open("/dev/full", "w") as full:
        status, err = lgts_process(*argv, stdout=full)
    assert status == 2, err
    assert err == (f"lgts {argv[0]}: error: standard output: cannot write: "
                   "No space left on device\n")


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_dash_o_dev_full_keeps_the_device(capsys):
    status, _, err = lgts(capsys, "dfa", SPEC, "-o", "/dev/full")
    assert status == 2 and "/dev/full: cannot write: No space left on device" in err
    assert os.path.exists("/dev/full") and not os.path.isfile("/dev/full")


@pytest.mark.parametrize("argv", [
    ("dfa", SPEC, "-o", "{d}"),
    ("prompt", "doorkey", "-o", "{d}"),
    ("graph", LLM, "-o", "{d}"),
    ("simulate", LLM, "--student", STUDENT, "-o", "{d}"),
], ids=["dfa", "prompt", "graph", "simulate"])
def test_dash_o_directory_is_named(capsys, tmp_path, argv):
    argv = [a.format(d=tmp_path) for a in argv]
    status, _, err = lgts(capsys, *argv)
    assert status == 2 and f"{tmp_path}: is a directory" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv,victim", [
    (("dfa", "{d}/oracle.ltlf", "-o", "{d}/oracle.ltlf"), "oracle.ltlf"),
    (("graph", "{d}/llm.json", "--format", "json", "-o", "{d}/llm.json"), "llm.json"),
    (("prompt", "{d}", "-o", "{d}/domain.toml"), "domain.toml"),
    (("simulate", "{d}/llm.json", "--student", "{d}/student.toml", "-o", "{d}/student.toml"),
     "student.toml"),
    (("simulate", "{d}/llm.json", "--student", "{d}/student.toml", "--curves", "{d}/link.json"),
     "llm.json"),
], ids=["dfa", "graph", "prompt", "simulate", "simulate-curves-link"])
def test_dash_o_naming_an_input_is_refused(capsys, tmp_path, argv, victim):
    import shutil

    for name in ("oracle.ltlf", "llm.json", "domain.toml", "student.toml"):
        shutil.copy(SPECS / "doorkey" / name, tmp_path / name)
    (tmp_path / "link.json").symlink_to(tmp_path / "llm.json")  # the same file, another name
    before = (tmp_path / victim).read_bytes()
    status, _, err = lgts(capsys, *[a.format(d=tmp_path) for a in argv])
    assert status == 2 and "which writing would replace; choose another file" in err, err
    assert f"names the input {tmp_path / victim}" in err and len(err.splitlines()) == 1
    assert (tmp_path / victim).read_bytes() == before


def test_dash_o_symlink_writes_its_target(capsys, tmp_path):
    target = tmp_path / "real.txt"
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    status, _, _ = lgts(capsys, "prompt", "doorkey", "-o", link)
    assert status == 0 and link.is_symlink() and "Start state" in target.read_text()


def test_dash_o_dash_is_stdout(capsys):
    status, out, _ = lgts(capsys, "prompt", "doorkey", "-o", "-")
    assert status == 0 and "Start state" in out


# -- bad options and inputs --------------------------------------------------------------

BAD_OPTIONS = {
    "prompt-huge-n": ("prompt", "doorkey", "-n", "99999999999999999999999"),
    "prompt-zero-n": ("prompt", "doorkey", "-n", "0"),
    "dfa-timeout-huge": ("dfa", SPEC, "--timeout", "1e300"),
    "dfa-timeout-nan": ("dfa", SPEC, "--timeout", "nan"),
    "dfa-timeout-inf": ("dfa", SPEC, "--timeout", "inf"),
    "compare-ged-timeout": ("compare", LLM, SPEC, "--ged-timeout", "-1"),
    "run-ged-timeout": ("run", "doorkey", "--ged-timeout", "inf", "--out", "{tmp}/run"),
    "propose-timeout": ("propose", "doorkey", "--llm", "openai", "--model", "m",
                        "--timeout", "1e300"),
    "propose-temperature": ("propose", "doorkey", "--llm", "replay", "--replay", LLM,
                            "--temperature", "nan"),
    "propose-max-tokens": ("propose", "doorkey", "--llm", "openai", "--model", "m",
                           "--max-tokens", "-5"),
    "propose-base-url": ("propose", "doorkey", "--llm", "openai", "--model", "m",
                         "--base-url", "http://[::1/v1"),
    "simulate-seed": ("simulate", LLM, "--student", STUDENT, "--seed", "-1"),
    "evaluate-seed": ("evaluate", "{tmp}", "--seed", "-1"),
    "render-size": ("render", "LgTS-DoorKey-v0", "--size", "100000", "-o", "{tmp}/x.png"),
    "train-threads": ("train", "--env", "LgTS-DoorKey-v0", "--graph", LLM, "--threads",
                      "100000", "--out", "{tmp}/run"),
    "train-cartpole": ("train", "--env", "CartPole-v1", "--graph", LLM, "--out", "{tmp}/run"),
    "plot-format": ("plot", "{tmp}", "-o", "{tmp}/x.xyz"),
}


@pytest.mark.parametrize("argv", BAD_OPTIONS.values(), ids=BAD_OPTIONS.keys())
def test_bad_options_exit_2_without_traceback(capsys, tmp_path, argv):
    argv = [a.format(tmp=tmp_path) for a in argv]
    status, _, err = lgts(capsys, *argv)
    assert status == 2, err
    assert "Traceback" not in err and "unexpected" not in err
    assert not (tmp_path / "run").exists()


BINARY = b"\xff\xfe\x00\x81 not text"


@pytest.mark.parametrize("argv", [
    ("prompt", "{bin}/domain.toml"),
    ("graph", "{bin}/spec.ltlf"),
    ("graph", "{bin}/llm.json"),
    ("compare", "{bin}/llm.json", SPEC),
    ("compare", LLM, "{bin}/spec.ltlf"),
    ("simulate", LLM, "--student", "{bin}/student.toml"),
    ("propose", "{bin}/domain.toml", "--llm", "replay", "--replay", LLM),
    ("propose", "doorkey", "--llm", "replay", "--replay", "{bin}/llm.json"),
    ("train", "--env", "LgTS-DoorKey-v0", "--graph", "{bin}/llm.json", "--out", "{bin}/run"),
    ("check", SPEC, "{bin}/llm.json"),
], ids=["prompt", "graph-spec", "graph-llm", "compare-llm", "compare-spec", "simulate",
        "propose-domain", "propose-replay", "train", "check-trace"])
def test_binary_input_names_the_file(capsys, tmp_path, argv):
    for name in ("domain.toml", "spec.ltlf", "llm.json", "student.toml"):
        (tmp_path / name).write_bytes(BINARY)
    argv = [a.format(bin=tmp_path) for a in argv]
    status, _, err = lgts(capsys, *argv)
    assert status == 2, err
    assert "not a UTF-8 text file" in err and str(tmp_path) in err
    assert "Traceback" not in err and not (tmp_path / "run").exists()


def test_a_domain_without_avoid_is_accepted(capsys, tmp_path):
    text = (SPECS / "doorkey" / "domain.toml").read_text()
    lines = [line for line in text.splitlines() if not line.startswith("avoid")]
    (tmp_path / "domain.toml").write_text("\n".join(lines) + "\n")
    status, out, _ = lgts(capsys, "prompt", tmp_path / "domain.toml")
    assert status == 0 and "Never reach" not in out


def test_unknown_entity_lists_the_entities_in_english():
    from lgts.domain import load_domain
    from lgts.llm.check import judge_answer

    result = judge_answer("At(OutsideRoom) -> Holding(Zzzzzz) -> At(Green_Goal)",
                          load_domain("doorkey"))
    assert any("the entities are" in p for p in result.problems), result.problems


def test_student_errors_name_the_file_once(capsys, tmp_path):
    path = tmp_path / "student.toml"
    path.write_text("default = -1\n")
    status, _, err = lgts(capsys, "simulate", LLM, "--student", path)
    assert status == 2 and err.count(str(path)) == 1, err
