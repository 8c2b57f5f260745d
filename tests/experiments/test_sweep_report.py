"""Aggregation, tables and figures of lgts report, on run directories written by hand."""

from __future__ import annotations

import csv
import io
import json
import math
import re
import subprocess
import sys

import pytest

from lgts import cli as lgts_cli
from lgts.errors import InputError
from lgts.experiments.aggregate import Stat, collect, success_curve, summarise
from lgts.experiments.tables import render
from lgts.loading import load_graph
from lgts.resources import specs_dir
from tests.experiments.sweep_helpers import fake_run

LLM = load_graph(specs_dir() / "doorkey" / "llm.json").graph.to_json()
ORACLE = load_graph(specs_dir() / "doorkey" / "oracle.ltlf").graph.to_json()
K2, DOOR, GOAL = "Holding(Key_2)", "Unlocked(Door)", "At(Green_Goal)"
START = "At(OutsideRoom)"


@pytest.fixture
def runs(tmp_path):
    """Two settings of loose run directories: LgTS with spec success, AgTS without."""
    root = tmp_path / "runs"
    curve = [(1000, START, K2, 0.5), (2000, START, K2, 1.0), (3000, K2, DOOR, 0.8),
             (4000, DOOR, GOAL, 0.5)]
    for seed, (n, s) in enumerate([(4000, 0.9), (6000, 1.0)]):
        fake_run(root / f"lgts-{seed}", approach="lgts", seed=seed, interactions=n, success=s,
                 converged=True, graph=LLM, spec=s - 0.1, curves=curve)
    for seed in range(3):
        fake_run(root / f"agts-{seed}", approach="agts", seed=seed, interactions=10000,
                 success=0.0, converged=False, graph=ORACLE, graph_path="oracle.ltlf")
    fake_run(root / "big" / "lgts-0", approach="lgts", seed=0, interactions=7, success=1.0,
             converged=True, graph=LLM, env_kwargs={"size": 10})
    # the environment's defaults spelled out: the same setting
    fake_run(root / "big" / "lgts-1", approach="lgts", seed=1, interactions=7, success=1.0,
             converged=True, graph=LLM, env_kwargs={"size": 10, "max_steps": None})
    fake_run(root / "long" / "lgts-0", approach="lgts", seed=0, interactions=9, success=1.0,
             converged=True, graph=LLM, env_kwargs={"size": 10, "max_steps": 50})
    return root


def test_tables_of_loose_runs(runs):
    summaries = summarise(collect(runs))
    # size 10 and no max_steps are the defaults: those runs group under the bare id
    assert [s.setting.name for s in summaries] == ["LgTS-DoorKey-v0 size=7", "LgTS-DoorKey-v0",
                                                   "LgTS-DoorKey-v0 max_steps=50"]
    assert summaries[1].setting.env_kwargs == {} and summaries[1].rows[0].trials == 2
    small = summaries[0]
    lgts, agts = small.rows
    assert (lgts.approach, lgts.trials, lgts.reached) == ("lgts", 2, 2)
    assert lgts.interactions == Stat(5000.0, math.sqrt(2e6), 2)
    assert lgts.spec_success.n == 2 and lgts.spec_success.mean == pytest.approx(0.85)
    assert agts.spec_success == Stat(None, None, 0)  # optional in result.json
    assert agts.interactions == Stat(10000.0, 0.0, 3)
    assert small.ged is not None and small.ged.values == {"llm": 2.0} and small.ged.exact
    assert lgts.p_interactions is None
    assert agts.p_interactions is None  # agts never reached the goal: only budgets
    assert summaries[1].ged is None  # no oracle graph among its runs
    md = render(summaries, "md")
    assert "| lgts | 5,000 ± 1,414 | 0.95 ± 0.07 | 0.85 ± 0.07 | 2/2 | 2 | 10s |" in md
    assert "| agts | 10,000 ± 0 | 0.00 ± 0.00 | – | 0/3 | 3 | 10s |" in md
    assert "Graph edit distance, LLM graphs to the oracle graph: 2.00 over 1 graph(s)." in md
    assert "Welch's" not in md
    assert "| lgts | 7 ± 0 | 1.00 ± 0.00 | – | 2/2 | 2 | 10s |" in md
    assert "| lgts | 9 | 1.00 | – | 1/1 | 1 | 10s |" in md  # one trial: no SD
    tex = render(summaries, "latex")
    assert "\\toprule" in tex and "\\bottomrule" in tex
    assert "lgts & $(5.00 \\pm 1.41) \\times 10^{3}$ & $0.95 \\pm 0.07$ & $0.85 \\pm 0.07$ & 2" \
        in tex
    rows = render(summaries, "csv").splitlines()
    assert rows[0].startswith("setting,env,axis,approach,trials,reached,interactions_mean")
    assert rows[1].startswith("LgTS-DoorKey-v0 size=7,LgTS-DoorKey-v0,,lgts,2,2,5000,")
    assert rows[0].endswith(",p_interactions_vs_lgts,wall_s_min,wall_s_max,unfinished")
    assert rows[1].endswith(",,10,10,0")


