from __future__ import annotations

import json
import shutil

import pytest

from lgts.automata import to_dfa
from lgts.automata.formats import canonical
from lgts.cli import main
from lgts.logic import parse

SPEC = "G !lava & F(key & F door)"

needs_mona = pytest.mark.skipif(shutil.which("mona") is None,
                                reason="the mona binary is not installed")


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "spec.ltlf"
    path.write_text(SPEC + "\n")
    return str(path)


def _trace(tmp_path, data, name="trace.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return str(path)


def test_satisfied(spec, tmp_path, capsys):
    trace = _trace(tmp_path, [[], ["key"], [], ["door"]])
    assert main(["check", spec, trace]) == 0
    lines = capsys.readouterr().out.splitlines()
    s = canonical(to_dfa(parse(SPEC))).run([set(), {"key"}, set(), {"door"}])
    assert lines[0] == "trace: 4 letters"
    assert lines[1] == (f"run (native DFA, 4 states): {s[0]} -{{}}-> {s[1]} -{{key}}-> {s[2]} "
                        f"-{{}}-> {s[3]} -{{door}}-> {s[4]}")
    assert s[0] == 0 and s[1] == 0 and s[2] == s[3] != s[4]
    assert lines[2] == f"DFA: accepted (state {s[4]} is accepting)"
    assert lines[3] == "semantics: the formula holds on the trace"
    assert lines[4] == "verdict: satisfied"


def test_not_satisfied(spec, tmp_path, capsys):
    trace = _trace(tmp_path, [["door"], ["key", "lava"]])
    assert main(["check", spec, trace]) == 1
    out = capsys.readouterr().out
    sink = canonical(to_dfa(parse(SPEC))).run([{"door"}, {"key", "lava"}])[-1]
    assert f"DFA: rejected (state {sink} is not accepting)" in out
    assert "semantics: the formula does not hold on the trace" in out
    assert out.rstrip().endswith("verdict: not satisfied")


def test_unknown_atom_is_a_warning_with_a_suggestion(spec, tmp_path, capsys):
    trace = _trace(tmp_path, [["kye"], ["key"], ["door"]])
    assert main(["check", spec, trace]) == 0
    err = capsys.readouterr().err
    assert "atom 'kye' does not occur" in err and "did you mean 'key'?" in err


@pytest.mark.mona
@needs_mona
def test_mona_backend(spec, tmp_path, capsys):
    trace = _trace(tmp_path, [["key"], ["door"]])
    assert main(["check", spec, trace, "--backend", "mona"]) == 0
    assert "run (mona DFA, 4 states)" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ("[]", "traces are non-empty"),
        ('[["a"],', "trace.json:1:8: invalid JSON"),
        ('{"trace": []}', "a trace is a JSON list of letters"),
        ('[["a"], "b"]', 'letter 1 must be a list of atom names (non-empty strings), got "b"'),
        ("[[1]]", "letter 0 must be a list of atom names (non-empty strings), got [1]"),
        ('[["a", null]]', 'letter 0 must be a list of atom names (non-empty strings), got '
                          '["a", null]'),
        ('[[""]]', 'got [""]'),
    ],
    ids=["empty", "json", "object", "string-letter", "number-atom", "null-atom", "empty-atom"],
)
def test_bad_trace_exits_2(spec, tmp_path, capsys, data, message):
    trace = _trace(tmp_path, data)
    assert main(["check", spec, trace]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lgts check: error: ") and message in err
    assert "Traceback" not in err


def test_missing_files_exit_2(spec, tmp_path, capsys):
    assert main(["check", spec, str(tmp_path / "none.json")]) == 2
    assert "none.json: no such file" in capsys.readouterr().err
    trace = _trace(tmp_path, [["a"]])
    assert main(["check", str(tmp_path / "none.ltlf"), trace]) == 2
    assert "none.ltlf: no such file" in capsys.readouterr().err
