"""Deeply nested inputs: the CLI answers (exit 0) or explains (exit 2), never a traceback."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys

import pytest

from lgts.cli import main
from lgts.cli._common import DEEP, nesting_guard
from lgts.errors import InputError
from lgts.logic import parse

needs_mona = pytest.mark.skipif(shutil.which("mona") is None,
                                reason="the mona binary is not installed")

N = 10_000


@pytest.fixture
def write(tmp_path):
    def write(name: str, text: str):
        path = tmp_path / name
        path.write_text(text + "\n")
        return path

    return write


def dfa_output(capsys, path, *options):
    assert main(["dfa", str(path), *options]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    return captured.out


def test_the_reported_next_chain(write, capsys):
    # `print('X ' * 500 + 'a')`: a RecursionError in the parser before the fix.
    out = dfa_output(capsys, write("deep3.ltlf", "X " * 500 + "a"))
    assert out.startswith("DFA: 503 states, 1 atom (a), initial state 0, accepting states "
                          "{502}\n")


@pytest.mark.parametrize(
    ("text", "shallow"),
    [
        ("!" * N + "a", "a"),
        ("!" * (N + 1) + "a", "!a"),
        ("(" * N + "a" + ")" * N, "a"),
        (" & ".join(["a"] * 5000), "a"),
        (" | ".join(["a", "b"] * 2500), "a | b"),
    ],
    ids=["even-negations", "odd-negations", "parentheses", "and-chain", "or-chain"],
)
def test_dfa_of_a_deep_spec_is_that_of_its_shallow_equivalent(write, capsys, text, shallow):
    deep = dfa_output(capsys, write("deep.ltlf", text))
    assert deep == dfa_output(capsys, write("shallow.ltlf", shallow))


def test_check_and_equiv_on_a_deep_spec(write, capsys, tmp_path):
    spec = write("deep.ltlf", "!" * N + "G a")
    shallow = write("shallow.ltlf", "G a")
    trace = tmp_path / "trace.json"
    trace.write_text(json.dumps([["a"], ["a"]]))
    assert main(["check", str(spec), str(trace)]) == 0
    assert "verdict: satisfied" in capsys.readouterr().out
    trace.write_text(json.dumps([["a"], []]))
    assert main(["check", str(spec), str(trace)]) == 1
    assert "verdict: not satisfied" in capsys.readouterr().out
    assert main(["equiv", str(spec), str(shallow)]) == 0
    assert capsys.readouterr().out.startswith("equivalent: ")


def test_boolean_nesting_around_temporal_operators(write, capsys):
    # F a -> (F a -> ... -> F a) is valid. The native backend translates nested Boolean
    # connectives by recursion: it answers, or says how deep the formula is.
    path = write("implications.ltlf", " -> ".join(["F a"] * 1500))
    status = main(["dfa", str(path)])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    if status == 0:
        assert captured.out.startswith("DFA: 2 states, 1 atom (a)")
    else:
        assert status == 2
        assert captured.err.startswith(f"lgts dfa: error: {path}: the formula is nested 1501 "
                                       f"levels deep, too large to translate with the native "
                                       f"backend")


def _balanced(names: list[str]) -> str:
    """``((p0 & p1) & (p2 & p3))``: a conjunction nested only log2(len(names)) deep."""
    level = names
    while len(level) > 1:
        pairs = [f"({x} & {y})" for x, y in zip(level[::2], level[1::2])]
        level = pairs + level[len(level) - len(level) % 2:]
    return level[0]


def test_a_guard_over_very_many_atoms(write, capsys):
    # The DFA has a guard over 1100 atoms; printing one is a prime-implicant cover,
    # which recurses once per atom: the DFA prints, or the error says how many atoms.
    assert 1100 > sys.getrecursionlimit()
    path = write("wide.ltlf", "F " + _balanced([f"p{i:04d}" for i in range(1100)]))
    status = main(["dfa", str(path)])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    if status == 0:
        assert captured.out.startswith("DFA: 2 states, 1100 atoms")
    else:
        assert status == 2
        assert captured.err.startswith(f"lgts dfa: error: {path}: the formula has 1100 atoms, "
                                       f"too large to print its DFA as text")


@pytest.mark.mona
@needs_mona
def test_mona_backend_on_deep_specs(write, capsys):
    assert dfa_output(capsys, write("a.ltlf", "!" * 3000 + "a"), "--backend", "mona") == (
        dfa_output(capsys, write("b.ltlf", "a")))
    path = write("deeper.ltlf", "!" * 6000 + "a")
    assert main(["dfa", str(path), "--backend", "mona", "--timeout", "60"]) == 2
    err = capsys.readouterr().err
    assert "mona's parser ran out of stack on the program, which nests 6001 parentheses" in err
    assert "Traceback" not in err


def test_compare_with_a_deep_oracle(root, tmp_path, capsys):
    doorkey = root / "specs" / "doorkey"
    oracle = tmp_path / "oracle.ltlf"
    oracle.write_text("!" * N + "(" + (doorkey / "oracle.ltlf").read_text() + ")\n")
    assert main(["compare", str(doorkey / "llm.json"), str(oracle), "--json"]) == 0
    deep = json.loads(capsys.readouterr().out)
    assert main(["compare", str(doorkey / "llm.json"), str(doorkey / "oracle.ltlf"),
                 "--json"]) == 0
    assert deep == json.loads(capsys.readouterr().out)


def test_compare_with_a_deep_llm_state(root, tmp_path, capsys):
    doorkey = root / "specs" / "doorkey"
    record = json.loads((doorkey / "llm.json").read_text())
    record["paths"] = [["At(OutsideRoom)", "!" * 2000 + "Holding(Key_1)", "At(Green_Goal)"]]
    llm = tmp_path / "llm.json"
    llm.write_text(json.dumps(record))
    status = main(["compare", str(llm), str(doorkey / "oracle.ltlf"), "--domain", "doorkey"])
    captured = capsys.readouterr()
    assert status in (0, 2) and "Traceback" not in captured.err
    if status == 2:
        assert captured.err.startswith(f"lgts compare: error: {llm}: ")


def test_nesting_guard_names_the_file_and_the_depth():
    deep = parse("!" * (DEEP + 10) + "a")
    with pytest.raises(InputError, match=re.escape(f"spec.ltlf: the formula is nested "
                                                   f"{DEEP + 11} levels deep, too large to "
                                                   f"translate (Python's recursion limit")):
        with nesting_guard("spec.ltlf", deep):
            raise RecursionError("maximum recursion depth exceeded")
    wide = parse(" & ".join(f"p{i}" for i in range(DEEP)))
    with pytest.raises(InputError, match=f"the formula is nested {DEEP} levels deep and has "
                                         f"{DEEP} atoms, too large to print"):
        with nesting_guard("spec.ltlf", wide, step="print"):
            raise RecursionError("maximum recursion depth exceeded")
    with pytest.raises(InputError, match=r"llm\.json: nested too deeply to read .*; try this"):
        with nesting_guard("llm.json", step="read", hint="try this"):
            raise RecursionError("maximum recursion depth exceeded")


def test_nesting_guard_does_not_mask_a_recursion_bug_on_a_shallow_formula():
    with pytest.raises(RecursionError):
        with nesting_guard("spec.ltlf", parse("a & b")):
            raise RecursionError("maximum recursion depth exceeded")


def test_subprocess_exit_statuses(root, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(root))
    command = [sys.executable, "-c", "import sys; from lgts.cli import main; "
               "sys.exit(main(sys.argv[1:]))", "dfa"]
    spec = tmp_path / "deep.ltlf"
    spec.write_text("X " * 500 + "a\n")
    done = subprocess.run(command + [str(spec)], capture_output=True, text=True, env=env,
                          timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("DFA: 503 states") and done.stderr == ""