def test_welch_test_against_lgts(tmp_path):
    for seed, n in enumerate([4000, 6000]):
        fake_run(tmp_path / f"lgts-{seed}", approach="lgts", seed=seed, interactions=n,
                 success=1.0, converged=True, graph=LLM)
    for seed in range(3):  # one of them reached the goal at its budget
        fake_run(tmp_path / f"agts-{seed}", approach="agts", seed=seed, interactions=10000,
                 success=1.0, converged=seed == 0, graph=ORACLE, graph_path="oracle.ltlf")
    fake_run(tmp_path / "tscl-0", approach="tscl", seed=0, interactions=3000, success=1.0,
             converged=True, graph=ORACLE, graph_path="oracle.ltlf")
    (summary,) = summarise(collect(tmp_path))
    lgts, agts, tscl = summary.rows
    # t = 5000 / 1000 on 1 degree of freedom (agts does not vary), whose t distribution is
    # Cauchy's
    assert agts.p_interactions == pytest.approx(1 - 2 * math.atan(5) / math.pi)
    assert lgts.p_interactions is None and tscl.p_interactions is None  # one trial
    md = render([summary], "md")
    assert "Welch's t-test of the interactions against lgts (two-sided p): agts 0.13.\n" in md
    rows = list(csv.DictReader(io.StringIO(render([summary], "csv"))))
    assert float(rows[1]["p_interactions_vs_lgts"]) == pytest.approx(agts.p_interactions)
    assert rows[2]["p_interactions_vs_lgts"] == ""
    assert "agts 0.13." in render([summary], "latex")


def test_the_wall_clock_of_a_run_is_its_least_to_its_most(tmp_path):
    for seed, wall in enumerate([468.2, 2614.0, None]):  # None: a run that does not say
        fake_run(tmp_path / f"lgts-{seed}", approach="lgts", seed=seed, interactions=1000,
                 success=1.0, converged=True, graph=LLM, wall=wall)
    fake_run(tmp_path / "agts-0", approach="agts", seed=0, interactions=1000, success=1.0,
             converged=True, graph=ORACLE, graph_path="oracle.ltlf", wall=4785.4)
    fake_run(tmp_path / "tscl-0", approach="tscl", seed=0, interactions=1000, success=1.0,
             converged=True, graph=ORACLE, graph_path="oracle.ltlf", wall=None)
    (summary,) = summarise(collect(tmp_path))
    lgts, agts, tscl = summary.rows
    assert lgts.wall_range == (468.2, 2614.0) and lgts.wall_s.n == 2
    assert agts.wall_range == (4785.4, 4785.4) and tscl.wall_range is None
    md = render([summary], "md")
    assert "| 3/3 | 3 | 7m48s–43m34s |" in md
    assert "| 1/1 | 1 | 1h19m45s |" in md and "| 1/1 | 1 | – |" in md
    rows = list(csv.DictReader(io.StringIO(render([summary], "csv"))))
    assert [(r["wall_s_min"], r["wall_s_max"]) for r in rows] == [
        ("468.2", "2614"), ("4785.4", "4785.4"), ("", "")]


def test_loose_llm_graphs_of_the_same_file_name_are_all_measured(runs):
    # every shipped answer is called llm.json: two different graphs are two values
    synonyms = load_graph(specs_dir() / "doorkey_synonyms" / "llm.json").graph.to_json()
    assert synonyms != LLM
    fake_run(runs / "synonyms" / "lgts-0", approach="lgts", seed=0, interactions=5000,
             success=1.0, converged=True, graph=synonyms)
    small = summarise(collect(runs))[0]
    assert small.setting.name == "LgTS-DoorKey-v0 size=7"
    assert small.ged is not None and small.ged.stat.n == 2
    assert small.ged.values["llm"] == 2.0 and set(small.ged.values) == {"llm", "llm (2)"}


