"""``lgts plot`` through the command-line entry point."""

from __future__ import annotations

import json

import pytest

from lgts import cli as lgts_cli

pytest.importorskip("matplotlib", reason="needs matplotlib (the plot extra)")

PNG = b"\x89PNG\r\n\x1a\n"
PATHS = [["At(OutsideRoom)", "!Holding(Key_1)", "!Unlocked(Door)", "Holding(Key_2)"]]
SMALL = ["--env", "LgTS-DoorKey-v0", "--env-kwargs", "size=7", "--n-envs", "4",
         "--interactions-per-step", "128", "--ppo", "n_steps=32", "batch_size=64",
         "n_epochs=2", "--checkpoint-every", "2", "--no-progress"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plot")
    graph = folder / "llm.json"
    graph.write_text(json.dumps({"paths": PATHS}))
    status = lgts_cli.main(["train", *SMALL, "--graph", str(graph), "--budget", "1500",
                            "--out", str(folder / "run")])
    assert status == 1
    return folder / "run"


def plot(*args):
    return lgts_cli.main(["plot", *map(str, args)])


def test_plot_writes_a_png(run_dir, tmp_path, capsys):
    out = tmp_path / "curves.png"
    assert plot(run_dir, "-o", out) == 0
    data = out.read_bytes()
    assert data.startswith(PNG) and len(data) > 10_000
    assert str(out) in capsys.readouterr().out


def test_plot_defaults_to_the_run_directory_and_other_metrics(run_dir, tmp_path):
    assert plot(run_dir) == 0
    assert (run_dir / "curves.png").read_bytes().startswith(PNG)
    svg = tmp_path / "returns.svg"
    assert plot(run_dir, "-o", svg, "--metric", "average_return", "--title", "returns") == 0
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "returns" in text


def test_plot_draws_a_dashed_line_per_converged_edge(run_dir):
    from lgts.rl.plot import plot_curves

    figure_lines = []
    import matplotlib.axes

    original = matplotlib.axes.Axes.axvline

    def spy(self, x, **kwargs):
        figure_lines.append((x, kwargs.get("linestyle")))
        return original(self, x, **kwargs)

    matplotlib.axes.Axes.axvline = spy
    try:
        plot_curves(run_dir, run_dir / "spy.png")
    finally:
        matplotlib.axes.Axes.axvline = original
    result = json.loads((run_dir / "result.json").read_text())
    converged = sorted(e["converged_at"] for e in result["edges"] if e["converged_at"])
    assert len(converged) == 2
    assert sorted(x for x, _ in figure_lines) == converged
    assert {style for _, style in figure_lines} == {"--"}


def test_plot_errors_exit_2(tmp_path, run_dir, capsys):
    assert plot(tmp_path) == 2
    assert "not a run directory" in capsys.readouterr().err
    # argparse rejects the choice; main returns its status
    assert lgts_cli.main(["plot", str(run_dir), "--metric", "loss"]) == 2
    assert "invalid choice: 'loss'" in capsys.readouterr().err


def test_a_title_too_long_to_draw_exits_2(run_dir, tmp_path, capsys):
    out = tmp_path / "c.png"
    assert plot(run_dir, "-o", out, "--title", "x" * 201) == 2
    assert "the title has 201 characters; a figure title has at most 200" in \
        capsys.readouterr().err
    assert not out.exists()
    assert plot(run_dir, "-o", out, "--title", "x" * 200) == 0
