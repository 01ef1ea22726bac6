"""chiaro.composite: the values of `chiaro composite -o out.exr` for the same inputs, its
defaults, its messages."""
import numpy as np
import pytest

import chiaro
from conftest import cli_error

W, H = 40, 24


@pytest.fixture
def inputs(tmp_path):
    """Two 8-bit RGB exposures (a gradient and a darker copy), an index mask (left red, right
    green) and two grey weight masks."""
    x = np.linspace(0, 1, W, dtype=np.float32)
    y = np.linspace(0, 1, H, dtype=np.float32)[:, None]
    bright = np.stack([np.broadcast_to(x, (H, W)), np.broadcast_to(y, (H, W)), np.full((H, W), 0.5, np.float32)], axis=2)
    dark = bright * np.float32(0.25)
    mask = np.zeros((H, W, 3), np.float32)
    mask[:, : W // 2, 0] = 1
    mask[:, W // 2:, 1] = 1
    left = np.broadcast_to(1 - x, (H, W)).astype(np.float32)
    paths = {k: tmp_path / f"{k}.png" for k in ("bright", "dark", "mask", "w0", "w1")}
    chiaro.write_image(str(paths["bright"]), bright, depth="uint8")
    chiaro.write_image(str(paths["dark"]), dark, depth="uint8")
    chiaro.write_image(str(paths["mask"]), mask, depth="uint8")
    chiaro.write_image(str(paths["w0"]), left, depth="uint8")
    chiaro.write_image(str(paths["w1"]), 1 - left, depth="uint8")
    return paths


def cli_composite(cli, tmp_path, name, *args):
    out = tmp_path / f"{name}.exr"
    cli("composite", *args, "-o", out, "-q")
    return chiaro.read_image(str(out))


def test_index_mask_equals_the_cli(cli, inputs, tmp_path):
    exposures = [inputs["bright"], inputs["dark"]]
    out = chiaro.composite(exposures, mask=inputs["mask"], threads=2)
    assert out.dtype == np.float32 and out.shape == (H, W, 3)
    cli_out = cli_composite(cli, tmp_path, "index", "--exposure", inputs["bright"], "--exposure", inputs["dark"],
                            "--mask", inputs["mask"])
    np.testing.assert_array_equal(out, cli_out)
    # The mask's colours name the exposures in order: swapped, the bright exposure is on the right.
    swapped = chiaro.composite(exposures, mask=inputs["mask"], mask_colors=["#00ff00", "#ff0000"])
    assert out[:, 0].mean() > swapped[:, 0].mean() and swapped[:, -1].mean() > out[:, -1].mean()


def test_options_equal_the_cli(cli, inputs, tmp_path):
    exposures = [inputs["bright"], inputs["dark"]]
    out = chiaro.composite(exposures, weights=[inputs["w0"], inputs["w1"]], blend="alpha", feather=1.5)
    cli_out = cli_composite(cli, tmp_path, "weights", "--exposure", inputs["bright"], "--exposure", inputs["dark"],
                            "--weights", inputs["w0"], inputs["w1"], "--blend", "alpha", "--feather", 1.5)
    np.testing.assert_array_equal(out, cli_out)
    out = chiaro.composite(exposures, mask=inputs["mask"], mask_colors="#ff0000, #00ff00", levels=2, transition=0,
                           mask_tolerance=0.2, output=tmp_path / "py.exr")
    cli_out = cli_composite(cli, tmp_path, "levels", "--exposure", inputs["bright"], "--exposure", inputs["dark"],
                            "--mask", inputs["mask"], "--mask-colors", "#ff0000,#00ff00", "--levels", 2,
                            "--transition", 0, "--mask-tolerance", 0.2)
    np.testing.assert_array_equal(out, cli_out)
    # output= writes what the CLI's -o writes.
    np.testing.assert_array_equal(chiaro.read_image(str(tmp_path / "py.exr")), cli_out)
    chiaro.composite(exposures, mask=inputs["mask"], output=tmp_path / "py16.png", depth=16)
    assert chiaro.read_image_header(str(tmp_path / "py16.png"))["format"] == "png"


# The CLI's messages name its flags, the library's (and so Python's) the keys.
FLAG_TO_KEY = [("at least two --exposure images", "at least two exposures"),
               ("at most 255 --exposure images", "at most 255 exposures"),
               ("--mask-colors", "mask_colors"), ("--mask-tolerance", "mask_tolerance"),
               ("--normalize-exposure", "normalize_exposure"), ("--weights", "weights"), ("--feather", "feather"),
               ("--levels", "levels"), ("--transition", "transition"), ("--blend", "blend"), ("--mask", "mask"),
               ("-o '", "output '"), ("the input --exposure '", "the input exposures[0] '")]


def as_keys(message):
    for flag, key in FLAG_TO_KEY:
        message = message.replace(flag, key)
    return message


def test_bad_input_raises_the_cli_message(cli, inputs, tmp_path):
    e, d, m = inputs["bright"], inputs["dark"], inputs["mask"]
    cases = [
        (dict(exposures=[e], mask=m), ["--exposure", e, "--mask", m]),
        (dict(exposures=[e, d]), ["--exposure", e, "--exposure", d]),
        (dict(exposures=[e, d], mask=m, weights=[e, d]), ["--exposure", e, "--exposure", d, "--mask", m, "--weights", e, d]),
        (dict(exposures=[e, d], weights=[e]), ["--exposure", e, "--exposure", d, "--weights", e]),
        (dict(exposures=[e, d], mask=m, feather=-1), ["--exposure", e, "--exposure", d, "--mask", m, "--feather", -1]),
        (dict(exposures=[e, d], mask=m, feather=10), ["--exposure", e, "--exposure", d, "--mask", m, "--feather", 10]),
        (dict(exposures=[e, d], mask=m, levels=31), ["--exposure", e, "--exposure", d, "--mask", m, "--levels", 31]),
        (dict(exposures=[e, d], mask=m, mask_tolerance=3), ["--exposure", e, "--exposure", d, "--mask", m,
                                                            "--mask-tolerance", 3]),
        (dict(exposures=[e, d], mask=m, mask_colors="#ff0000,#zz0000"), ["--exposure", e, "--exposure", d, "--mask", m,
                                                                         "--mask-colors", "#ff0000,#zz0000"]),
        (dict(exposures=[e, d], mask=m, mask_colors="#ff0000"), ["--exposure", e, "--exposure", d, "--mask", m,
                                                                 "--mask-colors", "#ff0000"]),
        (dict(exposures=[e, d], weights=[e, d], mask_colors="#ff0000,#00ff00"),
         ["--exposure", e, "--exposure", d, "--weights", e, d, "--mask-colors", "#ff0000,#00ff00"]),
        (dict(exposures=[e, d], mask=m, blend="sum"), ["--exposure", e, "--exposure", d, "--mask", m, "--blend", "sum"]),
        (dict(exposures=[e, d], mask=m, output=tmp_path / "o.bmp"), ["--exposure", e, "--exposure", d, "--mask", m]),
        (dict(exposures=[e, d], mask=m, output=e), ["--exposure", e, "--exposure", d, "--mask", m]),
        # Only a full read finds these: the mask's colours, the files themselves.
        (dict(exposures=[e, d], mask=e), ["--exposure", e, "--exposure", d, "--mask", e]),
        (dict(exposures=[e, tmp_path / "missing.png"], mask=m), ["--exposure", e, "--exposure", tmp_path / "missing.png",
                                                                 "--mask", m]),
    ]
    for kwargs, args in cases:
        out = kwargs.get("output", tmp_path / "out.exr")
        message = cli_error(cli("composite", *args, "-o", out, "-q", check=False))
        with pytest.raises(chiaro.Error) as caught:
            chiaro.composite(**kwargs)
        assert str(caught.value) == as_keys(message), (kwargs, message)
        assert isinstance(caught.value, chiaro.InputError), (kwargs, type(caught.value))  # the CLI's exit code 2
    assert not (tmp_path / "out.exr").exists()


def test_arrays_equal_the_cli_on_the_same_values(cli, inputs, tmp_path):
    """Exposures as linear arrays (what an EXR holds), masks as arrays of a mask file's values."""
    rng = np.random.default_rng(4)
    a = rng.random((H, W, 3), dtype=np.float32) * 2
    b = rng.random((H, W, 3), dtype=np.float32) * 0.5
    chiaro.write_image(str(tmp_path / "a.exr"), a)
    chiaro.write_image(str(tmp_path / "b.exr"), b)
    mask = chiaro.read_image(str(inputs["mask"]))
    cli_out = cli_composite(cli, tmp_path, "arrays", "--exposure", tmp_path / "a.exr", "--exposure", tmp_path / "b.exr",
                            "--mask", inputs["mask"], "--feather", 2)
    np.testing.assert_array_equal(chiaro.composite([a, b], mask=mask, feather=2), cli_out)
    np.testing.assert_array_equal(chiaro.composite([tmp_path / "a.exr", b], mask=inputs["mask"], feather=2), cli_out)
    w0, w1 = chiaro.read_image(str(inputs["w0"])), chiaro.read_image(str(inputs["w1"]))
    cli_out = cli_composite(cli, tmp_path, "warrays", "--exposure", tmp_path / "a.exr", "--exposure", tmp_path / "b.exr",
                            "--weights", inputs["w0"], inputs["w1"])
    np.testing.assert_array_equal(chiaro.composite([a, b], weights=[w0, w1]), cli_out)
    np.testing.assert_array_equal(chiaro.composite([a, b], weights=[inputs["w0"], w1]), cli_out)
    # Grey exposures give a grey result.
    assert chiaro.composite([a[:, :, 0], b[:, :, 0]], weights=[w0, w1]).shape == (H, W)


def test_bad_arrays_raise(inputs):
    a = np.ones((H, W, 3), np.float32)
    mask = chiaro.read_image(str(inputs["mask"]))
    with pytest.raises(chiaro.InputError, match="^the exposures differ in size: exposures\\[0\\] 40x24, exposures\\[1\\] 20x24$"):
        chiaro.composite([a, a[:, :20]], mask=mask)
    with pytest.raises(chiaro.InputError, match="^the exposures differ in their number of channels: exposures\\[0\\] 3, "):
        chiaro.composite([a, a[:, :, :1]], mask=mask)
    nan = a.copy()
    nan[3, 4, 1] = np.nan
    with pytest.raises(chiaro.InputError, match="^exposures\\[1\\]: the value at row 3, column 4, channel 1 is not finite"):
        chiaro.composite([a, nan], mask=mask)
    with pytest.raises(chiaro.InputError, match="^normalize_exposure needs exposure files"):
        chiaro.composite([a, a], mask=mask, normalize_exposure=True)
    with pytest.raises(chiaro.InputError, match="'mask'"):  # the mask's colours, named as the array
        chiaro.composite([a, a], mask=np.full((H, W, 3), 0.5, np.float32))
    with pytest.raises(chiaro.InputError, match="not one array"):
        chiaro.composite(np.stack([a, a]), mask=mask)
