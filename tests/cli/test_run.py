"""``lgts run``: the main job end to end on a tiny budget, resume, bad input; help texts."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

import lgts
from lgts import cli as lgts_cli
from lgts.io import read_json, write_json
from lgts.resources import specs_dir
from tests.llm.fake_server import FakeOpenAI, answer

#: Enough to start training on a small grid; the goal is not reached (exit 1).
TINY = ["--env-kwargs", "size=7", "--budget", "2048", "--eval-episodes", "2",
        "--ppo", "n_steps=32", "batch_size=64", "n_epochs=1", "--no-progress"]
FILES = ("job.json", "llm.json", "comparison.json", "graphs.png", "curves.png", "report.md",
         "run/run.json", "run/result.json", "run/curves.csv")


def main(*args):
    return lgts_cli.main([str(a) for a in args])


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    """One finished tiny job of the doorkey domain, with what it printed."""
    out = tmp_path_factory.mktemp("job") / "doorkey"
    status = main("run", "doorkey", *TINY, "--out", out)
    return out, status


def test_run_writes_one_folder(job):
    out, status = job
    assert status == 1  # the budget is far too small to reach the goal
    for name in FILES:
        assert (out / name).is_file(), name
    assert (out / "graphs.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    comparison = read_json(out / "comparison.json")
    assert comparison["ged"] == 2 and comparison["language"]["relation"] == "superset"
    assert read_json(out / "job.json")["config"]["env"] == "LgTS-DoorKey-v0"
    llm = read_json(out / "llm.json")
    assert len(llm["paths"]) == 4
    result = read_json(out / "run" / "result.json")
    assert result["approach"] == "lgts" and not result["converged"]
    assert result["interactions"] >= 2048


def test_report_names_the_comparison_and_the_result(job):
    out, _ = job
    report = (out / "report.md").read_text()
    assert report.startswith("# lgts run doorkey")
    assert "graph edit distance: 2 (proven optimal)" in report
    assert "L(llm) superset L(oracle)" in report
    assert "At(OutsideRoom) -> Unlocked(Door) -> At(Green_Goal) (violates the oracle)" in report
    assert "- goal reached: no" in report
    for link in ("(graphs.png)", "(curves.png)", "(comparison.json)", "(run/)"):
        assert link in report, link


def test_resume_skips_what_is_done(job, capsys):
    out, _ = job
    llm_before = (out / "llm.json").read_bytes()
    assert main("run", "--resume", out) == 1
    err = capsys.readouterr().err
    assert "[1/6] LLM paths:" in err and "(already there)" in err
    assert "(finished)" in err
    assert (out / "llm.json").read_bytes() == llm_before


def test_resume_of_a_finished_training_writes_its_result(job, tmp_path, capsys):
    """A job killed after training stopped: the run finishes from its checkpoint."""
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(job[0], out)
    before = read_json(out / "run" / "result.json")
    (out / "run" / "result.json").unlink()
    (out / "report.md").unlink()
    assert main("run", "--resume", out) == 1
    assert "resuming" in capsys.readouterr().err
    assert read_json(out / "run" / "result.json")["interactions"] == before["interactions"]
    assert (out / "report.md").is_file()


def test_report_of_a_converged_run(job, tmp_path, capsys):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(job[0], out)
    result = read_json(out / "run" / "result.json")
    chain = ["At(OutsideRoom)", "Holding(Key_2)", "Unlocked(Door)", "At(Green_Goal)"]
    write_json(out / "run" / "result.json", {**result, "converged": True, "chain": chain,
                                             "success_rate": 0.9, "spec_success_rate": 0.85})
    assert main("run", "--resume", out) == 0
    assert "chained success rate (2 episodes): 0.900" in capsys.readouterr().out
    report = (out / "report.md").read_text()
    assert "- goal reached: yes" in report
    assert f"- chain: {' -> '.join(chain)}" in report
    assert "- chained success rate (2 episodes): 0.900" in report
    assert "satisfies the oracle spec: 0.850" in report


@pytest.mark.parametrize("args, message", [
    (["nosuch"], "unknown domain"),
    (["doorkey", "--llm", "openai"], "--llm openai needs --model NAME"),
    (["doorkey", "--model", "m"], "--model and --base-url are for --llm openai only"),
    (["doorkey", "--budget", "0"], "budget must be an integer >= 1"),
    (["doorkey", "--env", "LgTS-DoorKey-v1"], "LgTS-DoorKey-v0"),
    (["doorkey", "--env-kwargs", "size=5"], "size must be at least 7"),
    (["doorkey", "--env-kwargs", "size=100000"], "size must be an integer in [1, 64]"),
    (["doorkey", "--ppo", "n_epochss=3"], "unknown PPO setting 'n_epochss'; did you mean"),
    (["doorkey", "--threads", "0"], "threads must be an integer in [1, 256], got 0"),
    (["doorkey", "--seed", "99999999999"], "seed must be an integer in [0, 4294967295]"),
    (["doorkey", "--env", "CartPole-v1"], "unknown LgTS environment 'CartPole-v1'"),
    (["doorkey_synonyms"], "pass --env"),
    (["doorkey", "--replay", "missing.json"], "missing.json: no such file"),
    ([], "DOMAIN required"),
], ids=["domain", "model", "replay-model", "budget", "env", "size", "huge-size", "ppo",
        "threads", "seed", "not-lgts-env", "no-env", "replay-file", "no-domain"])
def test_bad_input_exits_2(args, message, tmp_path, capsys):
    assert main("run", *args, "--out", tmp_path / "job") == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "job").exists()


def test_a_file_in_place_of_the_job_folder(tmp_path, capsys):
    target = tmp_path / "notes.txt"
    target.write_text("mine")
    assert main("run", "doorkey", "--out", target) == 2
    err = capsys.readouterr().err
    assert f"{target}: not a folder; choose another folder for the job" in err, err
    assert target.read_text() == "mine"


def test_non_empty_folder_needs_resume(tmp_path, capsys):
    (tmp_path / "x").write_text("")
    assert main("run", "doorkey", "--out", tmp_path) == 2
    assert "--resume" in capsys.readouterr().err


def test_resume_refuses_settings(job, capsys):
    assert main("run", "--resume", job[0], "--budget", "5") == 2
    assert "do not pass --budget" in capsys.readouterr().err


def test_resume_needs_a_job_folder(tmp_path, capsys):
    assert main("run", "--resume", tmp_path) == 2
    assert "not a job folder" in capsys.readouterr().err


def test_live_llm_is_recorded_in_the_folder(tmp_path, monkeypatch):
    """--llm openai: the endpoint's answer becomes the folder's llm.json; no key is saved."""
    from lgts.llm.replay import render_paths

    text = render_paths(read_json(specs_dir() / "doorkey" / "llm.json")["paths"])
    monkeypatch.setenv("LGTS_API_KEY", "sk-secret-of-the-test")
    out = tmp_path / "job"
    with FakeOpenAI() as server:
        server.script(answer(text, model="fake-model"))
        status = main("run", "doorkey", "--llm", "openai", "--model", "fake-model",
                      "--base-url", server.base_url, *TINY, "--out", out)
    assert status == 1
    assert len(server.requests) == 1
    llm = read_json(out / "llm.json")
    assert llm["model"] == "fake-model" and len(llm["paths"]) == 4
    assert read_json(out / "job.json")["config"]["base_url"] == server.base_url
    assert "model `fake-model`" in (out / "report.md").read_text()
    assert server.requests[0]["headers"]["Authorization"] == "Bearer sk-secret-of-the-test"
    for path in out.rglob("*.json"):
        assert "sk-secret" not in path.read_text(), path


# -- help texts and --version -------------------------------------------------------------
def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    raise AssertionError("no sub-commands")


def _settings_defaults(parser: argparse.ArgumentParser) -> dict[str, object]:
    import dataclasses
    import importlib

    spec = getattr(parser, "defaults_from", None)
    if spec is None:
        return {}
    module, _, name = spec.partition(":")
    cls = getattr(importlib.import_module(module), name)
    return {f.name: f.default for f in dataclasses.fields(cls)
            if f.default is not dataclasses.MISSING}


@pytest.mark.parametrize("name", lgts_cli.COMMANDS)
def test_help_lists_every_default(name):
    """Every option with a default shows it, from the parser or the settings class."""
    parser = _subparsers(lgts_cli.build_parser())[name]
    text = " ".join(parser.format_help().split())
    settings = _settings_defaults(parser)
    for action in parser._actions:
        default = action.default
        if default is None:
            default = settings.get(action.dest)
        if (not action.option_strings or default in (None, False, argparse.SUPPRESS)
                or "default" in (action.help or "")):
            continue
        assert f"(default: {default})" in text, (name, action.dest)


def test_train_help_shows_the_run_settings_defaults():
    from lgts.rl.rundir import RunConfig

    parser = _subparsers(lgts_cli.build_parser())["train"]
    text = " ".join(parser.format_help().split())
    assert f"copies per edge (default: {RunConfig.n_envs})" in text
    assert f"(default: {RunConfig.interactions_per_step})" in text


def test_building_the_parser_loads_no_heavy_module():
    code = ("import sys; from lgts.cli import build_parser; build_parser(); "
            "print(sorted(m for m in ('torch', 'stable_baselines3', 'gymnasium', 'numpy') "
            "if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "[]"


def test_version(capsys):
    assert main("--version") == 0
    assert capsys.readouterr().out.strip() == f"lgts {lgts.__version__}"


def test_ged_timeout_is_checked_as_every_other_time_limit(capsys):
    assert main("run", "doorkey", "--ged-timeout", "0") == 2
    assert "argument --ged-timeout: must be a finite number in (0, 86400], got 0" in \
        capsys.readouterr().err
