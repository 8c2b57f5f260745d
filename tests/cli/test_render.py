from __future__ import annotations

import argparse
import io
from pathlib import Path

import pytest
from PIL import Image

from lgts.cli import render
from lgts.errors import InputError, UnknownNameError


def run(*argv):
    parser = argparse.ArgumentParser(prog="lgts")
    render.register(parser.add_subparsers())
    args = parser.parse_args(["render", *argv])
    return args.func(args)


@pytest.mark.parametrize(
    ("env_id", "size"),
    [("LgTS-DoorKey-v0", 7), ("LgTS-DoorKeyDistractors-v0", 8), ("LgTS-SearchRescue-v0", 8)],
)
def test_render_writes_a_png(tmp_path, capsys, env_id, size):
    out = tmp_path / "img" / "layout.png"
    assert run(env_id, "--size", str(size), "--seed", "3", "-o", str(out)) == 0
    image = Image.open(out)
    assert image.format == "PNG" and image.size == (32 * size, 32 * size)
    assert f"wrote {out}" in capsys.readouterr().out
    first = out.read_bytes()
    assert run(env_id, "--size", str(size), "--seed", "3", "-o", str(out)) == 0
    assert out.read_bytes() == first  # same seed, same picture


def test_default_size_and_tile_size(tmp_path):
    out = tmp_path / "a.png"
    assert run("LgTS-DoorKey-v0", "--tile-size", "8", "-o", str(out)) == 0
    assert Image.open(out).size == (80, 80)


def test_png_to_standard_output(capsysbinary):
    assert run("LgTS-DoorKey-v0", "--size", "7", "-o", "-") == 0
    data = capsysbinary.readouterr().out
    assert Image.open(io.BytesIO(data)).size == (224, 224)


def test_unknown_env_id_names_the_nearest(tmp_path):
    with pytest.raises(UnknownNameError, match="did you mean 'LgTS-SearchRescue-v0'"):
        run("LgTS-SearchRescue-v1", "-o", str(tmp_path / "x.png"))
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("name", ["map.jpg", "map.svg", "map.pdf"])
def test_an_output_named_for_another_format_is_refused(tmp_path, name):
    with pytest.raises(InputError, match=rf"names a \.{name[4:]} file, but this writes PNG; "
                                         rf"name it .*map\.png"):
        run("LgTS-DoorKey-v0", "-o", str(tmp_path / name))
    assert not (tmp_path / name).exists()


def test_an_output_with_an_upper_case_or_unknown_suffix_is_written(tmp_path):
    for name in ("MAP.PNG", "map.img"):
        assert run("LgTS-DoorKey-v0", "--size", "7", "-o", str(tmp_path / name)) == 0
        assert Image.open(tmp_path / name).format == "PNG"


def test_bad_size_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="size must be at least 7"):
        run("LgTS-DoorKey-v0", "--size", "3", "-o", str(tmp_path / "x.png"))


@pytest.mark.parametrize(
    ("name", "env_id"),
    [
        ("doorkey", "LgTS-DoorKey-v0"),
        ("doorkey_distractors", "LgTS-DoorKeyDistractors-v0"),
        ("search_rescue", "LgTS-SearchRescue-v0"),
    ],
)
def test_committed_images_match_the_code(name, env_id):
    """docs/img/<name>.png is `lgts render ENV_ID --seed 0 -o docs/img/<name>.png`."""
    import gymnasium as gym
    import numpy as np

    path = Path(__file__).resolve().parents[2] / "docs" / "img" / f"{name}.png"
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    np.testing.assert_array_equal(np.asarray(Image.open(path).convert("RGB")), env.render())
