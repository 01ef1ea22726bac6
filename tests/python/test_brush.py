"""Brush dabs on the interpolative material from Python: a world-point dab (hand-computed
values), restore, picking, and strokes equal to `chiaro paint` (the .cbrt bytes)."""
import json
import os

import numpy as np
import pytest

import chiaro
from conftest import ball_scene, cli_error

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")

# A ball of radius 1 (the sphere primitive, radius 0.5, scaled by 2) with the interpolative
# material, seen from above by an orthographic camera 2.2 wide: the image centre hits its top
# (0, 1, 0), and the ball covers the disc of radius 10.9 px around the centre of a 24x24 image.
SCENE = ball_scene(spacing=0.2)


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "ball.toml"
    path.write_text(SCENE)
    return path


def distances(scene, centre):
    p = scene.sample_positions("ball")["positions"].astype(np.float64)
    return np.sqrt(((p - np.asarray(centre, np.float64)) ** 2).sum(axis=1))


def test_a_dab_raises_brightness_only_within_its_radius(scene_file):
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene, threads=2)
    n = r.default_brightness("ball").size
    samples = scene.sample_positions("ball")
    assert samples["positions"].shape == (n, 3) and samples["normals"].shape == (n, 3)
    # The centre on a sample (so d = 0 there, w = 1), the radius between sample distances.
    centre = samples["positions"][np.argmax(samples["positions"][:, 1])]  # the top
    d = distances(scene, centre)
    radius = 0.5
    assert np.abs(d - radius).min() > 1e-3  # no sample on the rim, where float rounding decides
    scene.set_brightness("ball", np.full(n, 0.3, np.float32))
    changed = r.dab("ball", centre, "increase", radius=radius, amount=0.4, alpha=0.5)
    s = scene.brightness("ball")
    inside = d < radius
    assert changed == inside.sum() and 5 < changed < n / 4
    # Outside the radius: the same bits.
    np.testing.assert_array_equal(s[~inside], np.float32(0.3))
    # s' = s + (target - s) * alpha * (1 - d^2/r^2)^2, target = min(s + amount, 1) = 0.7.
    expected = 0.3 + (0.7 - 0.3) * 0.5 * (1 - d[inside] ** 2 / radius**2) ** 2
    np.testing.assert_allclose(s[inside], expected, atol=2e-7)
    # Hand-checked: the centre moves by amount * alpha = 0.2 -> 0.5; a sample at d = r/2 by
    # 0.2 * (3/4)^2 = 0.1125 -> 0.4125.
    assert s[np.argmin(d)] == pytest.approx(0.5, abs=1e-7)
    assert chiaro.brush_falloff(radius / 2, radius) == pytest.approx(0.5625, abs=1e-7)
    assert chiaro.brush_falloff(radius, radius) == 0.0
    # Decrease clamps at 0: at the centre with alpha 1 the sample reaches max(0.5 - 0.9, 0).
    r.dab("ball", centre, "decrease", radius=radius, amount=0.9, alpha=1.0)
    assert scene.brightness("ball")[np.argmin(d)] == 0.0
    np.testing.assert_array_equal(scene.brightness("ball")[~inside], np.float32(0.3))


def test_restore_returns_the_default(scene_file):
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene)
    fs = r.default_brightness("ball")
    samples = scene.sample_positions("ball")["positions"]
    centre = samples[len(samples) // 3]
    assert scene.brightness("ball") is None
    # The first dab starts the edits at f_s: outside its radius they are f_s's bits.
    r.dab("ball", centre, "increase", radius=0.6, amount=0.5, alpha=1.0)
    d = distances(scene, centre)
    s = scene.brightness("ball")
    np.testing.assert_array_equal(s[d >= 0.6], fs[d >= 0.6])
    assert np.all(s[d < 0.6] >= fs[d < 0.6]) and np.any(s[d < 0.6] > fs[d < 0.6])
    # Restore with alpha 1 gives f_s at the centre bit for bit, and moves every sample towards it.
    r.dab("ball", centre, "restore", radius=0.6, alpha=1.0)
    after = scene.brightness("ball")
    assert after[np.argmin(d)] == fs[np.argmin(d)]
    assert np.all(np.abs(after - fs) <= np.abs(s - fs))
    # A wide restore (w >= 0.98 within the first radius) a few times: f_s everywhere.
    for _ in range(4):
        r.dab("ball", centre, "restore", radius=6.0)
    np.testing.assert_allclose(scene.brightness("ball"), fs, atol=1e-6)
    # The render shows it: the edited view equals the default view again.
    edited = r.render(view="edited", aovs="brightness")["s.Y"]
    default = r.render(view="default", aovs="brightness")["s.Y"]
    np.testing.assert_allclose(edited, default, atol=1e-5)


def test_bad_dabs_raise_and_change_nothing(scene_file):
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene)
    for kwargs, message in [(dict(radius=0.0), "radius must be positive"), (dict(amount=1.5), "amount must lie in \\[0,1\\]"),
                            (dict(alpha=-0.1), "alpha must lie in \\[0,1\\]")]:
        with pytest.raises(chiaro.InputError, match=message):
            r.dab("ball", (0, 1, 0), **kwargs)
    assert scene.brightness("ball") is None  # no edits were started
    with pytest.raises(chiaro.InputError, match="unknown brush mode 'up'"):
        r.dab("ball", (0, 1, 0), "up")
    with pytest.raises(chiaro.InputError, match="position: expected three finite numbers"):
        r.dab("ball", (0, float("nan"), 0))
    with pytest.raises(chiaro.InputError, match="has no object named 'cube'"):
        r.dab("cube", (0, 1, 0))
    builtin = chiaro.Renderer(chiaro.Scene.builtin())
    with pytest.raises(chiaro.InputError, match="object 'ground' does not have the interpolative material"):
        builtin.dab(0, (0, 0, 0))


