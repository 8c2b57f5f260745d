"""``lgts report --edges``: where each run's interactions went, edge by edge."""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import pytest

from lgts import cli as lgts_cli
from lgts.experiments.aggregate import collect
from lgts.experiments.edges import TRAINED, edge_rows, edge_table, render_edges
from lgts.loading import load_graph
from lgts.resources import specs_dir
from tests.experiments.sweep_helpers import fake_run

RESULTS = Path(__file__).resolve().parents[2] / "experiments" / "results"
LLM = load_graph(specs_dir() / "doorkey" / "llm.json").graph.to_json()
START, K2, DOOR, GOAL = "At(OutsideRoom)", "Holding(Key_2)", "Unlocked(Door)", "At(Green_Goal)"
K1 = "Holding(Key_1)"


def _lgts_run(directory: Path) -> Path:
    """An LgTS run: Key_2 learned, the door edge active, Key_1 discarded, the goal untried."""
    curves = [(1000, START, K2, 0.5), (2000, START, K2, 0.95), (3000, START, K1, 0.0),
              (4000, K2, DOOR, 0.6), (5000, K2, DOOR, 0.4)]
    run = fake_run(directory, approach="lgts", seed=3, interactions=5000, success=0.0,
                   converged=False, graph=LLM, curves=curves)
    result = json.loads((run / "result.json").read_text())
    result["edges"] = [
        {"src": START, "dst": K2, "status": "learned", "interactions": 2000,
         "converged_at": 2000},
        {"src": START, "dst": K1, "status": "discarded", "interactions": 1000,
         "converged_at": None},
        {"src": K2, "dst": DOOR, "status": "active", "interactions": 2000, "converged_at": None},
        {"src": DOOR, "dst": GOAL, "status": "inactive", "interactions": 0,
         "converged_at": None},
    ]
    (run / "result.json").write_text(json.dumps(result))
    stats = {"wall_s": 3.0, "edges": [
        {"src": START, "dst": K2, "episodes": 40, "successes": 30, "chain_attempts": 0,
         "chain_failures": 0},
        {"src": START, "dst": K1, "episodes": 8, "successes": 0},
        {"src": K2, "dst": DOOR, "episodes": 20, "successes": 10, "chain_attempts": 25,
         "chain_failures": 5},
    ]}
    (run / "stats.json").write_text(json.dumps(stats))
    # fake_run writes each row's edge interactions as the run's; make them the edge's own
    text = (run / "curves.csv").read_text().splitlines()
    own = [1000, 2000, 1000, 1000, 2000]
    rows = [text[0]] + [",".join(line.split(",")[:5] + [str(n)] + line.split(",")[6:])
                        for line, n in zip(text[1:], own, strict=True)]
    (run / "curves.csv").write_text("\n".join(rows) + "\n")
    return run


def _one_policy_run(directory: Path, seed: int, curves, goal: tuple[int, int],
                    tasks: dict[str, tuple[int, int]]) -> Path:
    """A TSCL run: one start-to-goal edge in result.json, ``tasks`` name -> (episodes,
    successes) in stats.json, ``goal`` the goal tasks' episodes and successes."""
    interactions = curves[-1][0]
    run = fake_run(directory, approach="tscl", seed=seed, interactions=interactions,
                   success=0.0, converged=False, graph=LLM, curves=curves,
                   graph_path="oracle.ltlf")
    result = json.loads((run / "result.json").read_text())
    result["edges"] = [{"src": START, "dst": GOAL, "status": "active",
                        "interactions": interactions, "converged_at": None}]
    (run / "result.json").write_text(json.dumps(result))
    (run / "stats.json").write_text(json.dumps({"wall_s": 2.0, "edges": [
        {"src": START, "dst": GOAL, "episodes": goal[0], "successes": goal[1]}], "tasks": [
        {"task": name, "episodes": n, "successes": k} for name, (n, k) in tasks.items()]}))
    return run


def _tscl_run(directory: Path) -> Path:
    """A single policy trained on the oracle graph's edge tasks."""
    curves = [(1000, START, K2, 0.2), (2000, START, K2, 0.9), (3000, K2, DOOR, 0.1)]
    return _one_policy_run(directory, 0, curves, (5, 0), {f"{START} -> {K2}": (50, 40),
                                                          f"{K2} -> {DOOR}": (9, 1)})


def _tscl_appendix_run(directory: Path) -> Path:
    """TSCL's appendix task set: tasks named by their node, and the target task."""
    curves = [(1000, START, K2, 0.2, K2), (2000, START, GOAL, 0.0, "target"),
              (3000, START, K2, 0.7, K2), (4000, START, GOAL, 0.25, "target"),
              (5000, START, DOOR, 0.1, DOOR)]
    return _one_policy_run(directory, 1, curves, (6, 1), {K2: (50, 20), DOOR: (7, 1),
                                                          "target": (6, 1)})


def _rows(directory: Path):
    setting, = edge_table(collect(directory))
    entry, = setting.runs
    return {(r.src, r.dst): r for r in entry.rows}


