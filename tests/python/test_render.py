"""Scenes and rendering from Python: the same float values as the CLI's EXR, masks, views,
cancellation, errors."""
import threading
import time

import numpy as np
import pytest

import chiaro
from conftest import scene_toml, sigint_after, top_camera

SCENE = scene_toml(sun={"plane_width": 6, "mask": "sun_mask.png"}, width=48, height=32, more=top_camera(6))


@pytest.fixture
def scene_file(tmp_path):
    (tmp_path / "scene.toml").write_text(SCENE)
    mask = np.ones((16, 16), np.float32)
    mask[4:12, 4:12] = 0.0  # a square shadow in the middle of the plane
    chiaro.write_image(str(tmp_path / "sun_mask.png"), mask)
    half = np.full((16, 16), 0.5, np.float32)
    chiaro.write_image(str(tmp_path / "half.png"), half)
    return tmp_path / "scene.toml"


def read_exr_channels(path):
    """{channel name: (H, W) array} of an EXR written by chiaro."""
    image = chiaro.read_image(str(path))
    names = chiaro.read_image_header(str(path))["channel_names"]
    assert len(names) == image.shape[2]
    return {n: image[:, :, i] for i, n in enumerate(names)}


def assert_same_as_exr(result, path):
    exr = read_exr_channels(path)
    assert sorted(exr) == sorted(chiaro.exr_channel_names())  # the reader may order channels its own way
    assert list(result) == chiaro.aov_channel_names()
    for name, a in result.items():
        assert a.dtype == np.float32
        np.testing.assert_array_equal(a, exr[name], err_msg=name)
    np.testing.assert_array_equal(result["beauty.R"], exr["R"])




def test_render_equals_the_cli_exr(cli, scene_file, tmp_path):
    cli("render", scene_file, "--seed", 9, "--spp", 4, "--size", "40x24", "-o", tmp_path / "cli.exr", "-q")
    scene = chiaro.Scene.load(str(scene_file))
    assert scene.objects == ["ground", "box"] and scene.cameras == ["main", "top"]
    assert scene.render_settings["width"] == 48
    r = chiaro.Renderer(scene, threads=2)
    out = r.render(width=40, height=24, spp=4, seed=9)
    assert out["beauty.R"].shape == (24, 40)
    assert r.complete and r.rows_done == 24 and r.partial is None
    assert_same_as_exr(out, tmp_path / "cli.exr")
    # The mask darkens part of the sun term: the mask AOV is not all ones.
    assert out["mask.R"].min() < 0.5


def test_camera_mask_and_defaults_equal_the_cli(cli, scene_file, tmp_path):
    cli("render", scene_file, "--camera", "top", "--mask", tmp_path / "half.png", "-o", tmp_path / "top.exr", "-q")
    cli("render", scene_file, "--no-mask", "-o", tmp_path / "nomask.exr", "-q")
    scene = chiaro.Scene.load(scene_file)  # a PathLike
    ctx = chiaro.Context(2)
    r = chiaro.Renderer(scene, ctx)
    assert r.context is ctx and r.threads == 2
    assert_same_as_exr(r.render("top", mask=str(tmp_path / "half.png")), tmp_path / "top.exr")
    mask = chiaro.LightMask.load(tmp_path / "half.png", scene)
    assert (mask.width, mask.height) == (16, 16)
    assert_same_as_exr(r.render("top", mask=mask), tmp_path / "top.exr")
    no_mask = r.render(mask=False)
    assert_same_as_exr(no_mask, tmp_path / "nomask.exr")
    # The same seed: the same values for any thread count.
    one = chiaro.Renderer(scene, threads=1).render(mask=False)
    for k in one:
        np.testing.assert_array_equal(one[k], no_mask[k])


