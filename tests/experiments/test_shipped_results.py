"""The committed reports in docs/results/ are what ``lgts report`` makes of the committed runs.

docs/results.md gives, beside each table, the command that regenerates it from
experiments/results/ (``lgts report experiments/results/X -o docs/results/Y``). These
tests run every such command's aggregation again and compare its Markdown with the
committed ``report.md``, so a run added to (or removed from) experiments/results/ without
regenerating the report it feeds fails here, and so does a report edited by hand. The
hand-written tables of docs/results.md are checked against the report they stand under.
"""

from __future__ import annotations

import functools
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


#: The approach names of docs/results.md's tables, as the reports spell them.
APPROACH_NAMES = {"LgTS": "lgts", "AgTS": "agts", "LFS": "lfs", "TSCL": "tscl", "AgRS": "agrs",
                  "LgRS": "lgrs"}
LEADING_NUMBER = re.compile(r"^[\d.,]+(?: ± [\d.,]+)?")
#: A cell that says its row repeats another table's: "(above)", "(Q1)".
QUOTED = re.compile(r"\((?:above|Q\d)\)")


def _cells(line: str) -> list[str]:
    return [cell.strip() for cell in line.strip().strip("|").split("|")]


@functools.cache
def _report_rows(out: str) -> dict[str, dict[str, str]] | None:
    """approach -> column -> cell of a one-setting report (None: several settings)."""
    lines = (ROOT / out / "report.md").read_text(encoding="utf-8").splitlines()
    if sum(line.startswith("## ") for line in lines) != 1:
        return None
    header = next(_cells(line) for line in lines if line.startswith("| approach |"))
    rows = [_cells(line) for line in lines
            if line.startswith("| ") and not line.startswith(("| approach", "| ---"))]
    return {row[0]: dict(zip(header, row)) for row in rows}


def _doc_tables() -> list[tuple[str, int, dict[str, str]]]:
    """(report folder, line, column -> cell) of every row of docs/results.md's approach
    tables, each under the last ``lgts report ... -o docs/results/Y`` above it."""
    out, header, found = None, None, []
    for number, line in enumerate(RESULTS_DOC.read_text(encoding="utf-8").splitlines(), 1):
        command = COMMAND.search(line)
        if line.startswith("## "):
            out = None
        if command:
            out = command.group(2)
        if line.startswith("| approach |"):
            header = _cells(line)
        elif not line.startswith("|"):
            header = None
        elif header and out and not line.startswith("| ---"):
            found.append((out, number, dict(zip(header, _cells(line)))))
    return found


def test_the_docs_tables_agree_with_their_reports():
    """The hand-written tables of docs/results.md quote the report they stand under.

    A row is an approach's (LgTS, AgTS, ...) under a table of the report's columns; its
    interactions, mean success, goal reached, trials and wall-clock must be the report's
    (the docs may add a note after them, such as "(budget spent)"). A row marked "(above)"
    or "(Q1)" repeats another table's and is skipped.
    """
    checked = 0
    for out, number, row in _doc_tables():
        report = _report_rows(out)
        approach = APPROACH_NAMES.get(row.get("approach", ""))
        if report is None or approach is None or any(QUOTED.search(c) for c in row.values()):
            continue
        where = f"docs/results.md:{number} ({approach}, {out}/report.md)"
        assert approach in report, f"{where}: the report has no {approach} row"
        want = report[approach]
        interactions = next(v for k, v in row.items() if k.startswith("interactions"))
        assert LEADING_NUMBER.match(interactions).group(0) == want["interactions"], where
        success = LEADING_NUMBER.match(row["success"]).group(0).split(" ± ")[0]
        assert success == want["success"].split(" ± ")[0], where
        assert (row["goal reached"], row["trials"]) == (want["goal reached"], want["trials"]), \
            where
        wall = next((v for k, v in row.items() if k.startswith("wall-clock")), None)
        if wall is not None:
            assert wall.startswith(want["wall-clock per run"]), where
        checked += 1
    assert checked >= 22  # Q1 6, Q2 6 and 2 (the progress teacher), Q3 2, Q4 6