def test_an_edge_chain_run_has_one_row_per_graph_edge(tmp_path):
    rows = _rows(_lgts_run(tmp_path / "lgts-3"))
    assert list(rows) == [(START, K2), (START, K1), (K2, DOOR), (DOOR, GOAL)]
    key = rows[(START, K2)]
    assert (key.status, key.interactions, key.teacher_steps, key.episodes, key.successes,
            key.last_success, key.peak_success, key.learned_at) == \
        ("learned", 2000, 2, 40, 30, 0.95, 0.95, 2000)
    assert key.interaction_share == pytest.approx(0.4) and key.step_share == pytest.approx(0.4)
    door = rows[(K2, DOOR)]
    assert (door.status, door.last_success, door.peak_success, door.learned_at) == \
        ("active", 0.4, 0.6, None)
    assert (door.chain_attempts, door.chain_failures) == (25, 5)
    assert rows[(START, K1)].status == "discarded"
    assert rows[(START, K1)].chain_attempts is None  # not recorded
    goal = rows[(DOOR, GOAL)]
    assert (goal.teacher_steps, goal.episodes, goal.last_success) == (0, None, None)


def test_a_single_policy_curriculum_lists_its_tasks(tmp_path):
    rows = _rows(_tscl_run(tmp_path / "tscl-0"))
    assert [r.status for r in rows.values()] == ["active", TRAINED, TRAINED]
    whole = rows[(START, GOAL)]
    assert (whole.interactions, whole.teacher_steps, whole.episodes) == (3000, 0, 5)
    task = rows[(START, K2)]
    assert (task.interactions, task.episodes, task.successes, task.last_success) == \
        (2000, 50, 40, 0.9)
    assert rows[(K2, DOOR)].episodes == 9


def test_tscl_appendix_tasks_are_rows_of_their_own(tmp_path):
    # named by their node and 'target', not src -> dst: the target task, start to goal, is
    # not the result's start-to-goal edge, and each task finds its counts
    setting, = edge_table(collect(_tscl_appendix_run(tmp_path / "tscl-1")))
    entry, = setting.runs
    rows = {r.name: r for r in entry.rows}
    assert list(rows) == [f"{START} -> {GOAL}", K2, "target", DOOR]
    assert (rows[f"{START} -> {GOAL}"].teacher_steps, rows[f"{START} -> {GOAL}"].episodes) == \
        (0, 6)
    target = rows["target"]
    assert (target.status, target.src, target.dst, target.teacher_steps, target.episodes,
            target.successes, target.last_success) == (TRAINED, START, GOAL, 2, 6, 1, 0.25)
    assert (rows[K2].teacher_steps, rows[K2].episodes, rows[K2].peak_success) == (2, 50, 0.7)
    assert rows[DOOR].episodes == 7
    lines = list(csv.DictReader(io.StringIO(render_edges([setting], "csv"))))
    assert [line["task"] for line in lines] == list(rows)
    assert "| `target` | trained |" in render_edges([setting], "md")


def test_runs_are_ordered_by_approach_then_seed(tmp_path):
    _tscl_run(tmp_path / "a-tscl")
    _lgts_run(tmp_path / "z-lgts")
    setting, = edge_table(collect(tmp_path))
    assert [(e.run.approach, e.name) for e in setting.runs] == [("lgts", "z-lgts"),
                                                                ("tscl", "a-tscl")]


def test_the_three_formats(tmp_path):
    _lgts_run(tmp_path / "lgts-3")
    table = edge_table(collect(tmp_path))
    md = render_edges(table, "md", title="t")
    assert "### lgts seed 3 (lgts-3): 5,000 interactions, budget spent, 5 teacher steps" in md
    assert (f"| `{START} -> {K2}` | learned | 2,000 (40%) | 2 (40%) | 40 | 30 | 0 (0) | 0.95 "
            "| 0.95 | 2,000 |") in md
    assert f"| `{K2} -> {DOOR}` | active | 2,000 (40%) | 2 (40%) | 20 | 10 | 25 (5) |" in md
    assert f"| `{DOOR} -> {GOAL}` | inactive | 0 (0%) | 0 (0%) | – | – | – | – | – | – |" in md
    rows = list(csv.DictReader(io.StringIO(render_edges(table, "csv"))))
    assert len(rows) == 4
    assert {k: rows[0][k] for k in ("run", "approach", "seed", "status", "interactions",
                                    "interaction_share", "episodes", "learned_at")} == \
        {"run": "lgts-3", "approach": "lgts", "seed": "3", "status": "learned",
         "interactions": "2000", "interaction_share": "0.4", "episodes": "40",
         "learned_at": "2000"}
    assert rows[3]["last_success"] == "" and rows[3]["episodes"] == ""
    assert (rows[2]["chain_attempts"], rows[2]["chain_failures"]) == ("25", "5")
    tex = render_edges(table, "latex")
    assert "\\toprule" in tex and "\\bottomrule" in tex
    assert "At(OutsideRoom) -$>$ Holding(Key\\_2) & learned & 2,000 (40\\%)" in tex