def test_light_view_equals_the_cli(cli, scene_file, tmp_path):
    cli("lightview", scene_file, "--mask", tmp_path / "sun_mask.png", "-o", tmp_path / "lv.exr", "-q")
    r = chiaro.Renderer(chiaro.Scene.load(str(scene_file)))
    out = r.light_view(mask=str(tmp_path / "sun_mask.png"))
    assert out["beauty.R"].shape == (16, 16)
    assert_same_as_exr(out, tmp_path / "lv.exr")


def test_renderer_keeps_the_scene_alive(scene_file):
    r = chiaro.Renderer(chiaro.Scene.load(str(scene_file)))
    import gc
    gc.collect()
    assert r.scene.objects == ["ground", "box"]
    assert r.render(width=8, height=8, mask=False)["Z"].shape == (8, 8)


def test_views_and_bad_input(scene_file):
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene)
    for view in ("edited", "default", "lambert"):
        assert r.render(width=8, height=8, view=view)["beauty.R"].shape == (8, 8)
    with pytest.raises(chiaro.InputError, match="not one of: edited, default, lambert"):
        r.render(view="shiny")
    with pytest.raises(chiaro.InputError, match="nope"):
        r.render("nope")
    with pytest.raises(chiaro.InputError, match="out of range"):
        r.render(width=0)
    with pytest.raises(chiaro.InputError, match="spp"):
        r.render(spp=0)
    with pytest.raises(chiaro.Error, match="missing.png"):
        r.render(mask=str(scene_file.parent / "missing.png"))
    with pytest.raises(chiaro.InputError, match="mask=True"):
        r.render(mask=True)
    with pytest.raises(chiaro.Error, match="missing.toml': no such file"):
        chiaro.Scene.load(str(scene_file.parent / "missing.toml"))
    bad = scene_file.parent / "bad.toml"
    bad.write_text(SCENE.replace("direction = [0.2, 1.0, 0.1]", "direction = [0.2, 1.0]"))
    with pytest.raises(chiaro.InputError, match="sun.direction"):
        chiaro.Scene.load(str(bad))


def test_cancel_returns_the_rows_done(scene_file):
    r = chiaro.Renderer(chiaro.Scene.load(str(scene_file)), threads=1)
    t = threading.Timer(0.3, r.cancel)
    t.start()
    t0 = time.monotonic()
    out = r.render(width=1024, height=2048, spp=64, mask=False)
    t.join()
    assert time.monotonic() - t0 < 60
    assert not r.complete and 0 < r.rows_done < 2048
    assert r.partial is out
    assert np.all(out["beauty.A"][r.rows_done:] == 0)
    assert np.any(out["beauty.A"][:r.rows_done] > 0)
    r.render(width=8, height=8)
    assert r.complete and r.partial is None


def test_ctrl_c_stops_a_render_within_rows(scene_file):
    r = chiaro.Renderer(chiaro.Scene.load(str(scene_file)), threads=1)
    t = sigint_after(0.3)
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        r.render(width=1024, height=2048, spp=64, mask=False)
    assert time.monotonic() - t0 < 60
    t.join()
    assert not r.complete and r.rows_done < 2048
    assert r.partial["beauty.R"].shape == (2048, 1024)
    assert r.render(width=8, height=8)["beauty.R"].shape == (8, 8)  # usable afterwards


def build_array_scene(mask_path):
    """The SCENE of this file, built from arrays as a host would."""
    scene = chiaro.Scene()
    for name, prim, kw in (("ground", "plane", dict(scale=20)), ("box", "box", dict(translate=(0, 0.5, 0)))):
        m = chiaro.primitive_mesh(prim)
        uvs = m["uvs"] if len(m["uvs"]) else None
        n = len(scene.objects)
        assert scene.add_object(name, m["vertices"], m["triangles"], normals=m["normals"], uvs=uvs, **kw) == n
    scene.set_sun(direction=(0.2, 1.0, 0.1), plane_width=6, mask=mask_path)
    scene.set_render(width=48, height=32, spp=1)
    scene.add_camera("main", position=(2, 3, 4), look_at=(0, 0, 0))
    scene.add_camera("top", orthographic=True, position=(0, 5, 0), direction=(0, -1, 0), up=(0, 0, -1), width=6)
    return scene


