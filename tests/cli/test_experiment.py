"""``lgts experiment`` through the command-line entry point: dry runs, failures, bad input."""

from __future__ import annotations

import re

import pytest

from lgts import cli as lgts_cli
from lgts.errors import InputError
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
    (["--approaches", ""], "--approaches: expected a comma-separated list, got ''"),
    (["--settings", ""], "--settings: expected a comma-separated list, got ''"),
], ids=["approach", "seeds", "workers", "ray-steps", "settings", "no-approaches",
        "no-settings"])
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


@pytest.mark.parametrize(("make", "message"), [
    (lambda out: (out.mkdir(), (out / "notes.txt").write_text("mine")),
     "o: not a sweep's folder (no sweep.json, and it holds notes.txt)"),
    (lambda out: (out.mkdir(), (out / "run.json").write_text("{}")),
     "o: not a sweep's folder (no sweep.json, and it holds run.json)"),
    (lambda out: (out.mkdir(), (out / "sweep.json").write_text('{"format": "other/1"}')),
     "o/sweep.json: not the sweep file of lgts experiment (format 'other/1')"),
    (lambda out: (out.mkdir(), (out / "sweep.json").write_text("[]")),
     "o/sweep.json: not the sweep file of lgts experiment (format 'list')"),
    (lambda out: (out.mkdir(), (out / "sweep.json").write_text('{"form')),
     "o/sweep.json:1:2: invalid JSON"),
], ids=["files", "run-directory", "other-format", "not-an-object", "truncated"])
def test_an_output_that_is_no_sweeps_folder(tmp_path, capsys, make, message):
    out = tmp_path / "o"
    make(out)
    before = {p: p.read_bytes() for p in out.iterdir()}
    for extra in (["--dry-run"], ["--workers", "1", "--no-progress"]):
        status, _, err = run(capsys, "experiment", write_sweep(tmp_path), "--out", out, *extra)
        assert status == 2 and len(err.splitlines()) == 1, err
        assert message in err
    assert {p: p.read_bytes() for p in out.iterdir()} == before  # nothing written


def test_a_sweeps_folder_without_its_sweep_json_is_taken(tmp_path, capsys):
    out = tmp_path / "o"
    (out / "doorkey7").mkdir(parents=True)  # the setting's folder: sweep.json was removed
    status, _, err = run(capsys, "experiment", write_sweep(tmp_path), "--out", out, "--dry-run")
    assert status == 0, err


@pytest.mark.parametrize("flag", ["--out", "--tensorboard"])
def test_a_folder_under_a_file(tmp_path, capsys, flag):
    target = tmp_path / "results.txt"
    target.write_text("mine")
    args = ["--out", tmp_path / "o"] if flag == "--tensorboard" else []
    status, _, err = run(capsys, "experiment", write_sweep(tmp_path), flag, target / "x",
                         *args, "--dry-run")
    assert status == 2 and len(err.splitlines()) == 1, err
    assert f"{target / 'x'}: not a folder ({flag} names" in err
    assert f"it lies under the file {target})" in err
    status, _, err = run(capsys, "experiment", write_sweep(tmp_path), flag, target, *args,
                         "--dry-run")
    assert status == 2 and f"{target}: not a folder ({flag} names" in err
    assert target.read_text() == "mine"


@pytest.mark.parametrize("text", ["[1]", '{"config": 5}'], ids=["list", "config"])
def test_a_jobs_run_file_that_is_no_run(tmp_path, capsys, text):
    out = tmp_path / "out"
    job = out / "doorkey7" / "lgts-llm-seed0"
    job.mkdir(parents=True)
    (job / "run.json").write_text(text)
    status, _, err = run(capsys, "experiment", write_sweep(tmp_path), "--out", out, "--dry-run")
    assert status == 2 and "Traceback" not in err, err
    assert f"{job / 'run.json'}: not a run file (a JSON object with a table 'config')" in err


def test_an_override_or_a_graph_of_the_wrong_kind_is_refused_before_any_job(tmp_path, capsys):
    path = write_sweep(tmp_path, extra="[overrides.lfs]\nbudget = 3\n")
    status, _, err = run(capsys, "experiment", path, "--out", tmp_path / "o", "--workers", "1",
                         "--no-progress")
    assert status == 2 and "[overrides.lfs]: approach 'lfs' is not in the file's" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(("address", "message"), [
    ("head-node", "--ray: expected auto or a cluster's address HOST:PORT (or ray://HOST:PORT), "
                  "got 'head-node'"),
    ("127.0.0.1:99999", "got '127.0.0.1:99999'"),
    ("CLOSED", "no Ray cluster answers there (Connection refused); start one with ray start "
               "--head, or use --ray auto"),
], ids=["no-port", "port-range", "refused"])
def test_a_bad_ray_address_fails_at_once(tmp_path, capsys, address, message):
    import socket

    from lgts.experiments.runners import check_ray_address

    with socket.socket() as sock:  # a loopback port nothing listens on once it is closed
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    address = address.replace("CLOSED", f"127.0.0.1:{port}")
    with pytest.raises(InputError, match=re.escape(message)):
        check_ray_address(address)
    pytest.importorskip("ray", reason="needs ray (the ray extra)")
    out = tmp_path / "o"
    status, _, err = run(capsys, "experiment", write_sweep(tmp_path), "--out", out, "--ray",
                         address, "--no-progress")
    assert status == 2 and len(err.splitlines()) == 1, err
    assert message in err
    assert not out.exists()