def test_pick(scene_file):
    r = chiaro.Renderer(chiaro.Scene.load(str(scene_file)))
    hit = r.pick(12, 12)  # the image centre: the ball's top
    assert hit["object"] == 0 and hit["name"] == "ball"
    np.testing.assert_allclose(hit["position"], (0, 1, 0), atol=1e-5)
    assert r.pick(0.5, 0.5) is None  # a corner: past the ball
    hit = r.pick(24, 24, "top", width=48, height=48)  # the same point in a 48x48 image
    np.testing.assert_allclose(hit["position"], (0, 1, 0), atol=1e-5)
    with pytest.raises(chiaro.InputError, match="no camera named 'side'"):
        r.pick(1, 1, "side")


def test_strokes_equal_chiaro_paint(cli, tmp_path):
    """examples/strokes.json on the built-in scene: the .cbrt bytes of `chiaro paint`, from the
    file, from stroke dicts, and from pick + dab one position at a time."""
    example = os.path.join(EXAMPLES, "strokes.json")
    cli("paint", "--strokes", example, "--object", "figure", "-o", tmp_path / "cli.cbrt", "-q")
    expected = (tmp_path / "cli.cbrt").read_bytes()

    scene = chiaro.Scene.builtin()
    result = chiaro.Renderer(scene).paint(example, "figure")
    positions = sum(len(s["path"]) for s in chiaro.load_strokes(example))
    assert result["dabs"] + result["missed"] == positions and result["dabs"] > 0 and result["samples_changed"] > 0
    scene.save_brightness("figure", tmp_path / "file.cbrt")
    assert (tmp_path / "file.cbrt").read_bytes() == expected

    strokes = json.loads(open(example).read())["strokes"]
    strokes[0]["path"] = np.asarray(strokes[0]["path"], np.float32)  # numpy is fine
    scene = chiaro.Scene.builtin()
    chiaro.Renderer(scene).paint(strokes, "figure")
    scene.save_brightness("figure", tmp_path / "dicts.cbrt")
    assert (tmp_path / "dicts.cbrt").read_bytes() == expected

    scene = chiaro.Scene.builtin()
    r = chiaro.Renderer(scene)
    figure = scene.objects.index("figure")
    for s in chiaro.load_strokes(example):
        w, h = s["size"]
        for x, y in s["path"]:
            hit = r.pick(x, y, s["camera"], width=w, height=h)
            if hit and hit["object"] == figure:
                r.dab(figure, hit["position"], s["mode"], radius=s["radius"], amount=s["amount"], alpha=s["alpha"])
    scene.save_brightness("figure", tmp_path / "dabs.cbrt")
    assert (tmp_path / "dabs.cbrt").read_bytes() == expected