def test_scene_from_arrays_renders_as_the_cli(cli, scene_file, tmp_path):
    cli("render", scene_file, "--seed", 4, "--spp", 2, "-o", tmp_path / "cli.exr", "-q")
    cli("render", scene_file, "--camera", "top", "-o", tmp_path / "top.exr", "-q")
    scene = build_array_scene(str(tmp_path / "sun_mask.png"))
    assert scene.objects == ["ground", "box"] and scene.cameras == ["main", "top"]
    r = chiaro.Renderer(scene)
    assert_same_as_exr(r.render(seed=4, spp=2), tmp_path / "cli.exr")
    assert_same_as_exr(r.render("top"), tmp_path / "top.exr")
    # The sun may change between renders; the objects only without a Renderer.
    scene.set_sun(direction=(0, 1, 0))
    assert not np.array_equal(r.render("top")["sun.R"], chiaro.read_image(str(tmp_path / "top.exr"))[:, :, 0])
    m = chiaro.primitive_mesh("box")
    with pytest.raises(chiaro.InputError, match="a Renderer of this scene is alive"):
        scene.add_object("box2", m["vertices"], m["triangles"])
    del r
    import gc
    gc.collect()
    assert scene.add_object("box2", m["vertices"], m["triangles"], translate=(2, 0.5, 0)) == 2


def test_scene_from_arrays_bad_input():
    scene = chiaro.Scene()
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 1]], np.float32)
    with pytest.raises(chiaro.InputError, match=r"triangle 0 names vertex 3 of 3"):
        scene.add_object("t", v, [[0, 1, 3]])
    with pytest.raises(chiaro.InputError, match=r"vertices: expected an array of shape \(N, 3\)"):
        scene.add_object("t", v[:, :2], [[0, 1, 2]])
    with pytest.raises(chiaro.InputError, match="no triangles"):
        scene.add_object("t", v, np.zeros((0, 3), np.uint32))
    with pytest.raises(chiaro.InputError, match="not finite"):
        scene.add_object("t", np.array([[0, 0, np.nan], [1, 0, 0], [0, 0, 1]]), [[0, 1, 2]])
    with pytest.raises(chiaro.InputError, match="scale must be non-zero"):
        scene.add_object("t", v, [[0, 1, 2]], scale=0)
    with pytest.raises(chiaro.InputError, match="exactly one of look_at and direction"):
        scene.add_camera("c", position=(0, 1, 5))
    with pytest.raises(chiaro.InputError, match="^Scene.set_sun: sun.up: is parallel to sun.direction"):
        scene.set_sun(direction=(0, 1, 0), up=(0, 2, 0))
    with pytest.raises(chiaro.InputError, match="^Scene.set_sun: sun.direction: the sun is at or below the horizon"):
        scene.set_sun(direction=(0, 0, 1))
    with pytest.raises(chiaro.InputError, match="plane_width"):
        scene.set_sun(plane_width=0)
    # The scene file's range of angular_diameter, [0, 45] (one constant with [soften]'s).
    assert chiaro.SUN_ANGULAR_DIAMETER == pytest.approx(0.53) and chiaro.SUN_ANGULAR_DIAMETER_MAX == 45.0
    with pytest.raises(chiaro.InputError, match=r"^Scene.set_sun: sun.angular_diameter = 46 is out of range \[0, 45\]"):
        scene.set_sun(angular_diameter=46)
    scene.set_sun(angular_diameter=chiaro.SUN_ANGULAR_DIAMETER_MAX)
    scene.set_sun(angular_diameter=chiaro.SUN_ANGULAR_DIAMETER)
    assert scene.add_object("t", v, [[0, 1, 2]]) == 0  # normals filled
    scene.add_camera("c", position=(0, 3, 0), direction=(0, -1, 0), up=(0, 0, -1))
    out = chiaro.Renderer(scene).render(width=8, height=8)
    assert out["beauty.A"].max() > 0


