"""chiaro.shot_guide: the shot pull-back from Python (docs/shot.md), as `chiaro shot`."""
import numpy as np
import pytest

import chiaro
from conftest import toml_table, top_camera

# The sun straight above, an orthographic camera straight down, the scene's mask plane
# framed as the camera's view: camera pixel (x, y) lands on mask texel (x, y).
SCENE = (toml_table("[render]", size=[32, 32], spp=1)
         + toml_table("[sun]", direction=[0, 1, 0], up=[0, 0, -1], angular_diameter=0, centre=[0, 0, 0], plane_width=4,
                      filter="nearest")
         + toml_table("[[object]]", name="ground", primitive="plane", scale=40)
         + top_camera(4, height=10))


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    return chiaro.Scene.load(str(path))


def test_along_the_sun_the_guide_is_the_painting(scene, tmp_path):
    painting = np.random.default_rng(3).random((32, 32), dtype=np.float32)
    g = chiaro.shot_guide(scene, "top", painting, (32, 32))
    assert isinstance(g, chiaro.ShotGuide)
    assert g.guide.shape == (32, 32) and g.guide.dtype == np.float32
    assert g.weight.shape == (32, 32) and g.weight.dtype == np.float32
    np.testing.assert_allclose(g.guide, painting, atol=1e-4)
    np.testing.assert_allclose(g.weight, 1.0, atol=1e-4)
    assert g.samples == 32 * 32 and g.unseen == 0 and g.scene_plane
    assert g.view["pixels"] == [32, 32]
    assert g.view["width"] == pytest.approx(4.0)
    # A path gives the same (an 8-bit PNG: its stored values).
    png = tmp_path / "p.png"
    chiaro.write_image(str(png), (np.round(painting * 255) / 255).astype(np.float32))
    h = chiaro.shot_guide(scene, None, str(png), (16, 16))
    assert h.guide.shape == (16, 16)
    np.testing.assert_allclose(h.weight, 4.0, atol=1e-4)


def test_bad_arguments_are_input_errors(scene):
    with pytest.raises(chiaro.InputError, match="aspect"):
        chiaro.shot_guide(scene, "top", np.zeros((10, 32), np.float32), (16, 16))
    with pytest.raises(chiaro.InputError, match="size"):
        chiaro.shot_guide(scene, "top", np.zeros((32, 32), np.float32), (0, 16))
    with pytest.raises(chiaro.InputError):
        chiaro.shot_guide(scene, "nope", np.zeros((32, 32), np.float32), (16, 16))
    scene.set_sun(density=0.5)
    with pytest.raises(chiaro.InputError, match="sun.density"):
        chiaro.shot_guide(scene, "top", np.zeros((32, 32), np.float32), (16, 16))


def test_a_shot_fit_renders_through_python_as_through_the_cli(cli, tmp_path):
    # The plane framed on the camera (no [sun] plane_width / centre): Renderer.render(pattern=...)
    # lights the recorded plane, as `chiaro render --pattern`, byte for byte.
    from conftest import scene_toml
    path = tmp_path / "scene.toml"
    path.write_text(scene_toml(sun={}, width=32, height=18))
    painting = np.zeros((36, 64), np.float32)
    painting[:, 32:] = 1
    chiaro.write_image(str(tmp_path / "paint.png"), painting)
    cli("pattern", "-q", "--no-timing", "--max-iterations", 6, "--candidates", 2, "--scene", path, "--camera", "main",
        "--shot", tmp_path / "paint.png", "--size", "48x32", "--mask", tmp_path / "m.png", "-o", tmp_path / "p.json")
    cli("render", path, "-q", "--pattern", tmp_path / "p.json", "-o", tmp_path / "cli.exr")
    image = chiaro.read_image(str(tmp_path / "cli.exr"))
    names = chiaro.read_image_header(str(tmp_path / "cli.exr"))["channel_names"]
    want = {n: image[:, :, i] for i, n in enumerate(names)}
    r = chiaro.Renderer(chiaro.Scene.load(str(path)))
    got = r.render(pattern=str(tmp_path / "p.json"))
    np.testing.assert_array_equal(got["beauty.R"], want["R"])
    for name in ("sun.R", "sun.G", "gobo_uv.R", "gobo_uv.B"):
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    pattern = chiaro.Pattern.load(str(tmp_path / "p.json"))
    np.testing.assert_array_equal(r.render(pattern=pattern)["sun.R"], want["sun.R"])
    # The mask as an array (here the pattern's own): the same; the scene's plane (mask alone): another.
    m = chiaro.read_image(str(tmp_path / "m.png"))
    np.testing.assert_array_equal(r.render(pattern=pattern, mask=m)["sun.R"], want["sun.R"])
    assert not np.array_equal(r.render(mask=m)["sun.R"], want["sun.R"])
    # A scene that gives another plane: the recorded one wins, with a warning naming both.
    other = chiaro.Scene.load(str(path))
    other.set_sun(centre=[0, 0, 0], plane_width=7)
    with pytest.warns(UserWarning, match="not used"):
        lit = chiaro.Renderer(other).render(pattern=pattern)
    np.testing.assert_array_equal(lit["sun.R"], want["sun.R"])
    other.set_sun(direction=[0, 1, 0])
    with pytest.raises(chiaro.InputError, match="fitted for the sun direction"):
        chiaro.Renderer(other).render(pattern=pattern)
    with pytest.raises(chiaro.InputError, match="recorded mask plane"):
        r.render(pattern=pattern, mask=np.ones((16, 16), np.float32))
    with pytest.raises(TypeError, match="pattern must be a chiaro.Pattern"):
        r.render(pattern=3)
