"""The committed reports in docs/results/ are what ``lgts report`` makes of the committed runs.

docs/results.md gives, beside each table, the command that regenerates it from
experiments/results/ (``lgts report experiments/results/X -o docs/results/Y``). These
tests run every such command's aggregation again and compare its Markdown with the
committed ``report.md``, so a run added to (or removed from) experiments/results/ without
regenerating the report it feeds fails here, and so does a report edited by hand. The
hand-written tables of docs/results.md are checked against the report they stand under,
the grid-size section's per-run tables against the result files of their runs, and Q4's
per-run table of where LgTS and AgTS stall against the runs' edges (``lgts report --edges``).
"""

from __future__ import annotations

import functools
import json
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
        if line.startswith("| approach |"):  # a table of the report's columns
            header = _cells(line)
            if not any(h.startswith("interactions") for h in header) or "success" not in header:
                header = None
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


def _section(title: str) -> list[tuple[int, str]]:
    """(line number, line) of the docs/results.md section whose heading starts so."""
    lines = RESULTS_DOC.read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"## {title}"))
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")),
               len(lines))
    return [(i + 1, lines[i]) for i in range(start, end)]


def _result(folder: Path) -> dict:
    assert (folder / "result.json").is_file(), f"{folder.relative_to(ROOT)} has no result.json"
    return json.loads((folder / "result.json").read_text(encoding="utf-8"))


#: A run's cell in the grid-size table: its interactions to the goal, or "–" and the
#: success it was evaluated at when it spent its budget.
GRID_RUN = re.compile(r"^(?:(?P<interactions>[\d,]+)|– \((?P<success>[\d.]+)\))$")


def test_the_grid_size_table_quotes_its_runs():
    """Each cell of the grid-size table lists its runs by seed (0, 1, ...): the
    interactions to the goal of a converged run, "– (success)" of one that was not."""
    section = _section("Grid size on DoorKey")
    header_at = next(i for i, (_, line) in enumerate(section) if line.startswith("| size |"))
    approaches = [APPROACH_NAMES[cell.split()[0]] for cell in _cells(section[header_at][1])[1:]]
    checked = 0
    for number, line in section[header_at + 2:]:
        if not line.startswith("|"):
            break
        size, *cells = _cells(line)
        for approach, cell in zip(approaches, cells):
            for seed, entry in enumerate(cell.split("; ")):
                where = f"docs/results.md:{number} (size {size}, {approach}, seed {seed})"
                match = GRID_RUN.match(entry)
                assert match, f"{where}: cannot read {entry!r}"
                folders = sorted((ROOT / "experiments/results/grid_size_doorkey"
                                  / f"size{size}").glob(f"{approach}-*-seed{seed}"))
                assert len(folders) == 1, f"{where}: no run folder"
                result = _result(folders[0])
                if match["interactions"]:
                    assert result["converged"], f"{where}: the run did not converge"
                    assert int(match["interactions"].replace(",", "")) \
                        == result["interactions"], where
                else:
                    assert not result["converged"], f"{where}: the run converged"
                    assert float(match["success"]) == result["success_rate"], where
                checked += 1
    assert checked >= 32  # 4 sizes, 4 approaches, 2 seeds or more


def test_the_single_seed_size_table_quotes_its_runs():
    """The shaped baselines' rows at other sizes (one seed each) quote the run in
    experiments/results/baselines/<approach>-size<N>-s0; the 10-seed rows are Q1's."""
    section = _section("Grid size on DoorKey")
    checked, header = 0, None
    for number, line in section:
        if line.startswith("| approach | size |"):
            header = _cells(line)
            continue
        if header is None or not line.startswith("| ") or line.startswith("| ---"):
            continue
        row = dict(zip(header, _cells(line)))
        if "seeds)" in row["interactions"]:
            continue
        approach = APPROACH_NAMES[row["approach"]]
        where = f"docs/results.md:{number} ({approach}, size {row['size']})"
        folder = ROOT / "experiments/results/baselines" / f"{approach}-size{row['size']}-s0"
        result = _result(folder)
        stats = json.loads((folder / "stats.json").read_text(encoding="utf-8"))
        assert LEADING_NUMBER.match(row["interactions"]).group(0) \
            == f"{result['interactions']:,}", where
        assert row["converged"] == ("yes" if result["converged"] else "no"), where
        assert float(row["success"]) == result["success_rate"], where
        assert float(row["spec success"]) == result["spec_success_rate"], where
        assert row["wall-clock"].startswith(f"{stats['wall_s']:,.0f} s"), where
        checked += 1
    assert checked >= 6


def _thousands(n: int) -> str:
    return f"{round(n / 1000)}k"


def test_the_q4_stall_table_quotes_its_runs():
    """Q4's per-run table of LgTS and AgTS: the four learned edges' interactions, the edge
    each run stalled on (its active edge with the most interactions), what that edge
    took, its last training success, and its siblings' most: `lgts report --edges`."""
    from lgts.experiments.aggregate import _read_run
    from lgts.experiments.edges import edge_rows

    section = _section("Q4: search and rescue")
    header_at = next(i for i, (_, line) in enumerate(section)
                     if line.startswith("| approach | seed | Key |"))
    header = _cells(section[header_at][1])
    targets = {"Key": "Holding(Key)", "Door": "Unlocked(Door)",
               "Extinguisher": "Holding(Extinguisher)", "Fire": "Extinguished(Fire)"}
    checked = 0
    for number, line in section[header_at + 2:]:
        if not line.startswith("|"):
            break
        row = dict(zip(header, _cells(line)))
        approach = APPROACH_NAMES[row["approach"]]
        graph = "llm" if approach == "lgts" else "oracle"
        folder = (ROOT / "experiments/results/q4_search_rescue/search_rescue"
                  / f"{approach}-{graph}-seed{row['seed']}")
        where = f"docs/results.md:{number} ({approach}, seed {row['seed']})"
        result = _result(folder)
        edges = edge_rows(_read_run(folder, "q4", approach, graph, graph, result["seed"]))
        learned = {r.dst: r for r in edges if r.status == "learned"}
        for column, node in targets.items():
            assert row[column] == _thousands(learned[node].interactions), f"{where}: {column}"
        stuck = max((r for r in edges if r.status == "active"), key=lambda r: r.interactions)
        assert row["stalled on `Extinguished(Fire)`"] == f"`-> {stuck.dst}`", where
        assert row["its interactions"] == f"{stuck.interactions / 1e6:.2f}M", where
        assert row["its last success"] == f"{stuck.last_success:.2f}", where
        siblings = max(r.interactions for r in edges if r.src == stuck.src and r is not stuck)
        assert row["a sibling's most"] == _thousands(siblings), where
        checked += 1
    assert checked >= 10
