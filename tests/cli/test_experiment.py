"""``lgts experiment`` through the command-line entry point: dry runs, failures, bad input."""

from __future__ import annotations

import pytest

from lgts import cli as lgts_cli
from lgts.io import read_json
from tests.experiments.sweep_helpers import write_sweep


def run(capsys, *args):
    status = lgts_cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def test_dry_run_lists_the_jobs(tmp_path, capsys):
    path = write_sweep(tmp_path)
    status, out, err = run(capsys, "experiment", path, "--out", tmp_path / "o", "--dry-run",
                           "--seeds", "4-5", "--approaches", "agts", "--budget", "777",
                           "--settings", "doorkey7")
    assert status == 0, err
    lines = out.splitlines()
    assert lines[0] == f"2 jobs in {tmp_path / 'o'} ({path})"
    assert lines[1] == "new     doorkey7/agts-oracle-seed4  (budget 777)"
    assert lines[2].lstrip().startswith("lgts train --env LgTS-DoorKey-v0 --graph ")
    assert "--seed 4 --budget 777" in lines[2]
    assert lines[-1] == "2 new"
    assert not (tmp_path / "o").exists()


def test_a_failed_job_is_recorded_and_the_sweep_goes_on(tmp_path, capsys):
    # valid settings (checked before any job runs) that fail when the model is built:
    # a 7x7 grid is too small for two 8x8 convolutions
    extra = ("[overrides.agts]\nppo_kwargs = { policy_kwargs = { features_extractor_kwargs"
             " = { kernel_size = 8 } } }\n")
    path = write_sweep(tmp_path, seeds=(0,), extra=extra)
    out = tmp_path / "out"
    status, stdout, err = run(capsys, "experiment", path, "--out", out, "--workers", "1",
                              "--no-progress")
    assert status == 1
    assert "1 of 2 jobs finished, 1 failed" in stdout
    assert "failed: doorkey7/agts-oracle-seed0: ValueError" in stdout
    assert "FAILED  doorkey7/agts-oracle-seed0: ValueError" in err
    jobs = {j["id"]: j for j in read_json(out / "sweep.json")["jobs"]}
    failed = jobs["doorkey7/agts-oracle-seed0"]
    assert failed["status"] == "failed" and "too small for two" in failed["traceback"]
    assert jobs["doorkey7/lgts-llm-seed0"]["status"] == "done"
    assert (out / "doorkey7" / "lgts-llm-seed0" / "result.json").is_file()
    # the dry run shows what a rerun would do: skip the finished job, retry the other
    status, stdout, _ = run(capsys, "experiment", path, "--out", out, "--dry-run")
    assert "done    doorkey7/lgts-llm-seed0" in stdout
    assert "resume  doorkey7/agts-oracle-seed0" in stdout


@pytest.mark.parametrize(("args", "message"), [
    (["--approaches", "lgtss"], "unknown approach 'lgtss'; did you mean 'lgts'?"),
    (["--seeds", "a"], "--seeds: expected integers or ranges like 0-4, got 'a'"),
    (["--workers", "0"], "argument --workers: must be an integer in [1, 256], got 0"),
    (["--ray-steps", "3"], "--ray-steps needs --ray"),
    (["--settings", "doorkey"], "--settings: unknown setting 'doorkey'; did you mean "
                                "'doorkey7'?"),
], ids=["approach", "seeds", "workers", "ray-steps", "settings"])
def test_bad_input(tmp_path, capsys, args, message):
    status, _, err = run(capsys, "experiment", write_sweep(tmp_path), "--dry-run", *args)
    assert status == 2
    assert message in err and "Traceback" not in err


@pytest.mark.parametrize(("old", "new", "message"), [
    ("LgTS-DoorKey-v0", "LgTS-DoorKy-v0",
     "tiny.toml: setting 'doorkey7': env: unknown LgTS environment 'LgTS-DoorKy-v0'; did you "
     "mean 'LgTS-DoorKey-v0'?"),
    ("size = 7", "size = 100000",  # refused by its bound, before a grid is allocated
     "tiny.toml: setting 'doorkey7': env_kwargs size must be an integer in [1, 64], got 100000"),
    ("size = 7", "size = 3",
     "tiny.toml: setting 'doorkey7': size must be at least 7 for DoorKeyEnv, got 3"),
    ("size = 7", "sizee = 7",
     "tiny.toml: setting 'doorkey7': env_kwargs: unknown keyword of LgTS-DoorKey-v0 'sizee'; "
     "did you mean 'size'?"),
], ids=["env", "huge-size", "small-size", "keyword"])
def test_bad_environment_names_the_file_and_setting(tmp_path, capsys, old, new, message):
    path = write_sweep(tmp_path)
    path.write_text(path.read_text().replace(old, new, 1))
    status, _, err = run(capsys, "experiment", path, "--dry-run")
    assert status == 2 and len(err.splitlines()) == 1, err
    assert message in err


def test_an_output_that_is_a_file(tmp_path, capsys):
    target = tmp_path / "results.txt"
    target.write_text("mine")
    status, _, err = run(capsys, "experiment", write_sweep(tmp_path), "--out", target,
                         "--dry-run")
    assert status == 2 and f"{target}: not a folder (--out names the sweep's folder)" in err
    assert target.read_text() == "mine"


def test_bad_environment_and_changed_settings(tmp_path, capsys):
    path = write_sweep(tmp_path)
    text = path.read_text()
    path.write_text(text.replace("LgTS-DoorKey-v0", "LgTS-DoorKy-v0"))
    status, _, err = run(capsys, "experiment", path, "--dry-run")
    assert status == 2 and "did you mean 'LgTS-DoorKey-v0'" in err
    path.write_text(text.replace("size = 7", "size = 3"))
    status, _, err = run(capsys, "experiment", path, "--dry-run")
    assert status == 2 and "size must be at least" in err
    path.write_text(text)
    out = tmp_path / "out"
    job = out / "doorkey7" / "lgts-llm-seed0"
    job.mkdir(parents=True)
    (job / "notes.txt").write_text("mine")
    status, _, err = run(capsys, "experiment", path, "--out", out, "--dry-run")
    assert status == 2 and "holds something other than a run" in err
