from __future__ import annotations

import json
import subprocess
import sys

import pytest

from lgts.cli import main

START, K1, K2, DOOR, GOAL = ("At(OutsideRoom)", "Holding(Key_1)", "Holding(Key_2)",
                             "Unlocked(Door)", "At(Green_Goal)")


@pytest.fixture
def doorkey(root):
    return root / "specs" / "doorkey"


def run_json(capsys, *args):
    assert main(["compare", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_shipped_running_example(doorkey, capsys):
    data = run_json(capsys, doorkey / "llm.json", doorkey / "oracle.ltlf")
    assert set(data) == {"ged", "ged_exact", "llm", "oracle", "edges", "paths", "language"}
    assert (data["ged"], data["ged_exact"]) == (2, True)  # the paper: 2.1 +- 0.2
    assert data["llm"]["nodes"] == [START, K1, DOOR, GOAL, K2]
    assert len(data["llm"]["edges"]) == 7
    assert data["oracle"]["nodes"] == [START, K1, K2, DOOR, GOAL]
    assert data["oracle"]["edges"] == [[START, K1], [START, K2], [K1, DOOR], [K2, DOOR],
                                       [DOOR, GOAL]]
    assert data["edges"]["llm_only"] == [[START, DOOR], [K2, GOAL]]
    assert data["edges"]["oracle_only"] == []
    assert len(data["edges"]["common"]) == 5
    assert [p["accepted"] for p in data["paths"]] == [True, True, False, False]
    assert data["paths"][2]["path"] == [START, DOOR, GOAL]
    assert data["language"] == {
        "relation": "superset",
        "llm_not_oracle": [[GOAL, DOOR]],
        "oracle_not_llm": None,
    }


def test_the_oracles_own_paths_are_equivalent(doorkey, capsys):
    data = run_json(capsys, doorkey / "llm_oracle_paths.json", doorkey / "oracle.ltlf")
    assert data["ged"] == 0 and data["ged_exact"]
    assert data["language"] == {"relation": "equivalent", "llm_not_oracle": None,
                                "oracle_not_llm": None}
    assert data["edges"]["llm_only"] == data["edges"]["oracle_only"] == []


def test_subset_and_incomparable(doorkey, tmp_path, capsys):
    only_key1 = tmp_path / "llm.json"
    only_key1.write_text(json.dumps({"domain": "doorkey",
                                     "paths": [[START, K1, DOOR, GOAL]]}))
    data = run_json(capsys, only_key1, doorkey / "oracle.ltlf")
    assert data["language"]["relation"] == "subset"
    assert data["language"]["llm_not_oracle"] is None
    assert data["language"]["oracle_not_llm"] == [[GOAL, K2, DOOR]]  # one letter
    assert data["edges"]["oracle_only"] == [[START, K2], [K2, DOOR]]
    assert data["ged"] == 3
    # an extra step on one branch, a skipped door on the other
    mixed = tmp_path / "mixed.json"
    mixed.write_text(json.dumps({"domain": "doorkey", "paths": [
        [START, K1, "At(Door)", DOOR, GOAL], [START, K2, GOAL]]}))
    data = run_json(capsys, mixed, doorkey / "oracle.ltlf")
    assert data["language"]["relation"] == "incomparable"
    assert data["language"]["llm_not_oracle"] == [[GOAL, K2]]
    assert data["language"]["oracle_not_llm"] == [[GOAL, K1, DOOR]]


def test_explicit_domain(doorkey, tmp_path, capsys):
    record = tmp_path / "llm.json"
    record.write_text(json.dumps({"paths": [[START, K1, DOOR, GOAL], [START, K2, DOOR, GOAL]]}))
    data = run_json(capsys, record, doorkey / "oracle.ltlf", "--domain",
                    doorkey / "domain.toml")
    assert data["language"]["relation"] == "equivalent" and data["ged"] == 0


def test_human_report(doorkey, capsys):
    assert main(["compare", str(doorkey / "llm.json"), str(doorkey / "oracle.ltlf")]) == 0
    out = capsys.readouterr().out
    for line in [
        "LLM graph: 5 nodes, 7 edges, avoid At(Lava)",
        "Oracle graph: 5 nodes, 5 edges, avoid At(Lava)",
        "Only in the LLM graph:\n  edge  At(OutsideRoom) -> Unlocked(Door)\n"
        "  edge  Holding(Key_2) -> At(Green_Goal)\n",
        "Only in the oracle graph:\n  nothing\n",
        "Graph edit distance: 2 (proven optimal)",
        "  rejected  At(OutsideRoom) -> Unlocked(Door) -> At(Green_Goal)",
        "Language: L(llm) superset L(oracle)",
        "  in L(llm), not in L(oracle): {At(Green_Goal), Unlocked(Door)}",
        "  in L(oracle), not in L(llm): none",
    ]:
        assert line in out


def test_bad_inputs_exit_2(doorkey, tmp_path, capsys):
    oracle = doorkey / "oracle.ltlf"
    assert main(["compare", str(tmp_path / "none.json"), str(oracle)]) == 2
    assert "none.json: no such file" in capsys.readouterr().err
    assert main(["compare", str(doorkey / "llm.json"), str(tmp_path / "none.ltlf")]) == 2
    assert "none.ltlf: no such file" in capsys.readouterr().err
    broken = tmp_path / "broken.json"
    broken.write_text('{"paths": [[')
    assert main(["compare", str(broken), str(oracle)]) == 2
    assert "broken.json:1:" in capsys.readouterr().err
    unknown = tmp_path / "unknown.json"
    unknown.write_text(json.dumps({"domain": "doorkee", "paths": [["a", "b"]]}))
    assert main(["compare", str(unknown), str(oracle)]) == 2
    assert "did you mean 'doorkey'" in capsys.readouterr().err
    bad_spec = tmp_path / "bad.ltlf"
    bad_spec.write_text("G !At(Lava) &&& F x\n")
    assert main(["compare", str(doorkey / "llm.json"), str(bad_spec)]) == 2
    assert "bad.ltlf:1:" in capsys.readouterr().err
    assert main(["compare", str(doorkey / "llm.json"), str(oracle), "--ged-timeout", "0"]) == 2
    assert "argument --ged-timeout: must be a finite number" in capsys.readouterr().err


def test_imports_neither_torch_nor_stable_baselines3(doorkey, root):
    code = (
        "import sys, json; from lgts.cli import main; code = main(sys.argv[1:]); "
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
        "('torch', 'stable_baselines3')); print(json.dumps(heavy), file=sys.stderr); "
        "sys.exit(code)"
    )
    for extra in ([], ["--json"]):
        done = subprocess.run(
            [sys.executable, "-c", code, "compare", str(doorkey / "llm.json"),
             str(doorkey / "oracle.ltlf"), *extra],
            capture_output=True, text=True, cwd=root, env={"PYTHONPATH": str(root)}, timeout=120,
        )
        assert done.returncode == 0, done.stderr
        assert json.loads(done.stderr.strip().splitlines()[-1]) == []
