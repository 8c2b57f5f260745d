"""Sweep files: parsing, the jobs they expand to, overrides and error messages."""

from __future__ import annotations

import json
import re

import pytest

from lgts.errors import InputError, UnknownNameError
from lgts.experiments.spec import load_sweep, parse_list, parse_seeds
from lgts.resources import specs_dir
from tests.experiments.sweep_helpers import write_sweep


def test_jobs_of_a_sweep(tmp_path):
    sweep = load_sweep(write_sweep(tmp_path))
    jobs = sweep.jobs()
    assert [j["id"] for j in jobs] == [
        "doorkey7/lgts-llm-seed0", "doorkey7/lgts-llm-seed1",
        "doorkey7/agts-oracle-seed0", "doorkey7/agts-oracle-seed1"]
    first = jobs[0]
    assert first["graph_kind"] == "llm" and jobs[2]["graph_kind"] == "oracle"
    config = first["config"]
    assert config["budget"] == 1536 and config["env_kwargs"] == {"size": 7}
    assert config["ppo_kwargs"] == {"n_steps": 64, "batch_size": 64, "n_epochs": 2}
    assert config["graph"] == str(tmp_path / "llm.json")
    assert first["graph"]["start"] == "At(OutsideRoom)"


def test_overrides_merge_and_command_line_replaces(tmp_path):
    extra = """
[overrides.agts]
budget = 9000
ppo_kwargs = { n_epochs = 3 }
"""
    path = write_sweep(tmp_path, extra=extra)
    sweep = load_sweep(path)
    agts = [j for j in sweep.jobs() if j["approach"] == "agts"][0]["config"]
    assert agts["budget"] == 9000
    assert agts["ppo_kwargs"] == {"n_steps": 64, "batch_size": 64, "n_epochs": 3}
    small = load_sweep(path, budget=100, seeds=[5], approaches=["agts"])
    jobs = small.jobs()
    assert [j["id"] for j in jobs] == ["doorkey7/agts-oracle-seed5"]
    assert jobs[0]["config"]["budget"] == 100  # --budget wins over the override


def test_each_approach_gets_its_own_teacher_unless_the_file_names_one(tmp_path):
    # TSCL's jobs run the learning-progress teacher, as `lgts train --approach tscl` does
    sweep = load_sweep(write_sweep(tmp_path, approaches=("lgts", "tscl", "lfs")))
    teachers = {j["approach"]: j["config"]["teacher"] for j in sweep.jobs()}
    assert teachers == {"lgts": "epsilon-greedy", "tscl": "progress", "lfs": "epsilon-greedy"}
    named = load_sweep(write_sweep(tmp_path / "named", approaches=("tscl",),
                                   extra='[overrides.tscl]\nteacher = "ucb"\n'))
    assert {j["config"]["teacher"] for j in named.jobs()} == {"ucb"}


def test_llm_graphs_with_the_same_stem_get_distinct_names(tmp_path):
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "llm.json").write_text(
            '{"format": "lgts.llm/1", "paths": [["At(OutsideRoom)", "Holding(Key_2)"]]}')
    sweep = load_sweep(write_sweep(tmp_path, approaches=("lgts",), seeds=(0,),
                                   llm_paths=["a/llm.json", "b/llm.json"]))
    assert [j["graph_name"] for j in sweep.jobs()] == ["a-llm", "b-llm"]


@pytest.mark.parametrize(("old", "new", "message"), [
    ("n_envs = 2", "n_env = 2", "[train]: unknown run setting 'n_env'; did you mean 'n_envs'?"),
    ("[train]", "[overrides.lgtss]\nbudget = 3\n[train]",
     "[overrides]: unknown approach 'lgtss'; did you mean 'lgts'?"),
    ("[train]", "[overrides.lgts]\nseed = 3\n[train]", "unknown run setting 'seed'"),
    ("[train]", "[axis]\nlabel = 'x'\n[train]", "[axis]: unknown key 'label'"),
    ("budget = 1536", "bugdet = 1536", "unknown key 'bugdet'; did you mean 'budget'?"),
    ('name = "doorkey7"', 'name = "doorkey7"\nenvs = 1',
     "settings[1]: unknown setting key 'envs'; did you mean 'env'?"),
], ids=["train-key", "approach", "fixed-field", "axis-key", "top-key", "setting-key"])
def test_unknown_names(tmp_path, old, new, message):
    path = write_sweep(tmp_path)
    path.write_text(path.read_text().replace(old, new, 1))
    with pytest.raises(UnknownNameError, match=re.escape(message)):
        load_sweep(path)


