"""The interpolative material from Python: default brightness, edits, .cbrt load/save, the
three views, against `chiaro render`."""
import numpy as np
import pytest

import chiaro
from conftest import ball_scene

COLOURS = dict(dim="#202080", mid="#c06040", high="#ffffe0")


def scene_text(**material):
    """The ball of conftest.ball_scene in the colours COLOURS (spacing 0.1, a black ambient), with
    more keys of its material."""
    return ball_scene(spacing=0.1, ambient=[0, 0, 0], **{**COLOURS, **material})


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(scene_text())
    return path


def test_default_brightness_edits_and_views(scene_file):
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene, threads=2)
    fs = r.default_brightness("ball")
    assert fs.dtype == np.float32 and fs.ndim == 1 and fs.size > 10
    assert fs.min() >= 0 and fs.max() <= 1 and fs.max() > 0.5 and fs.min() < 0.1  # lit top, dark underside
    np.testing.assert_array_equal(r.default_brightness(0), fs)
    assert scene.brightness("ball") is None
    edited_before = r.render(view="edited")
    default = r.render(view="default")
    np.testing.assert_array_equal(edited_before["beauty.R"], default["beauty.R"])  # no edits: f_s
    lambert = r.render(view="lambert")
    assert not np.array_equal(lambert["beauty.R"], default["beauty.R"])
    scene.set_brightness("ball", np.full(fs.size, 0.5, np.float32))
    np.testing.assert_array_equal(scene.brightness("ball"), np.full(fs.size, 0.5, np.float32))
    edited = r.render(view="edited")
    hit = edited["beauty.A"] > 0
    # s = 0.5 everywhere: the mid colour #c06040 (sRGB values as written), wherever the ball is hit.
    assert np.allclose(edited["s.Y"][hit] / edited["s.A"][hit], 0.5, atol=1e-5)
    np.testing.assert_array_equal(r.render(view="default")["beauty.R"], default["beauty.R"])
    scene.set_brightness("ball", None)
    assert scene.brightness("ball") is None


def test_cbrt_round_trip_equals_the_cli(cli, scene_file, tmp_path):
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene)
    fs = r.default_brightness("ball")
    painted = np.clip(fs * 0.5 + np.linspace(0, 0.5, fs.size, dtype=np.float32), 0, 1)
    scene.set_brightness("ball", painted)
    scene.save_brightness("ball", tmp_path / "ball.cbrt")
    again = chiaro.Scene.load(str(scene_file))
    again.load_brightness("ball", str(tmp_path / "ball.cbrt"))
    np.testing.assert_array_equal(again.brightness("ball"), painted)
    # The CLI renders the scene whose material names the file: the same values.
    (tmp_path / "painted.toml").write_text(scene_text(brightness="ball.cbrt"))
    cli("render", tmp_path / "painted.toml", "--seed", 3, "-o", tmp_path / "cli.exr", "-q")
    image = chiaro.read_image(str(tmp_path / "cli.exr"))
    names = chiaro.read_image_header(str(tmp_path / "cli.exr"))["channel_names"]
    out = chiaro.Renderer(again).render(seed=3)
    for i, n in enumerate(names):
        np.testing.assert_array_equal(out[n if n not in "RGBA" else "beauty." + n], image[:, :, i], err_msg=n)


def test_material_errors(scene_file, tmp_path):
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene)
    with pytest.raises(chiaro.InputError, match="no object 'cube' \\(objects: ball\\)"):
        r.default_brightness("cube")
    with pytest.raises(chiaro.InputError, match="out of range"):
        scene.brightness(3)
    with pytest.raises(chiaro.InputError, match="one per sample"):
        scene.set_brightness("ball", np.zeros(3, np.float32))
    n = r.default_brightness("ball").size
    with pytest.raises(chiaro.InputError, match="not in \\[0, 1\\]"):
        scene.set_brightness("ball", np.full(n, 2.0, np.float32))
    with pytest.raises(chiaro.Error):
        scene.save_brightness("ball", tmp_path / "none.cbrt")  # no edits
    with pytest.raises(chiaro.Error, match="missing.cbrt"):
        scene.load_brightness("ball", tmp_path / "missing.cbrt")
    (tmp_path / "junk.cbrt").write_bytes(b"not a cbrt")
    with pytest.raises(chiaro.Error, match="junk.cbrt"):
        scene.load_brightness("ball", tmp_path / "junk.cbrt")
    assert scene.brightness("ball") is None  # unchanged on error
    plain = chiaro.Scene.builtin()
    with pytest.raises(chiaro.InputError, match="interpolative"):
        plain.brightness(0)


LIST_COLOURS = dict(dim=(0.125, 0.125, 0.5), mid=(0.75, 0.375, 0.25), high=(1.0, 1.0, 0.875))


def test_interpolative_object_from_arrays_renders_as_the_cli(cli, tmp_path):
    (tmp_path / "scene.toml").write_text(scene_text(**LIST_COLOURS))  # the colours as lists
    cli("render", tmp_path / "scene.toml", "-o", tmp_path / "cli.exr", "-q")
    scene = chiaro.Scene()
    m = chiaro.primitive_mesh("sphere")
    scene.add_object("ball", m["vertices"], m["triangles"], normals=m["normals"],
                     uvs=m["uvs"] if len(m["uvs"]) else None, scale=2, material="interpolative",
                     curve=[(0, 0), (1, 1)], spacing=0.1, **LIST_COLOURS)
    scene.set_sun(direction=(0.3, 1, 0.2), up=(0, 0, -1))
    scene.set_ambient(colour=(0, 0, 0))
    scene.set_render(width=24, height=24, spp=1)
    scene.add_camera("top", orthographic=True, position=(0, 5, 0), direction=(0, -1, 0), up=(0, 0, -1), width=2.2)
    out = chiaro.Renderer(scene).render()
    image = chiaro.read_image(str(tmp_path / "cli.exr"))
    names = chiaro.read_image_header(str(tmp_path / "cli.exr"))["channel_names"]
    for i, n in enumerate(names):
        np.testing.assert_array_equal(out[n if n not in "RGBA" else "beauty." + n], image[:, :, i], err_msg=n)
    with pytest.raises(chiaro.InputError, match="not one of: lambert, interpolative"):
        chiaro.Scene().add_object("x", m["vertices"], m["triangles"], material="glass")
