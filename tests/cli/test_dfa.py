from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

from lgts.automata import equivalent, to_dfa
from lgts.automata.formats import from_json
from lgts.cli import main
from lgts.logic import parse

needs_mona = pytest.mark.skipif(shutil.which("mona") is None,
                                reason="the mona binary is not installed")


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "spec.ltlf"
    path.write_text("# reach the goal, never the lava\nG !lava & F goal\n")
    return path


def test_text(spec, capsys):
    assert main(["dfa", str(spec)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("DFA: 3 states, 2 atoms (goal, lava), initial state 0, "
                          "accepting states {2}\n")
    assert "  goal & !lava -> 2\n" in out


@pytest.mark.parametrize("fmt", ["dot", "hoa"])
def test_dot_and_hoa(spec, capsys, fmt):
    assert main(["dfa", str(spec), "--format", fmt]) == 0
    out = capsys.readouterr().out
    if fmt == "dot":
        assert out.startswith(f'digraph "{spec}"') and "doublecircle" in out
    else:
        assert out.startswith("HOA: v1\n") and "State: 2 {0}" in out


def test_json_to_file_round_trips(spec, tmp_path, capsys):
    target = tmp_path / "out" / "dfa.json"
    assert main(["dfa", str(spec), "--format", "json", "-o", str(target)]) == 0
    assert f"wrote {target} (3 states, json)" in capsys.readouterr().out
    dfa = from_json(json.loads(target.read_text()))
    assert equivalent(dfa, to_dfa(parse("G !lava & F goal"))) == (True, None)


@pytest.mark.parametrize(("name", "fmt"), [("dfa.dot", "dot"), ("dfa.gv", "dot"),
                                           ("dfa.hoa", "hoa"), ("dfa.json", "json"),
                                           ("dfa.txt", "text"), ("dfa", "text")])
def test_the_format_follows_the_output_suffix(spec, tmp_path, capsys, name, fmt):
    target = tmp_path / name
    assert main(["dfa", str(spec), "-o", str(target)]) == 0
    assert capsys.readouterr().out == f"wrote {target} (3 states, {fmt})\n"
    assert main(["dfa", str(spec), "--format", fmt]) == 0
    assert target.read_text() == capsys.readouterr().out


@pytest.mark.parametrize(("args", "message"), [
    (["-o", "dfa.png"], "dfa.png: -o names a .png file, but this writes text (--format text); "
                        "name it "),
    (["--format", "hoa", "-o", "dfa.dot"], "dfa.dot: -o names a .dot file, but this writes "
                                           "hoa (--format hoa); name it "),
], ids=["picture", "other-format"])
def test_an_output_named_for_another_format_exits_2(spec, tmp_path, capsys, args, message):
    argv = [a if not a.startswith("dfa.") else str(tmp_path / a) for a in args]
    assert main(["dfa", str(spec), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / args[-1]).exists()


@pytest.mark.mona
@needs_mona
def test_mona_backend_prints_the_same_automaton(spec, capsys):
    assert main(["dfa", str(spec)]) == 0
    native = capsys.readouterr().out
    assert main(["dfa", str(spec), "--backend", "mona", "--timeout", "30"]) == 0
    assert capsys.readouterr().out == native


def test_dialect_line_is_honoured(tmp_path, capsys):
    path = tmp_path / "spot.ltlf"
    path.write_text("%dialect spot\nX a\n")  # weak next: accepts a one-letter trace
    assert main(["dfa", str(path), "--format", "json"]) == 0
    dfa = from_json(json.loads(capsys.readouterr().out))
    assert dfa.accepts([set()])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["missing.ltlf"], "missing.ltlf: no such file"),
        (["{spec}", "--backend", "mna"], "unknown backend 'mna'; did you mean 'mona'?"),
        (["{spec}", "--format", "hao"], "unknown format 'hao'; did you mean 'hoa'?"),
        (["{spec}", "--timeout", "0"], "argument --timeout: must be a finite number in "
                                       "(0, 86400], got 0.0"),
        (["{bad}"], "bad.ltlf:1:4: unexpected end of input at line 1, column 4"),
        (["{binary}"], "not a UTF-8 text file"),
        (["{dir}"], "is a directory"),
    ],
    ids=["missing", "backend", "format", "timeout", "syntax", "binary", "directory"],
)
def test_bad_input_exits_2_without_traceback(spec, tmp_path, capsys, args, message):
    bad = tmp_path / "bad.ltlf"
    bad.write_text("a &\n")
    binary = tmp_path / "binary.ltlf"
    binary.write_bytes(b"\xff\xfe\x00")
    folder = tmp_path / "folder.ltlf"
    folder.mkdir()
    names = {"spec": spec, "bad": bad, "binary": binary, "dir": folder}
    argv = ["dfa"] + [a.format(**names) for a in args]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("lgts dfa: error: ")
    assert message in err
    assert "Traceback" not in err


def test_spot_missing_is_a_clear_error(spec, capsys):
    try:
        import spot  # noqa: F401
    except ImportError:
        assert main(["dfa", str(spec), "--backend", "spot"]) == 2
        assert "install Spot" in capsys.readouterr().err
    else:  # pragma: no cover - only where Spot is installed
        assert main(["dfa", str(spec), "--backend", "spot"]) == 0


def test_subprocess(spec, root):
    env = dict(os.environ, PYTHONPATH=str(root))
    command = [sys.executable, "-c", "import sys; from lgts.cli import main; "
               "sys.exit(main(sys.argv[1:]))", "dfa"]
    done = subprocess.run(command + [str(spec), "--format", "hoa"], capture_output=True,
                          text=True, env=env, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("HOA: v1\n")
    bad = subprocess.run(command + [str(spec) + ".missing"], capture_output=True, text=True,
                         env=env, timeout=120, check=False)
    assert bad.returncode == 2
    assert "no such file" in bad.stderr and "Traceback" not in bad.stderr