def test_saved_strokes_paint_as_the_cli(cli, scene_file, tmp_path):
    strokes = [dict(camera="top", size=(48, 48), radius=0.4, amount=0.3, alpha=0.6, path=[(20, 24), (24, 24), (28, 26)]),
               dict(camera="top", mode="decrease", radius=0.3, amount=0.5, path=[(8, 8), (9, 9)]),  # render size
               dict(camera="top", mode="restore", radius=0.2, path=[(12, 12), (0.5, 0.5)])]
    chiaro.save_strokes(tmp_path / "s.json", strokes)
    again = chiaro.load_strokes(tmp_path / "s.json")
    assert again[1]["mode"] == "decrease" and again[1]["alpha"] == 1.0 and "size" not in again[1]
    assert [tuple(p) for p in again[0]["path"]] == [(20, 24), (24, 24), (28, 26)]
    cli("paint", scene_file, "--strokes", tmp_path / "s.json", "-o", tmp_path / "cli.cbrt", "-q")
    scene = chiaro.Scene.load(str(scene_file))
    out = chiaro.Renderer(scene).paint(strokes)  # the only interpolative object
    assert out["dabs"] == 6 and out["missed"] == 1  # the corner misses the ball
    scene.save_brightness("ball", tmp_path / "py.cbrt")
    assert (tmp_path / "py.cbrt").read_bytes() == (tmp_path / "cli.cbrt").read_bytes()


def test_bad_strokes_raise_the_cli_message(cli, scene_file, tmp_path):
    bad = {"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "top", "radius": 0, "path": [[1, 2]]}]}
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    message = cli_error(cli("paint", scene_file, "--strokes", tmp_path / "bad.json", "-o", tmp_path / "o.cbrt", check=False))
    r = chiaro.Renderer(chiaro.Scene.load(str(scene_file)))
    with pytest.raises(chiaro.InputError) as e:
        r.paint(str(tmp_path / "bad.json"))
    assert str(e.value) == message
    with pytest.raises(chiaro.InputError, match="^Renderer.paint: strokes\\[0\\].radius = 0 must be positive$"):
        r.paint(bad["strokes"])
    (tmp_path / "cam.json").write_text(json.dumps({**bad, "strokes": [{"camera": "side", "path": [[1, 2]]}]}))
    message = cli_error(cli("paint", scene_file, "--strokes", tmp_path / "cam.json", "-o", tmp_path / "o.cbrt", check=False))
    with pytest.raises(chiaro.InputError) as e:
        r.paint(tmp_path / "cam.json")
    assert str(e.value) == message and "no camera named 'side'" in message
    with pytest.raises(chiaro.InputError, match="\"path\" is missing"):
        r.paint([{"camera": "top"}])
    with pytest.raises(chiaro.InputError, match="not JSON values"):
        r.paint([{"camera": "top", "path": [[1, 2]], "radius": object()}])
    with pytest.raises(chiaro.InputError, match="unknown key 'speed'"):
        chiaro.save_strokes(tmp_path / "x.json", [{"camera": "top", "path": [[1, 2]], "speed": 2}])
    assert not (tmp_path / "x.json").exists()
    assert chiaro.Renderer(chiaro.Scene.load(str(scene_file))).scene.brightness("ball") is None


def test_the_falloff_of_a_dab(scene_file):
    # w(d) by hand at d = r/2: smooth (3/4)^2, linear 1/2, constant 1; 0 at the rim.
    assert chiaro.brush_falloff(0.25, 0.5, "smooth") == pytest.approx(0.5625, abs=1e-7)
    assert chiaro.brush_falloff(0.25, 0.5, falloff="linear") == pytest.approx(0.5, abs=1e-7)
    assert chiaro.brush_falloff(0.25, 0.5, falloff="constant") == 1.0
    assert chiaro.brush_falloff(0.5, 0.5, falloff="constant") == 0.0
    with pytest.raises(chiaro.InputError, match="unknown brush falloff 'soft'"):
        chiaro.brush_falloff(0.1, 0.5, falloff="soft")
    scene = chiaro.Scene.load(str(scene_file))
    r = chiaro.Renderer(scene, threads=2)
    n = r.default_brightness("ball").size
    centre = scene.sample_positions("ball")["positions"][0]
    d = distances(scene, centre)
    radius = 0.5
    inside = d < radius
    for falloff, w in [("linear", 1 - d[inside] / radius), ("constant", np.ones(inside.sum()))]:
        scene.set_brightness("ball", np.full(n, 0.3, np.float32))
        r.dab("ball", centre, "increase", radius=radius, amount=0.4, alpha=0.5, falloff=falloff)
        s = scene.brightness("ball")
        np.testing.assert_allclose(s[inside], 0.3 + 0.4 * 0.5 * w, atol=1e-6)
        np.testing.assert_array_equal(s[~inside], np.float32(0.3))
    before = scene.brightness("ball")
    with pytest.raises(chiaro.InputError, match="unknown brush falloff 'hard'"):
        r.dab("ball", centre, radius=radius, falloff="hard")
    np.testing.assert_array_equal(scene.brightness("ball"), before)
