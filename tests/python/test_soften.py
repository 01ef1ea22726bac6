"""Soft masks and the breeze: the CLI's float values."""
import numpy as np
import pytest

import chiaro
from conftest import cli_error


def test_soften_equals_the_cli_exr(cli, small_pattern, tmp_path):
    cli("soften", small_pattern, "-o", tmp_path / "s.exr", "-q")
    soft = chiaro.soften(str(small_pattern))
    assert soft.dtype == np.float32 and soft.shape == (96, 96)
    np.testing.assert_array_equal(soft, chiaro.read_image(str(tmp_path / "s.exr")))
    # From a Pattern object and from an optimiser: the same.
    np.testing.assert_array_equal(chiaro.soften(chiaro.Pattern.load(str(small_pattern))), soft)


def test_soften_parameters_layers_and_size(cli, small_pattern, tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text('[soften]\nplane_width = 4.0\nedge = "open"\n[[soften.layer]]\ndistance = 3.0\nshare = 1.0\n')
    cli("soften", small_pattern, "--config", cfg, "--size", "64x64", "-o", tmp_path / "s.exr",
        "--layers-out", tmp_path / "layers", "-q")
    out = chiaro.soften(str(small_pattern), width=64, height=64, keep_layers=True, plane_width=4.0, edge="open",
                        layer=[{"distance": 3.0, "share": 1.0}])
    np.testing.assert_array_equal(out["mask"], chiaro.read_image(str(tmp_path / "s.exr")))
    assert len(out["sharp"]) == len(out["soft"]) == 1
    np.testing.assert_array_equal(out["soft"][0], chiaro.read_image(str(tmp_path / "layers" / "layer0_soft.exr")))
    np.testing.assert_array_equal(out["sharp"][0], chiaro.read_image(str(tmp_path / "layers" / "layer0_sharp.exr")))
    assert all(i.layer == 0 for i in out["instances"])
    np.testing.assert_array_equal(chiaro.soften(str(small_pattern), width=64, height=64, config=str(cfg)), out["mask"])


def test_colour_mode_is_three_channels(small_pattern):
    soft = chiaro.soften(str(small_pattern), palette=["#ff0000", "#00ff00"], width=32)
    assert soft.shape == (32, 32, 3)


def test_soften_errors_have_the_cli_message(cli, small_pattern, tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text('[soften]\nedge = "wavy"\n')
    p = cli("soften", small_pattern, "--config", cfg, "-o", tmp_path / "s.exr", "-q", check=False)
    with pytest.raises(chiaro.InputError) as e:
        chiaro.soften(str(small_pattern), edge="wavy")
    assert str(e.value) == "soften: " + cli_error(p)[len(f"{cfg}:2: "):]
    with pytest.raises(chiaro.InputError):
        chiaro.soften(str(small_pattern), sun_diameter=90.0)
    with pytest.raises(chiaro.InputError):
        chiaro.soften(str(tmp_path / "missing.json"))
    with pytest.raises(chiaro.InputError):
        chiaro.soften(str(small_pattern), width=0)


def test_breeze_frames_equal_the_cli(cli, small_pattern, tmp_path):
    cfg = tmp_path / "m.toml"
    cfg.write_text("[motion]\nframes = 64\n")
    cli("animate", small_pattern, "--config", cfg, "--frames", "3,7", "-o", tmp_path / "f.####.exr",
        "--excitations", tmp_path / "exc.csv", "-q")
    b = chiaro.Breeze(str(small_pattern), frames=64)
    assert b.shot_length == 64 and b.shape == (96, 96) and (b.width, b.height) == (96, 96)
    f7 = b.frame(7)
    np.testing.assert_array_equal(f7, chiaro.read_image(str(tmp_path / "f.0007.exr")))
    f3 = b.frame(3)  # backwards: replayed from rest
    np.testing.assert_array_equal(f3, chiaro.read_image(str(tmp_path / "f.0003.exr")))
    rows = (tmp_path / "exc.csv").read_text().splitlines()
    names = rows[0].split(",")[1:]
    values = [float(v) for v in rows[2].split(",")[1:]]  # frame 7
    exc = b.excitations(7)
    assert list(exc) == names
    np.testing.assert_allclose([exc[n] for n in names], values, rtol=1e-7)
    np.testing.assert_array_equal(chiaro.Breeze(str(small_pattern), config=str(cfg)).frame(7), f7)
    assert len(b.instances(7)) == len(chiaro.Pattern.load(str(small_pattern)).instances)


def test_breeze_errors(small_pattern):
    with pytest.raises(chiaro.InputError) as e:
        chiaro.Breeze(str(small_pattern), fps=0.0)
    assert str(e.value).startswith("Breeze: motion.fps")
    with pytest.raises(chiaro.InputError):
        chiaro.Breeze(str(small_pattern)).frame(-1)