def test_the_cli_prints_or_writes_edges_only(tmp_path, capsys):
    run = _lgts_run(tmp_path / "runs" / "lgts-3")
    assert lgts_cli.main(["report", str(run), "--edges", "--format", "csv"]) == 0
    assert capsys.readouterr().out.startswith("setting,run,approach,graph,seed,")
    out = tmp_path / "out"
    assert lgts_cli.main(["report", str(tmp_path / "runs"), "--edges", "-o", str(out)]) == 0
    assert f"wrote {out / 'edges.md'}" in capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == ["edges.md"]
    assert (out / "edges.md").read_text().startswith(f"# lgts report {tmp_path / 'runs'} --edges")


def _edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("damage,message", [
    (lambda d: _edit(d / "result.json", lambda r: r.update(edges={"a": 1})),
     r"result\.json: 'edges' must be a list of edges, got dict"),
    (lambda d: _edit(d / "result.json", lambda r: r["edges"][1].update(status="done")),
     r"result\.json: edges\[1\]: 'status' must be one of learned, discarded, active, "
     r"inactive, got 'done'"),
    (lambda d: _edit(d / "result.json", lambda r: r["edges"][0].update(interactions=-1)),
     r"result\.json: edges\[0\]: interactions must be an integer >= 0, got -1"),
    (lambda d: _edit(d / "result.json", lambda r: r["edges"][0].pop("dst")),
     r"result\.json: edges\[0\]: 'dst' must be a node name, got None"),
    (lambda d: _edit(d / "stats.json", lambda s: s["edges"][0].update(successes=41)),
     r"stats\.json: edges\[0\]: successes must be an integer in \[0, 40\], got 41"),
    (lambda d: _edit(d / "stats.json", lambda s: s["edges"][2].update(chain_failures=26)),
     r"stats\.json: edges\[2\]: chain_failures must be an integer in \[0, 25\], got 26"),
    (lambda d: _edit(d / "stats.json", lambda s: s.update(edges=[3])),
     r"stats\.json: edges\[0\] must be an edge"),
    (lambda d: _edit(d / "stats.json", lambda s: s.update(tasks=[{"task": 1}])),
     r"stats\.json: tasks\[0\] must be a task"),
], ids=["edges-table", "status-unknown", "interactions-negative", "edge-without-dst",
        "successes-above-episodes", "chain-failures-above-attempts", "stats-edge-number",
        "stats-task-name"])
def test_a_damaged_run_file_is_named(tmp_path, capsys, damage, message):
    run = _lgts_run(tmp_path / "lgts-3")
    damage(run)
    assert lgts_cli.main(["report", str(run), "--edges"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "unexpected" not in err, err
    assert re.search(message, err), err


# The shipped runs: the per-edge figures docs/results.md quotes.

def _shipped(name: str, run: str) -> dict[tuple[str, str], object]:
    from lgts.experiments.aggregate import _read_run

    directory = RESULTS / name / run
    result = json.loads((directory / "result.json").read_text())
    loaded = _read_run(directory, name, result["approach"], "g", "llm", result["seed"])
    return {(r.src, r.dst): r for r in edge_rows(loaded)}


def test_the_shipped_q4_runs_give_the_figures_the_docs_quote():
    lgts = _shipped("q4_search_rescue", "search_rescue/lgts-llm-seed0")
    learned = [(r.interactions, r.learned_at) for r in lgts.values() if r.status == "learned"]
    assert learned == [(514_048, 563_200), (276_627, 859_283), (409_540, 1_289_314),
                       (412_745, 1_713_198)]
    both = lgts[("Extinguished(Fire)", "Extinguished(Fire) & Rescued(Survivor_1)")]
    assert (both.status, both.interactions, round(both.last_success, 2)) == \
        ("active", 1_242_201, 0.33)
    tscl = _shipped("q4_search_rescue", "search_rescue/tscl-oracle-seed0")
    door = tscl[("Holding(Key)", "Unlocked(Door)")]
    assert (door.status, door.episodes, door.successes, door.last_success,
            round(door.peak_success, 2)) == (TRAINED, 390, 78, 0.07, 0.68)


def test_the_shipped_q2_runs_give_the_apple_edge_its_share():
    shares = []
    for seed in range(10):
        rows = _shipped("q2_distractors", f"doorkey_distractors/lgts-llm-seed{seed}")
        shares.append(rows[(START, "Holding(Apple)")].interaction_share)
    assert round(min(shares), 2) == 0.63 and round(max(shares), 2) == 0.86


def test_edges_import_no_torch(tmp_path):
    import subprocess
    import sys

    run = _lgts_run(tmp_path / "lgts-3")
    code = ("import sys; from lgts.cli import main;"
            f"assert main(['report', {str(run)!r}, '--edges', '--format', 'latex']) == 0;"
            "bad = [m for m in ('torch', 'stable_baselines3') if m in sys.modules];"
            "assert not bad, bad")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
