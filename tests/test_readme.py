"""The README's examples run and print what the README says they print."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", README, flags=re.S)


def _console_sessions() -> list[tuple[str, list[str]]]:
    """(command, documented output lines) for each ``$ lgts ...`` of the console blocks."""
    sessions = []
    for block in _blocks("console"):
        command, lines = None, []
        for line in block.splitlines():
            if line.startswith("$ "):
                if command:
                    sessions.append((command, lines))
                command, lines = line[2:], []
            elif line.strip() and line.strip() != "...":
                lines.append(line)
        if command:
            sessions.append((command, lines))
    return sessions


def test_two_setup_commands_open_the_readme():
    first = _blocks("sh")[0].strip().splitlines()
    assert [line.split("#")[0].strip() for line in first] == ["make demo", "make test"]
    makefile = (ROOT / "Makefile").read_text()
    assert "demo: setup" in makefile and "test: setup" in makefile
    ci = (ROOT / ".ci" / "run").read_text()
    assert "make test" in ci


def test_python_api_block_runs(monkeypatch):
    monkeypatch.chdir(ROOT)
    (block,) = [b for b in _blocks("python") if "graph_edit_distance" in b]
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["same"] is False and len(namespace["trace"]) == 1
    assert namespace["graph_edit_distance"](namespace["llm"], namespace["oracle"]).value == 2
    assert namespace["loaded"].approach == "agts" and namespace["loaded"].domain.name == "doorkey"
    edge = namespace["edge"]
    edge.reset()
    assert edge.step(frozenset({"Holding(Key_2)", "Unlocked(Door)"})) == "success"


def _runnable(command: str) -> bool:
    words = command.split()
    if words[1] == "report":  # on committed results: seconds, no training
        return "-o" not in words and (ROOT / words[2]).is_dir()
    files = [w for w in words[2:] if not w.startswith("-") and "." in w]
    return (words[1] in {"dfa", "compare", "simulate"} and "-o" not in words
            and all((ROOT / f).is_file() for f in files))


SESSIONS = [(c, out) for c, out in _console_sessions() if _runnable(c)]


@pytest.mark.parametrize(("command", "expected"), SESSIONS, ids=[c for c, _ in SESSIONS])
def test_console_examples_print_what_they_say(command, expected):
    args = command.split()[1:]
    done = subprocess.run([sys.executable, "-c", "from lgts.cli import run; run()", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1), done.stderr
    for line in expected:
        assert line in done.stdout, f"README line not printed by {command!r}: {line!r}"


def test_there_are_console_examples():
    assert len(SESSIONS) >= 3


def _command_lines(*names: str) -> list[str]:
    """Every ``lgts NAME ...`` command the README shows (continuations joined, comments cut)."""
    text = README.replace("\\\n", " ")
    found = []
    for line in text.splitlines():
        line = line.strip().removeprefix("$ ")
        words = line.split("#")[0].split()
        if len(words) > 1 and words[0] == "lgts" and words[1] in names:
            found.append(" ".join(words))
    return found


RUN_COMMANDS = _command_lines("run", "propose")


@pytest.mark.parametrize("command", RUN_COMMANDS, ids=RUN_COMMANDS)
def test_run_and_propose_commands_parse(command):
    """The commands that need a model or minutes of training: their flags exist."""
    import shlex

    from lgts.cli import build_parser

    args = build_parser().parse_args(shlex.split(command)[1:])
    assert args.command in ("run", "propose")


def test_the_main_job_is_shown():
    assert any(c.startswith("lgts run doorkey") for c in RUN_COMMANDS)
    assert any("--llm openai" in c for c in RUN_COMMANDS)