def test_render_releases_the_gil_and_guards_the_scene(scene_file):
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene, threads=1)
    ticks, errors = [0], []
    done = threading.Event()

    def other():
        while not done.is_set():
            ticks[0] += 1
            try:
                scene.set_sun(direction=(0, 1, 0))
            except chiaro.InputError as e:
                errors.append(str(e))
            try:
                r.render(width=4, height=4)
            except chiaro.InputError as e:
                errors.append(str(e))
            time.sleep(0.001)

    t = threading.Thread(target=other)
    t.start()
    time.sleep(0.05)
    while True:  # the other thread's small renders may hold the Renderer for a moment
        try:
            r.render(width=512, height=512, spp=16, mask=False)
            break
        except chiaro.InputError:
            time.sleep(0.001)
    done.set()
    t.join()
    assert ticks[0] > 5  # the other thread ran during the render
    assert any("is rendering this scene in another thread" in e for e in errors)
    assert any("already rendering" in e for e in errors)


def test_add_object_with_a_matrix_equals_the_placement(scene_file, tmp_path):
    def scene_with(**kw):
        scene = chiaro.Scene()
        m = chiaro.primitive_mesh("box")
        scene.add_object("box", m["vertices"], m["triangles"], normals=m["normals"], **kw)
        g = chiaro.primitive_mesh("plane")
        scene.add_object("ground", g["vertices"], g["triangles"], normals=g["normals"], scale=20)
        scene.add_camera("main", position=(2, 3, 4), look_at=(0, 0, 0))
        scene.set_sun(direction=(0.2, 1.0, 0.1))
        return chiaro.Renderer(scene).render(width=32, height=24)

    c, s_ = np.cos(np.radians(30)), np.sin(np.radians(30))
    # scale 2 in x, then 30 degrees about y, then translate: M = T * Ry * S (column vectors).
    matrix = np.array([[c * 2, 0, s_, 0.25], [0, 1, 0, 0.5], [-s_ * 2, 0, c, -0.5], [0, 0, 0, 1]])
    a = scene_with(transform=matrix)
    b = scene_with(translate=(0.25, 0.5, -0.5), rotate=(0, 30, 0), scale=(2, 1, 1))
    for k in ("beauty.R", "beauty.A", "N.X", "N.Y", "N.Z", "Z"):
        np.testing.assert_allclose(a[k], b[k], atol=2e-4, err_msg=k)
    m = chiaro.primitive_mesh("box")
    with pytest.raises(chiaro.InputError, match="not both"):
        chiaro.Scene().add_object("b", m["vertices"], m["triangles"], transform=np.eye(4), scale=2)
    with pytest.raises(chiaro.InputError, match="singular"):
        chiaro.Scene().add_object("b", m["vertices"], m["triangles"], transform=np.diag([1.0, 0, 1, 1]))
    with pytest.raises(chiaro.InputError, match="4x4 affine"):
        chiaro.Scene().add_object("b", m["vertices"], m["triangles"], transform=np.ones((4, 4)))


def test_light_mask_from_an_array_equals_the_file(scene_file, tmp_path):
    scene = chiaro.Scene.load(str(scene_file))
    soft = chiaro.soften(chiaro.PatternOptimizer(width=32, height=32, seed=2, max_iterations=5).pattern(), width=32)
    chiaro.write_image(str(tmp_path / "soft.exr"), soft)
    r = chiaro.Renderer(scene)
    from_array = r.render("top", mask=chiaro.LightMask(soft, scene))
    from_file = r.render("top", mask=str(tmp_path / "soft.exr"))
    for k in from_file:
        np.testing.assert_array_equal(from_array[k], from_file[k], err_msg=k)
    assert chiaro.LightMask(np.ones((8, 8, 3), np.float32), scene).width == 8
    with pytest.raises(chiaro.InputError, match="not finite|finite"):
        chiaro.LightMask(np.full((8, 8), np.nan, np.float32), scene)
    wide = scene_file.parent / "wide.toml"
    wide.write_text(SCENE.replace("plane_width = 6", "plane_width = 6\nplane_height = 3"))
    with pytest.raises(chiaro.InputError, match="expected a mask of 8x4 pixels"):
        chiaro.LightMask(np.ones((8, 8), np.float32), chiaro.Scene.load(str(wide)))  # aspect disagrees