def test_bad_values(tmp_path):
    path = write_sweep(tmp_path)
    with pytest.raises(UnknownNameError, match="unknown approach 'lgs'; did you mean 'lgts'"):
        load_sweep(path, approaches=["lgs"])
    with pytest.raises(InputError, match=r"seed must be an integer in \[0, 4294967295\], got -1"):
        load_sweep(path, seeds=[-1])
    text = path.read_text()
    path.write_text(text.replace('llm = ["llm.json"]', 'llm = ["missing.json"]'))
    with pytest.raises(InputError, match="missing.json: no such file"):
        load_sweep(path)
    path.write_text(text.replace("n_envs = 2", "n_envs = 0"))
    with pytest.raises(InputError, match="approach 'lgts'.*n_envs must be an integer >= 1"):
        load_sweep(path)
    path.write_text(text.replace("budget = 1536", "budget = = 3"))
    with pytest.raises(InputError, match=r"tiny.toml: invalid TOML: .*line 3, column 10"):
        load_sweep(path)


@pytest.mark.parametrize(("old", "new", "message"), [
    ("ppo_kwargs = { n_steps = 64, batch_size = 64, n_epochs = 2 }", "ppo_kwargs = 'x'",
     "tiny.toml: [train] ppo_kwargs must be a table, got 'x'"),
    ("[train]", "[overrides.lgts]\nteacher_config = 5\n[train]",
     "tiny.toml: [overrides.lgts] teacher_config must be a table, got 5"),
    ("seeds = [0, 1]", "seeds = [99999999999]",
     "tiny.toml: seed must be an integer in [0, 4294967295], got 99999999999"),
    ('name = "doorkey7"', 'name = ".."', "name '..' must use only letters"),
    ('name = "doorkey7"', 'name = "."', "name '.' must use only letters"),
    ('llm = ["llm.json"]', 'llm = ["llm.json", "./llm.json"]', "llm lists ./llm.json twice"),
    ('llm = ["llm.json"]', 'llm = ["llm.json"]\naxis = nan', "axis must be a finite number"),
    ("[train]", "[train]\nteacher = 'epsilon-gredy'",
     "unknown teacher strategy 'epsilon-gredy'; did you mean 'epsilon-greedy'?"),
], ids=["train-table", "override-table", "seed-range", "name-dotdot", "name-dot",
        "llm-twice", "axis-nan", "teacher"])
def test_bad_values_of_the_file(tmp_path, old, new, message):
    path = write_sweep(tmp_path)
    assert old in path.read_text()
    path.write_text(path.read_text().replace(old, new, 1))
    with pytest.raises(InputError, match=re.escape(message)):
        load_sweep(path)


def test_a_graph_that_does_not_load_names_the_sweep_and_setting(tmp_path):
    path = write_sweep(tmp_path)
    path.write_text(path.read_text().replace('llm = ["llm.json"]',
                                             'llm = ["llm.json"]\ndomain = "doorkee"'))
    with pytest.raises(InputError, match=re.escape(
            f"{path}: setting 'doorkey7': unknown domain 'doorkee'; did you mean 'doorkey'?")):
        load_sweep(path).jobs()


def test_an_approach_needs_its_graph(tmp_path):
    path = write_sweep(tmp_path)
    path.write_text(path.read_text().replace('llm = ["llm.json"]', ""))
    with pytest.raises(InputError, match="setting 'doorkey7' has no 'llm' graph, which "
                                         "approach 'lgts' reads"):
        load_sweep(path).jobs()
    assert len(load_sweep(path, approaches=["agts"]).jobs()) == 2


def test_lists():
    assert parse_seeds("3") == [3]
    assert parse_seeds("0-2, 9") == [0, 1, 2, 9]
    with pytest.raises(InputError, match="empty range '4-2'"):
        parse_seeds("4-2")
    with pytest.raises(InputError, match="got 'x'"):
        parse_seeds("x")
    with pytest.raises(InputError, match="comma-separated"):
        parse_list("lgts,,agts", "--approaches")
    with pytest.raises(InputError, match="seeds are at most 4294967295, got '0-99999999999'"):
        parse_seeds("0-99999999999")  # refused before the range is expanded
    with pytest.raises(InputError, match="more than 10,000 seeds"):
        parse_seeds("0-5000,6000-12000")