def test_success_curve_is_the_best_chain(runs):
    run = next(r for r in collect(runs).settings[0].runs if r.approach == "lgts")
    # the chain Key_2 -> Door -> Goal: 1.0 * 0.8 * 0.5 once the last edge has a rate
    assert success_curve(run) == [(0, 0.0), (1000, 0.0), (2000, 0.0), (3000, 0.0),
                                  (4000, 0.4)]


def test_report_writes_figures_and_sweep_settings(tmp_path, runs, capsys):
    pytest.importorskip("matplotlib", reason="needs matplotlib (the plot extra)")
    out = tmp_path / "report"
    assert lgts_cli.main(["report", str(runs), "-o", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert "![LgTS-DoorKey-v0 size=7](success-LgTS-DoorKey-v0_size_7.png)" in text
    png = out / "success-LgTS-DoorKey-v0_size_7.png"
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert lgts_cli.main(["report", str(runs), "-o", str(out), "--format", "latex"]) == 0
    assert (out / "report.tex").read_text().count("\\begin{table}") == 3  # one a setting


def test_report_reads_sweep_json_with_an_axis(tmp_path):
    pytest.importorskip("matplotlib", reason="needs matplotlib (the plot extra)")
    root = tmp_path / "sweep"
    jobs, settings = [], {}
    for size, n in ((7, 1000), (8, 3000)):
        name = f"size{size}"
        settings[name] = {"name": name, "env": "LgTS-DoorKey-v0", "env_kwargs": {"size": size},
                          "axis": size, "oracle_graph": ORACLE}
        for seed in (0, 1):
            d = f"{name}/lgts-llm-seed{seed}"
            fake_run(root / d, approach="lgts", seed=seed, interactions=n + seed, success=1.0,
                     converged=True, graph=LLM, curves=[(n, START, K2, 1.0)])
            jobs.append({"id": d, "dir": d, "setting": name, "approach": "lgts",
                         "graph": "llm", "graph_kind": "llm", "seed": seed, "status": "done"})
    jobs.append({"id": "size8/agts-oracle-seed0", "dir": "size8/agts-oracle-seed0",
                 "setting": "size8", "approach": "agts", "graph": "oracle",
                 "graph_kind": "oracle", "seed": 0, "status": "failed"})
    (root / "sweep.json").write_text(json.dumps({"format": "lgts.sweep/1", "axis": "grid size",
                                                 "settings": settings, "jobs": jobs}))
    collection = collect(root)
    assert collection.axis == "grid size"
    assert [s.axis for s in collection.settings] == [7, 8]
    assert collection.settings[1].unfinished == ["size8/agts-oracle-seed0"]
    out = tmp_path / "report"
    assert lgts_cli.main(["report", str(root), "-o", str(out)]) == 0
    assert (out / "axis.png").read_bytes()[:4] == b"\x89PNG"
    text = (out / "report.md").read_text()
    assert "![sweep](axis.png)" in text
    assert "Not finished: 1 job(s) (size8/agts-oracle-seed0)." in text
    assert "| lgts | 3,000 ± 1 |" in text
    # every format, and the edge tables, say so
    assert lgts_cli.main(["report", str(root), "-o", str(out), "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO((out / "report.csv").read_text())))
    assert [(r["setting"], r["unfinished"]) for r in rows] == [("size7", "0"), ("size8", "1")]
    assert lgts_cli.main(["report", str(root), "-o", str(out), "--format", "latex"]) == 0
    assert "Not finished: 1 job(s) (size8/agts-oracle-seed0).}" in (out / "report.tex").read_text()
    for fmt, file in (("md", "edges.md"), ("latex", "edges.tex")):
        assert lgts_cli.main(["report", str(root), "--edges", "-o", str(out), "--format",
                              fmt]) == 0
        assert "Not finished: 1 job(s) (size8/agts-oracle-seed0)." in (out / file).read_text()


def test_loose_runs_without_a_result_are_not_finished(runs, capsys):
    # a run still training beside finished ones: listed in its setting, in no table row
    run = runs / "big" / "lgts-2"
    fake_run(run, approach="lgts", seed=2, interactions=7, success=1.0, converged=False,
             graph=LLM, env_kwargs={"size": 10})
    (run / "result.json").unlink()
    other = runs / "notes"  # a run.json that is not an lgts run's: not a run
    other.mkdir()
    (other / "run.json").write_text('{"tool": "elsewhere"}')
    (runs / "notes2").mkdir()
    (runs / "notes2" / "run.json").write_text("not json")
    setting = next(s for s in collect(runs).settings if s.name == "LgTS-DoorKey-v0")
    assert setting.unfinished == ["big/lgts-2"] and len(setting.runs) == 2
    assert all(not s.name.startswith("?") for s in collect(runs).settings)
    # a setting of which nothing has finished still has its line in the CSV
    lone = runs / "long" / "lgts-0"
    (lone / "result.json").unlink()
    rows = list(csv.DictReader(io.StringIO(render(summarise(collect(runs)), "csv"))))
    assert ("LgTS-DoorKey-v0 max_steps=50", "", "1") in \
        [(r["setting"], r["approach"], r["unfinished"]) for r in rows]
    # one run's folder that has not finished: said so, not "no runs"
    assert lgts_cli.main(["report", str(run)]) == 2
    err = capsys.readouterr().err
    assert f"{run}: the run has not finished (no result.json); finish it with lgts train " \
           f"--resume {run}" in err and "Traceback" not in err


def test_report_errors(tmp_path, capsys):
    assert lgts_cli.main(["report", str(tmp_path)]) == 2
    assert "no runs (no result.json) and no sweep.json below it" in capsys.readouterr().err
    assert lgts_cli.main(["report", str(tmp_path / "nope")]) == 2
    assert "nope: not a folder" in capsys.readouterr().err
    with pytest.raises(InputError, match="not a folder"):
        collect(tmp_path / "nope")


def test_report_output_that_is_a_file(tmp_path, runs, capsys):
    target = tmp_path / "report.md"
    target.write_text("kept")
    assert lgts_cli.main(["report", str(runs), "-o", str(target)]) == 2
    err = capsys.readouterr().err
    assert f"{target}: not a folder (-o names the folder" in err and len(err.splitlines()) == 1
    assert target.read_text() == "kept"


def test_report_imports_no_torch(runs):
    code = ("import sys; from lgts.cli import main;"
            f"assert main(['report', {str(runs)!r}, '--format', 'csv']) == 0;"
            "bad = [m for m in ('torch', 'stable_baselines3') if m in sys.modules];"
            "assert not bad, bad")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr


def test_a_single_policy_run_curve_is_its_own_success():
    from pathlib import Path

    from lgts.experiments.aggregate import Run, success_curve

    graph = {"nodes": [{"name": "s"}, {"name": "k"}, {"name": "g"}], "start": "s", "goal": "g",
             "edges": [{"src": "s", "dst": "k"}, {"src": "k", "dst": "g"}]}
    rows = [{"interactions": 10, "src": "s", "dst": "g", "success_rate": 0.3},
            {"interactions": 20, "src": "s", "dst": "g", "success_rate": 0.9}]
    run = Run(Path("."), "x", "agrs", "oracle", "oracle", 0, {}, curves=rows, graph=graph)
    assert success_curve(run) == [(0, 0.0), (10, 0.3), (20, 0.9)]
    # TSCL's appendix tasks: the start-to-k task is an edge of the graph, the k-to-g one is
    # not, and the target task's rate holds between its steps (no chain of one policy)
    appendix = [{"interactions": 10, "src": "s", "dst": "k", "success_rate": 0.8},
                {"interactions": 20, "src": "s", "dst": "g", "success_rate": 0.4},
                {"interactions": 30, "src": "s", "dst": "k", "success_rate": 0.9},
                {"interactions": 40, "src": "s", "dst": "g", "success_rate": 0.5}]
    run = Run(Path("."), "x", "tscl", "oracle", "oracle", 0, {}, curves=appendix, graph=graph)
    assert success_curve(run) == [(0, 0.0), (10, 0.0), (20, 0.4), (30, 0.4), (40, 0.5)]


def _edit_json(path, change):
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("damage,message", [
    (lambda d: (d / "result.json").write_text("[1]"),
     r"result\.json: damaged or hand-edited result file: expected a JSON object, got list"),
    (lambda d: _edit_json(d / "result.json", lambda r: r.pop("interactions")),
     r"result\.json: interactions must be an integer >= 0, got None"),
    (lambda d: _edit_json(d / "result.json", lambda r: r.update(success_rate="high")),
     r"result\.json: success_rate must be a finite number in \[0, 1\], got 'high'"),
    (lambda d: _edit_json(d / "result.json", lambda r: r.update(converged="yes")),
     r"result\.json: converged must be true or false, got 'yes'"),
    (lambda d: (d / "stats.json").write_text("[]"),
     r"stats\.json: damaged or hand-edited stats file: expected a JSON object, got list"),
    (lambda d: _edit_json(d / "stats.json", lambda s: s.update(wall_s="x")),
     r"stats\.json: wall_s must be a finite number >= 0, got 'x'"),
    (lambda d: (d / "run.json").write_text("[]"),
     r"run\.json: damaged or hand-edited run file: expected a JSON object, got list"),
    (lambda d: _edit_json(d / "run.json", lambda r: r["config"].update(env=5)),
     r"run\.json: env must be a string, got 5"),
    (lambda d: _edit_json(d / "run.json", lambda r: r["config"].update(env_kwargs=[1])),
     r"run\.json: env_kwargs must be a table, got \[1\]"),
    (lambda d: (d / "curves.csv").write_text("step,interactions\n1,2\n"),
     r"curves\.csv: line 1: missing the column\(s\) edge, src"),
    (lambda d: (d / "curves.csv").write_text(
        (d / "curves.csv").read_text().replace(",1000,", ",abc,", 1)),
     r"curves\.csv:2: damaged or hand-edited curves row \(ValueError"),
    (lambda d: (d / "curves.csv").write_bytes(b"\xff\xfe"),
     r"curves\.csv: not a UTF-8 text file"),
    (lambda d: _edit_json(d / "run.json", lambda r: r["graph"].update(nodes=3)),
     r"run\.json: key 'graph': not a sub-goal graph: a value of the wrong type"),
    (lambda d: _edit_json(d / "run.json", lambda r: r["graph"]["edges"][0].pop("dst")),
     r"run\.json: key 'graph': not a sub-goal graph: missing key 'dst'"),
    (lambda d: (d / "curves.csv").write_text(
        (d / "curves.csv").read_text().rstrip("\n").rsplit(",", 3)[0] + "\n"),
     r"curves\.csv:2: too few columns"),
], ids=["result-list", "result-no-interactions", "result-rate-text", "result-converged-text",
        "stats-list", "stats-wall-text", "run-list", "run-env-int", "run-env-kwargs-list",
        "curves-no-columns", "curves-text", "curves-binary", "run-graph-nodes",
        "run-graph-edge", "curves-truncated"])
def test_report_names_the_damaged_file(tmp_path, capsys, damage, message):
    run = fake_run(tmp_path / "runs" / "lgts-0", approach="lgts", seed=0, interactions=4000,
                   success=0.9, converged=True, graph=LLM, curves=[(1000, START, K2, 0.5)])
    damage(run)
    assert lgts_cli.main(["report", str(tmp_path / "runs")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "unexpected" not in err, err
    assert re.search(message, err), err


@pytest.mark.parametrize("change,message", [
    (lambda s: s.update(jobs="x"), "'jobs' must be a list of jobs"),
    (lambda s: s["jobs"][0].pop("dir"), "job 'a': 'dir' must be a string"),
    (lambda s: s["jobs"][0].update(seed="0"), "job 'a': seed must be an integer >= 0, got '0'"),
    (lambda s: s.update(settings="x"), "'settings' must be a table of settings"),
    (lambda s: s["jobs"][0].update(dir="../../elsewhere"),
     "job 'a': 'dir' must be a folder inside the sweep's, got '../../elsewhere'"),
    (lambda s: s.update(axis=3), "'axis' must be the axis' name, got 3"),
    (lambda s: s["settings"]["s"].update(axis="x"),
     "setting 's': axis must be a finite number, got 'x'"),
    (lambda s: s["settings"]["s"].update(axis=True),
     "setting 's': axis must be a finite number, got True"),
    (lambda s: s["settings"]["s"].update(env=3), "setting 's': env must be a string, got 3"),
    (lambda s: s["settings"]["s"].update(env_kwargs=3),
     "setting 's': env_kwargs must be a table, got 3"),
    (lambda s: s["settings"]["s"].update(oracle_graph={"nodes": 1}),
     "setting 's': oracle_graph: not a sub-goal graph"),
], ids=["jobs-text", "job-without-dir", "job-seed-text", "settings-list", "job-dir-outside",
        "axis-name", "axis-text", "axis-bool", "env-int", "env-kwargs-int", "oracle-graph"])
def test_report_names_a_damaged_sweep_json(tmp_path, capsys, change, message):
    sweep = {"format": "lgts.sweep/1", "settings": {"s": {"env": "LgTS-DoorKey-v0"}},
             "jobs": [{"id": "a", "dir": "s/a", "setting": "s", "approach": "lgts",
                       "graph": "llm", "graph_kind": "llm", "seed": 0}]}
    change(sweep)
    (tmp_path / "sweep.json").write_text(json.dumps(sweep))
    assert lgts_cli.main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"sweep.json: {message}" in err and len(err.splitlines()) == 1, err
