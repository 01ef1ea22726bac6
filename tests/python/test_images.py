"""Images in and out as numpy float32."""
import os

import numpy as np
import pytest

import chiaro


def test_read_returns_a_view_owned_by_chiaro(tmp_path):
    img = np.linspace(0, 1, 6 * 4 * 3, dtype=np.float32).reshape(4, 6, 3)
    path = tmp_path / "a.exr"
    chiaro.write_image(str(path), img)
    back = chiaro.read_image(str(path))
    assert back.dtype == np.float32 and back.shape == (4, 6, 3)
    assert back.base is not None and not back.flags.owndata  # no copy: the array views chiaro's image
    assert back.flags.c_contiguous and back.flags.writeable
    np.testing.assert_array_equal(back, img)


def test_grey_images_are_two_dimensional(tmp_path):
    img = np.array([[0.0, 0.25], [0.5, 1.0]], np.float32)
    chiaro.write_image(str(tmp_path / "g.exr"), img)
    back = chiaro.read_image(str(tmp_path / "g.exr"))
    assert back.shape == (2, 2)
    np.testing.assert_array_equal(back, img)


def test_other_layouts_and_dtypes_are_converted(tmp_path):
    img = np.arange(12, dtype=np.float64).reshape(3, 4) / 11
    chiaro.write_image(str(tmp_path / "t.exr"), img.T)  # not C-contiguous, float64
    np.testing.assert_array_equal(chiaro.read_image(str(tmp_path / "t.exr")), img.T.astype(np.float32))


def test_png_depths_and_header(tmp_path):
    img = np.full((3, 5), 0.5, np.float32)
    chiaro.write_image(str(tmp_path / "m16.png"), img, depth="uint16")
    h = chiaro.read_image_header(str(tmp_path / "m16.png"))
    assert (h["format"], h["width"], h["height"], h["channels"], h["is_float"]) == ("png", 5, 3, 1, False)
    assert abs(chiaro.read_image(str(tmp_path / "m16.png"))[0, 0] - 0.5) < 1e-4


def test_channel_names_reach_the_exr(tmp_path):
    img = np.zeros((2, 2, 2), np.float32)
    chiaro.write_image(str(tmp_path / "n.exr"), img, channel_names=["Z", "mask.Y"])
    assert chiaro.read_image_header(str(tmp_path / "n.exr"))["channel_names"] == ["Z", "mask.Y"]


def test_an_array_outlives_the_object_it_came_from():
    opt = chiaro.PatternOptimizer(width=32, height=32, max_iterations=1, threads=1)
    opt.step()
    mask = opt.reference_mask()
    expected = mask.copy()
    del opt
    import gc

    gc.collect()
    np.testing.assert_array_equal(mask, expected)  # the array owns its pixels through its base


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros((2, 2, 2, 2), np.float32), "expected an array of shape (H, W) or (H, W, C); got 4 dimensions"),
        (np.zeros((0, 3), np.float32), "the array is empty"),
        ("not an image", "expected an array of numbers (H x W or H x W x C)"),
        (np.zeros((2, 2, 65), np.float32), "65 channels; at most 64"),
    ],
)
def test_bad_arrays_raise_input_error(tmp_path, bad, message):
    with pytest.raises(chiaro.InputError) as e:
        chiaro.write_image(str(tmp_path / "x.exr"), bad)
    assert str(e.value) == "write_image: image: " + message
    assert isinstance(e.value, ValueError) and isinstance(e.value, chiaro.Error)


def test_read_errors_have_the_cli_message(tmp_path, cli):
    from conftest import cli_error

    missing = tmp_path / "missing.png"
    with pytest.raises(chiaro.InputError) as e:
        chiaro.read_image(str(missing))
    p = cli("pattern", "--guide", missing, "-o", tmp_path / "p.json", "-q", check=False)
    assert p.returncode == 2
    assert str(e.value) == cli_error(p)

    (tmp_path / "junk.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 20)
    with pytest.raises(chiaro.InputError) as e:
        chiaro.read_image(str(tmp_path / "junk.png"))
    p = cli("pattern", "--guide", tmp_path / "junk.png", "-o", tmp_path / "p.json", "-q", check=False)
    assert str(e.value) == cli_error(p)


def test_write_errors_are_os_errors(tmp_path):
    with pytest.raises(chiaro.Error) as e:
        chiaro.write_image(str(tmp_path / "no" / "such" / "dir" / "x.png"), np.zeros((2, 2), np.float32))
    assert "x.png" in str(e.value)
    with pytest.raises(chiaro.InputError) as e:
        chiaro.write_image(str(tmp_path / "x.png"), np.zeros((2, 2), np.float32), depth="int4")
    assert str(e.value) == 'write_image: depth = "int4" is not one of: auto, uint8, uint16, float'


def test_image_module_path_names_the_loaded_module():
    path = chiaro.image_module_path()
    assert os.path.basename(path) == "libchiaro_imageio.so"
    assert os.path.isfile(path)
