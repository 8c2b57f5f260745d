"""The sweep files in experiments/ and the README's sweep example load and expand to jobs."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lgts.experiments.spec import load_sweep
from lgts.llm.record import load_llm_json
from lgts.resources import specs_dir

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted((ROOT / "experiments").glob("*.toml"))


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_shipped_sweep_files_expand(path):
    sweep = load_sweep(path)
    jobs = sweep.jobs()
    assert jobs and len({j["id"] for j in jobs}) == len(jobs)
    header = path.read_text().split("\ndescription")[0]
    assert re.search(r"[Ee]xpect|[Mm]easured", header) and "lgts experiment" in header
    assert "lgts report" in header


def test_the_question_files_are_all_there():
    names = {p.stem for p in FILES}
    assert {"q1_doorkey", "q2_distractors", "q3_synonyms", "q4_search_rescue",
            "n_sweep_doorkey", "grid_size_doorkey"} <= names


@pytest.mark.parametrize("domain", ["doorkey", "search_rescue"])
def test_n_sweep_variants_hold_the_first_n_paths(domain):
    paths = load_llm_json(specs_dir() / domain / "llm.json").path_strings()
    files = sorted((ROOT / "experiments" / "n_sweep").glob(f"{domain}_n*.json"))
    assert len(files) == len(paths)
    for file in files:
        data = json.loads(file.read_text())
        n = data["n"]
        assert data["paths"] == paths[:n] and "make_variants.py" in data["source"]


def test_readme_sweep_example_loads(tmp_path):
    readme = (ROOT / "README.md").read_text()
    (block,) = [b for b in re.findall(r"```toml\n(.*?)```", readme, flags=re.S)
                if "[[settings]]" in b]
    path = tmp_path / "example.toml"
    path.write_text(block.replace("../specs/", f"{specs_dir().as_posix()}/"))
    sweep = load_sweep(path)
    jobs = sweep.jobs()
    assert len(jobs) == 6 and sweep.axis == "grid size"
    agts = [j for j in jobs if j["approach"] == "agts"]
    assert all(j["config"]["budget"] == 2_000_000 for j in agts)


def test_readme_dry_run_command():
    done = subprocess.run([sys.executable, "-m", "lgts", "experiment",
                           "experiments/q1_doorkey.toml", "--dry-run"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("18 jobs in runs/q1_doorkey (experiments/q1_doorkey.toml)")