def test_settings_keeps_the_named_settings_in_file_order(tmp_path):
    second = ('[[settings]]\nname = "doorkey8"\nenv = "LgTS-DoorKey-v0"\n'
              'env_kwargs = { size = 8 }\noracle = '
              + json.dumps(str(specs_dir() / "doorkey" / "oracle.ltlf")) + "\n")
    path = write_sweep(tmp_path, approaches=("agts",))
    path.write_text(path.read_text() + second)
    assert [s.name for s in load_sweep(path).settings] == ["doorkey7", "doorkey8"]
    chosen = load_sweep(path, settings=["doorkey8", "doorkey7"])
    assert [s.name for s in chosen.settings] == ["doorkey7", "doorkey8"]
    only = load_sweep(path, settings=["doorkey8"])
    assert [j["id"] for j in only.jobs()] == ["doorkey8/agts-oracle-seed0",
                                              "doorkey8/agts-oracle-seed1"]
    with pytest.raises(UnknownNameError, match=re.escape(
            "tiny.toml: --settings: unknown setting 'doorkey9'; did you mean 'doorkey8'?")):
        load_sweep(path, settings=["doorkey9"])
    with pytest.raises(InputError, match="--settings: settings repeat: doorkey7, doorkey7"):
        load_sweep(path, settings=["doorkey7", "doorkey7"])


def test_an_override_of_an_approach_the_file_does_not_list(tmp_path):
    path = write_sweep(tmp_path, extra="[overrides.tscl]\nbudget = 3\n")
    with pytest.raises(InputError, match=re.escape(
            "tiny.toml: [overrides.tscl]: approach 'tscl' is not in the file's approaches "
            "(lgts, agts)")):
        load_sweep(path)
    # an approach the file lists but --approaches leaves out keeps its override
    listed = write_sweep(tmp_path / "listed", extra="[overrides.agts]\nbudget = 3\n")
    assert load_sweep(listed, approaches=["lgts"]).approaches == ("lgts",)


@pytest.mark.parametrize(("old", "new", "message"), [
    ('llm = ["llm.json"]', 'llm = ["ORACLE"]',
     "setting 'doorkey7': llm ORACLE: an LTLf spec, not an LLM answer (an llm.json)"),
    ("oracle = ORACLE", 'oracle = "llm.json"',
     "setting 'doorkey7': oracle llm.json: an LLM answer (a .json file), not an LTLf spec"),
    ('llm = ["llm.json"]', 'llm = ["."]', "setting 'doorkey7': llm .: a folder, not a file"),
    ("oracle = ORACLE", 'oracle = "."', "setting 'doorkey7': oracle .: a folder, not a file"),
], ids=["llm-is-a-spec", "oracle-is-an-answer", "llm-folder", "oracle-folder"])
def test_graph_files_of_the_wrong_kind(tmp_path, old, new, message):
    path = write_sweep(tmp_path)
    oracle = json.dumps(str(specs_dir() / "doorkey" / "oracle.ltlf"))
    text = path.read_text().replace("oracle = " + oracle, "oracle = ORACLE")
    path.write_text(text.replace(old, new.replace("ORACLE", oracle.strip('"')), 1)
                    .replace("oracle = ORACLE", "oracle = " + oracle))
    with pytest.raises(InputError, match=re.escape(message.replace("ORACLE", oracle.strip('"')))):
        load_sweep(path)


def test_an_oracle_no_job_reads_still_names_the_setting(tmp_path):
    spec = tmp_path / "broken.ltlf"
    spec.write_text("F(a &&& b)\n")
    path = write_sweep(tmp_path, approaches=("lgts",))
    oracle = json.dumps(str(specs_dir() / "doorkey" / "oracle.ltlf"))
    path.write_text(path.read_text().replace(oracle, json.dumps(str(spec))))
    sweep = load_sweep(path)
    assert len(sweep.jobs()) == 2  # no job reads the oracle; the report does
    with pytest.raises(InputError, match=re.escape(f"{path}: setting 'doorkey7': {spec}:1:")):
        sweep.oracle_graphs()
