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
