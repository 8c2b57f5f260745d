"""The committed reports in docs/results/ are what ``lgts report`` makes of the committed runs.

docs/results.md gives, beside each table, the command that regenerates it from
experiments/results/ (``lgts report experiments/results/X -o docs/results/Y``). These
tests run every such command's aggregation again and compare its Markdown with the
committed ``report.md``, so a run added to (or removed from) experiments/results/ without
regenerating the report it feeds fails here, and so does a report edited by hand.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from lgts.experiments.aggregate import collect, summarise
from lgts.experiments.figures import AXIS_FILE, success_file
from lgts.experiments.tables import render

ROOT = Path(__file__).resolve().parents[2]
RESULTS_DOC = ROOT / "docs" / "results.md"
COMMAND = re.compile(r"lgts report (experiments/results/[\w./-]+) -o (docs/results/[\w./-]+)")
COMMANDS = sorted(set(COMMAND.findall(RESULTS_DOC.read_text(encoding="utf-8"))))


def test_results_doc_names_its_reports():
    assert len(COMMANDS) >= 8
    committed = {p.parent.relative_to(ROOT).as_posix()
                 for p in (ROOT / "docs" / "results").glob("*/report.md")}
    # every committed report has its command in docs/results.md, and the other way round
    assert committed == {out for _, out in COMMANDS}


@pytest.mark.parametrize(("runs", "out"), COMMANDS, ids=[Path(o).name for _, o in COMMANDS])
def test_committed_report_is_regenerated_from_the_committed_runs(runs, out):
    collection = collect(ROOT / runs)
    # a slow machine must not turn an exact edit distance into a bound
    summaries = summarise(collection, ged_timeout=300.0)
    figures: dict[str, list[str]] = {}
    for summary in summaries:
        if summary.setting.runs:
            figures.setdefault(summary.setting.name, []).append(
                success_file(summary.setting.name))
    if collection.axis and (ROOT / out / AXIS_FILE).is_file():
        figures[""] = [AXIS_FILE]
    expected = render(summaries, "md", figures=figures, title=f"lgts report {runs}")
    committed = (ROOT / out / "report.md").read_text(encoding="utf-8")
    assert committed == expected, (
        f"{out}/report.md is not what the runs in {runs} give; regenerate it with "
        f"lgts report {runs} -o {out}")
    for names in figures.values():
        for name in names:
            assert (ROOT / out / name).is_file(), f"{out}/{name} is missing"