def test_aov_selection(scene_file):
    r = chiaro.Renderer(chiaro.Scene.load(str(scene_file)))
    full = r.render(width=16, height=12)
    some = r.render(width=16, height=12, aovs=["beauty", "depth"])
    assert list(some) == ["beauty.R", "beauty.G", "beauty.B", "beauty.A", "Z"]
    for k in some:
        np.testing.assert_array_equal(some[k], full[k])
    assert list(r.render(width=4, height=4, aovs="normal")) == ["N.X", "N.Y", "N.Z"]
    assert "Z" in r.light_view(width=8, height=8, aovs=("depth",))
    with pytest.raises(chiaro.InputError, match="is not one of: beauty"):
        r.render(aovs=["glow"])
    with pytest.raises(chiaro.InputError, match="at least one"):
        r.render(aovs=[])


def stmap(mask, u, v):
    """What a compositor's STMap does: the mask (H, W) at (u, v) (v up), bilinear between
    pixel centres (x + 0.5) / W, edges clamped."""
    h, w = mask.shape
    x = u * w - 0.5
    y = (1 - v) * h - 0.5
    x0 = np.floor(x).astype(int)
    y0 = np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    def t(i, j):
        return mask[np.clip(j, 0, h - 1), np.clip(i, 0, w - 1)]
    return (t(x0, y0) * (1 - fx) + t(x0 + 1, y0) * fx) * (1 - fy) + (t(x0, y0 + 1) * (1 - fx) + t(x0 + 1, y0 + 1) * fx) * fy


def test_render_gobo_uv_relights_the_sun(scene_file):
    # The top view of the plane under the scene's 16 x 16 mask (clamped beyond the plane),
    # 1 spp: gobo_uv is where each pixel looked the mask up (B = 1 on the lit ground, 0 in
    # the box's shadow) and sun_unmasked x mask(gobo_uv) is the rendered sun.
    rng = np.random.default_rng(5)
    mask = rng.uniform(0.1, 1.0, (16, 16)).astype(np.float32)
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene, threads=2)
    out = r.render("top", width=48, height=32, spp=1, mask=mask)
    assert [k for k in out if k.startswith("gobo_uv")] == ["gobo_uv.R", "gobo_uv.G", "gobo_uv.B"]
    u, v, b = out["gobo_uv.R"], out["gobo_uv.G"], out["gobo_uv.B"]
    assert set(np.unique(b)) == {0.0, 1.0}
    np.testing.assert_array_equal(b, (out["sun_unmasked.G"] > 0).astype(np.float32))
    assert np.all(u[b == 0] == 0) and np.all(v[b == 0] == 0)
    assert (b == 1).mean() > 0.8
    # v up: the image's top row looks up higher v than its bottom row.
    assert v[0][b[0] == 1].min() > v[-1][b[-1] == 1].max()
    for c in "RGB":
        np.testing.assert_allclose(out["sun." + c], out["sun_unmasked." + c] * stmap(mask, u, v), atol=1e-5)
    # The group alone; without a mask nothing looks one up.
    only = r.render("top", width=48, height=32, spp=1, mask=mask, aovs=["gobo_uv"])
    assert list(only) == ["gobo_uv.R", "gobo_uv.G", "gobo_uv.B"]
    np.testing.assert_array_equal(only["gobo_uv.G"], v)
    assert not r.render("top", width=48, height=32, spp=1, mask=False, aovs="gobo_uv")["gobo_uv.B"].any()
