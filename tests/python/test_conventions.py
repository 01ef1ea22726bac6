"""Host conventions of the Python module (numpy, OpenImageIO, pathlib): issue 28's Python items."""
import os
import pathlib

import numpy as np
import pytest

import chiaro


# 1. Integer arrays: normalised as OpenImageIO reads integer files, or refused.

def test_uint8_and_uint16_arrays_are_normalised_as_oiio_reads_files():
    a8 = np.array([[0, 128, 255]], np.uint8)
    np.testing.assert_array_equal(chiaro.value_channel(a8), np.array([[0, 128 / 255, 1]], np.float32))
    a16 = np.array([[0, 32768, 65535]], np.uint16)
    np.testing.assert_array_equal(chiaro.value_channel(a16), np.array([[0, 32768 / 65535, 1]], np.float32))
    # A uint8 guide of 128 is half light, not 128x light: the same pattern as its float twin.
    g = np.full((32, 32), 128, np.uint8)
    g[:, :16] = 0
    a = chiaro.PatternOptimizer(g, width=32, seed=3, max_iterations=3)
    b = chiaro.PatternOptimizer(g.astype(np.float32) / 255, width=32, seed=3, max_iterations=3)
    a.run()
    b.run()
    assert a.pattern().to_json(False) == b.pattern().to_json(False)
    np.testing.assert_array_equal(a.reference_mask(), b.reference_mask())


def test_other_integer_dtypes_are_refused_naming_the_argument():
    with pytest.raises(chiaro.InputError, match="^value_channel: image: an array of int64 has no known scale"):
        chiaro.value_channel(np.ones((4, 4), np.int64))
    with pytest.raises(chiaro.InputError, match="^guide: an array of int32"):
        chiaro.PatternOptimizer(np.ones((4, 4), np.int32), width=32)


def test_a_mask_read_by_oiio_default_uint8_means_what_the_file_means(tmp_path):
    m = np.zeros((16, 16), np.float32)
    m[4:12, 4:12] = 1
    chiaro.write_image(tmp_path / "m.png", m)
    raw = np.asarray(np.round(chiaro.read_image(tmp_path / "m.png") * 255), np.uint8)  # OIIO's read_image() dtype
    np.testing.assert_array_equal(chiaro.value_channel(raw), m)
    weights = chiaro.composite([np.zeros((16, 16)), np.ones((16, 16))], weights=[255 - raw, raw], blend="alpha")
    np.testing.assert_array_equal(weights, m)


def test_non_finite_values_are_refused():
    g = np.ones((8, 8), np.float32)
    g[2, 3] = np.nan
    with pytest.raises(chiaro.InputError, match=r"^guide: the value at row 2, column 3 is not finite \(nan\)"):
        chiaro.PatternOptimizer(g, width=8)


# 4. os.PathLike is a path everywhere.

def test_pathlib_paths_are_accepted_everywhere(tmp_path, small_pattern):
    p = pathlib.Path(small_pattern)
    pattern = chiaro.Pattern.load(p)
    pattern.save(tmp_path / "copy.json", include_timing=False)
    assert (tmp_path / "copy.json").read_bytes() == p.read_bytes()
    chiaro.write_image(tmp_path / "g.png", chiaro.builtin_guide(16, 16))
    assert chiaro.read_image(tmp_path / "g.png").shape == (16, 16)
    assert chiaro.read_image_header(tmp_path / "g.png")["width"] == 16
    opt = chiaro.PatternOptimizer(tmp_path / "g.png", pathlib.Path("builtin:leaf"), width=16, max_iterations=1)
    opt.save(tmp_path / "o.json")
    assert chiaro.Shape.load(pathlib.PurePosixPath("builtin:leaf")).source == "builtin:leaf"
    with pytest.raises(TypeError, match="^read_image: path: expected a path"):
        chiaro.read_image(3)


# 3. One rule for data and colour images.

def test_data_images_are_raw_values_colour_images_srgb_in_integer_files(tmp_path):
    half = np.full((4, 4), 0.5, np.float32)
    chiaro.write_image(tmp_path / "data.png", half)  # a mask, a guide: the value as it is
    assert chiaro.read_image(tmp_path / "data.png")[0, 0] == np.float32(128 / 255)
    chiaro.write_image(tmp_path / "colour.png", half, colour=True)  # linear light, sRGB-encoded
    assert chiaro.read_image(tmp_path / "colour.png")[0, 0] == np.float32(188 / 255)
    assert abs(chiaro.read_image(tmp_path / "colour.png", colour=True)[0, 0] - 0.5) < 0.003
    chiaro.write_image(tmp_path / "colour.exr", half, colour=True)  # float files are linear
    assert chiaro.read_image(tmp_path / "colour.exr", colour=True)[0, 0] == 0.5
    assert chiaro.read_image(tmp_path / "colour.exr")[0, 0] == 0.5


def test_arrays_and_files_composite_alike_when_written_as_colour(tmp_path):
    a = np.full((8, 8, 3), 0.2, np.float32)
    b = np.full((8, 8, 3), 0.8, np.float32)
    w = np.full((8, 8), 0.5, np.float32)
    by_array = chiaro.composite([a, b], weights=[w, w], blend="alpha")
    np.testing.assert_allclose(by_array, 0.5, atol=1e-6)
    chiaro.write_image(tmp_path / "a.png", a, depth="uint16", colour=True)
    chiaro.write_image(tmp_path / "b.png", b, depth="uint16", colour=True)
    chiaro.write_image(tmp_path / "w.png", w, depth="uint16")  # weights are data
    by_path = chiaro.composite([tmp_path / "a.png", tmp_path / "b.png"], weights=[tmp_path / "w.png"] * 2, blend="alpha")
    np.testing.assert_allclose(by_path, 0.5, atol=1e-4)
    # The result written as colour reads back as what composite returned.
    chiaro.write_image(tmp_path / "r.png", by_path, depth="uint16", colour=True)
    np.testing.assert_allclose(chiaro.read_image(tmp_path / "r.png", colour=True), by_path, atol=1e-4)


# 6. set_sun reaches the gobo controls through the scene file's reader; a getter.

def test_set_sun_reaches_the_gobo_controls_as_a_scene_file_does(tmp_path):
    scene = chiaro.Scene.builtin()
    scene.set_sun(wrap="repeat", density=0.5, invert=True, offset=np.array([0.25, -0.5]), rotation=30, scale=2,
                  tint=(1, 0.5, 0.25))
    sun = scene.sun
    assert (sun["wrap"], sun["density"], sun["invert"], sun["offset"], sun["rotation"], sun["scale"], sun["tint"]) == \
        ("repeat", 0.5, True, (0.25, -0.5), 30.0, 2.0, (1.0, 0.5, 0.25))
    before = dict(scene.sun)
    scene.set_sun(**scene.sun)  # the getter's dict is set_sun's keywords
    assert scene.sun == before
    scene.set_sun(tint="#ffffff")  # a colour as a file writes it: sRGB, decoded
    assert scene.sun["tint"] == (1.0, 1.0, 1.0)


def test_set_sun_and_set_render_messages_are_the_scene_files():
    scene = chiaro.Scene.builtin()
    before = scene.sun
    cases = [(dict(wrap="spiral"), 'sun.wrap = "spiral" is not one of: clamp, black, repeat, mirror'),
             (dict(density=2), r"sun.density = 2 is out of range \[0, 1\]"),
             (dict(dnsity=0.5), "sun.dnsity: unknown key"),
             (dict(offset=(1, 2, 3)), "sun.offset: expected an array of 2 numbers"),
             (dict(scale=0), r"sun.scale = 0 is out of range \(0, 1e\+06\]")]
    for kwargs, message in cases:
        with pytest.raises(chiaro.InputError, match="^Scene.set_sun: " + message):
            scene.set_sun(direction=(0, 1, 0), **kwargs)
        assert scene.sun == before  # unchanged on error
    with pytest.raises(chiaro.InputError, match=r"^Scene.set_render: render.spp = 0 is out of range \[1, 4096\]"):
        scene.set_render(spp=0)
    with pytest.raises(chiaro.InputError, match="^Scene.set_render: render.sp: unknown key"):
        scene.set_render(sp=2)
    scene.set_render(width=64, seed=2**64 - 1)
    assert scene.render_settings["width"] == 64 and scene.render_settings["seed"] == 2**64 - 1


# 2. Breeze.frame is bounded by the shot, reports progress and stops on Ctrl-C.

@pytest.fixture(scope="module")
def breeze_pattern():
    opt = chiaro.PatternOptimizer(width=64, seed=2, max_iterations=20)
    opt.run()
    return opt.pattern()


def test_breeze_frames_are_bounded_by_the_shot(breeze_pattern):
    b = chiaro.Breeze(breeze_pattern, frames=10)
    assert b.shot_length == 10
    assert b.frame(10).shape == b.shape == (64, 64)
    for call in (b.frame, b.instances, b.excitations):
        with pytest.raises(chiaro.InputError, match=r": n = 11 is out of range \[0, 10\]"):
            call(11)
        with pytest.raises(chiaro.InputError, match=r": n = -1 is out of range"):
            call(-1)
    with pytest.raises(TypeError, match="^Breeze.frame: n: expected an integer; got float"):
        b.frame(2.5)


def test_breeze_and_soften_report_progress_and_stop_on_request(breeze_pattern):
    b = chiaro.Breeze(breeze_pattern, frames=300)
    seen = []
    b.frame(300, progress=lambda f, m: seen.append((f, m)))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0 and 0 < fractions[0] < 0.5
    assert any(m.startswith("frame ") for _, m in seen) and seen[-1][1].startswith("layer ")
    with pytest.raises(chiaro.Interrupted):
        b.frame(200, progress=lambda f, m: True)
    assert b.current_frame < 200  # stopped on the way
    assert np.array_equal(b.frame(300), chiaro.Breeze(breeze_pattern, frames=300).frame(300))  # and goes on
    with pytest.raises(TypeError, match="^Breeze.frame: progress: the callback returned str"):
        b.frame(3, progress=lambda f, m: "stop")
    messages = []
    chiaro.soften(breeze_pattern, progress=lambda f, m: messages.append(m))
    assert messages == ["sharp layers", "layer 1/2", "layer 2/2"]
    with pytest.raises(chiaro.Interrupted):
        chiaro.soften(breeze_pattern, progress=lambda f, m: True)


# Ctrl-C through a subprocess (issue 28, Python item 2). The child sends SIGINT to itself
# from a thread (the long call runs without the GIL), so it knows when the signal came on
# its own clock, and reports what happened. Nothing here is a bare wall-clock bound, which
# a loaded machine would break: the progress reports after the signal are counted (a call
# stops within one unit of work), and the time from the signal to the KeyboardInterrupt is
# compared with the call's own time, measured in the same child under the same load.
CTRL_C_CHILD = r"""
import os, signal, sys, threading, time, chiaro
kind, at = sys.argv[1], float(sys.argv[2])
opt = chiaro.PatternOptimizer(width=128, seed=2, max_iterations=40)
opt.run()
pattern = opt.pattern()
if kind == "frame":
    N = 1500
    b = chiaro.Breeze(pattern, frames=N)
    def call(progress):
        b.frame(N, progress=progress)
else:
    def call(progress):
        chiaro.soften(pattern, width=1024, height=1024, progress=progress)
reports = []  # (time, fraction) of every progress report
sent = [None]
def progress(f, m):
    reports.append((time.monotonic(), f))
    if sent[0] is None and f >= at:
        go.set()  # the thread sends SIGINT (the call goes on meanwhile, without the GIL)
def interrupt():
    go.wait()
    sent[0] = time.monotonic()
    os.kill(os.getpid(), signal.SIGINT)
full = None
if kind == "soften":  # the whole call first: its own time (soften reports three times only)
    t0 = time.monotonic()
    call(lambda f, m: None)
    full = time.monotonic() - t0
go = threading.Event()
t = threading.Thread(target=interrupt, daemon=True)
t.start()
start = time.monotonic()
try:
    call(progress)
    print("finished", flush=True)
except KeyboardInterrupt:
    end = time.monotonic()
    t.join()
    after = sum(1 for r in reports if r[0] >= sent[0])
    before = [r for r in reports if r[0] < sent[0]]
    if full is None:  # Breeze.frame: its time estimated from the progress before the signal
        full = (before[-1][0] - start) / before[-1][1]
    print("interrupted", end - sent[0], full, after, len(reports), b.current_frame if kind == "frame" else 0, flush=True)
"""


def run_ctrl_c_child(kind, at):
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-c", CTRL_C_CHILD, kind, str(at)], stdout=subprocess.PIPE, text=True,
                         env=dict(os.environ), timeout=120, check=True).stdout
    words = out.split()
    assert words and words[0] == "interrupted", out
    return float(words[1]), float(words[2]), int(words[3]), int(words[4]), int(words[5])


def test_ctrl_c_stops_breeze_frame_within_a_frame():
    # SIGINT once a tenth of frame(1500) is done (a call of about 2 s).
    delay, full, after, reports, frame = run_ctrl_c_child("frame", 0.1)
    assert after <= 2  # stopped within one frame: at most the report of the frame it was in, and one more
    assert 0 < frame < 1500  # stopped in the breeze, before the shot's end
    assert delay < 0.25 * full  # ~0.5 s of a 2-s call at most (the module's docs promise 0.5 s)


def test_ctrl_c_stops_soften_inside_its_blurs():
    # SIGINT at the first report (the sharp layers drawn): the blurs poll between passes.
    delay, full, after, reports, _ = run_ctrl_c_child("soften", 0.01)
    assert after <= 1 and reports < 3  # stopped inside a layer's blur, not at the end
    assert delay < 0.25 * full


# 7, 9, 15. Messages name the argument and the path given; nothing is accepted silently.

def test_messages_name_the_path_and_the_argument(tmp_path):
    with pytest.raises(chiaro.FileError) as caught:
        chiaro.write_image(tmp_path / "no" / "x.exr", np.zeros((2, 2), np.float32))
    assert str(tmp_path / "no" / "x.exr") in str(caught.value) and ".tmp-" not in str(caught.value)
    opt = chiaro.PatternOptimizer(width=16, max_iterations=3)
    with pytest.raises(TypeError, match="^PatternOptimizer.run: callback: the callback returned str"):
        opt.run(callback=lambda s: "stop")
    with pytest.raises(TypeError, match="^PatternOptimizer.run: callback: the callback returned ndarray"):
        opt.run(callback=lambda s: np.zeros(2))
    opt = chiaro.PatternOptimizer(width=16, max_iterations=30)
    assert opt.run(callback=lambda s: np.bool_(True)) == "interrupted" and opt.iterations == 1
    scene = chiaro.Scene.builtin()
    r = chiaro.Renderer(scene, threads=1)
    cases = [(lambda: chiaro.Context(threads=2**40), ValueError, r"^Context: threads = 1099511627776 is out of range"),
             (lambda: chiaro.PatternOptimizer(width=16, threads=2**40), ValueError, "^threads = 1099511627776"),
             (lambda: opt.pattern().render_mask(width=2**40), ValueError, "^render_mask: width = 1099511627776"),
             (lambda: opt.pattern().render_mask(width=float("nan")), TypeError, "^render_mask: width: expected an integer"),
             (lambda: chiaro.soften(opt.pattern(), width=2**40), ValueError, "^soften: width = 1099511627776"),
             (lambda: r.render(seed=-1), ValueError, r"^Renderer: seed = -1 is out of range \[0, 18446744073709551615\]"),
             (lambda: r.render(spp=10**9), ValueError, r"^Renderer: spp = 1000000000 is out of range \[1, 4096\]"),
             (lambda: r.light_view(width=2**40), ValueError, "^Renderer: width = 1099511627776")]
    for call, kind, message in cases:
        with pytest.raises(kind, match=message):
            call()


def test_render_takes_a_mask_array_as_composite_does(tmp_path):
    scene = chiaro.Scene.builtin()
    scene.set_sun(plane_height=8)
    r = chiaro.Renderer(scene, threads=1)
    m = np.zeros((32, 32), np.float32)
    m[:, :16] = 1
    chiaro.write_image(tmp_path / "m.exr", m)
    by_array = r.render(width=24, height=16, spp=1, mask=m, aovs="sun")
    by_path = r.render(width=24, height=16, spp=1, mask=tmp_path / "m.exr", aovs="sun")
    np.testing.assert_array_equal(by_array["sun.R"], by_path["sun.R"])
    assert not np.array_equal(by_array["sun.R"], r.render(width=24, height=16, spp=1, mask=False, aovs="sun")["sun.R"])


def test_a_soften_layer_needs_a_distance(breeze_pattern):
    with pytest.raises(chiaro.InputError, match=r"soften.layer\[0\].distance: missing"):
        chiaro.soften(breeze_pattern, layer=[{"share": 0.5}])


# 11. Scene.add_object refuses what a scene file refuses.

def test_add_object_refuses_bad_input_instead_of_wrapping_or_truncating(tmp_path):
    scene = chiaro.Scene()
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 1]], np.float32)
    cases = [(dict(triangles=np.array([[0, 1, 2**40]])), "triangles: triangle 0 names vertex 1099511627776 of 3"),
             (dict(triangles=np.array([[0, 1, -1]])), "triangles: triangle 0 names vertex -1 of 3"),
             (dict(triangles=np.array([[0, 1, 2.7]])), "triangles: vertex indices must be integers; got dtype float64"),
             (dict(albedo=(-0.1, 0.5, 0.5)), r"albedo component 0 = -0.1 is out of range \[0, 1\]"),
             (dict(spacing=-1, material="interpolative"), r"spacing must be in \[0, 1e6\]"),
             (dict(curve=5, material="interpolative"), "curve must be a ShadingCurve, a preset name or a list"),
             (dict(curve="smooth"), "curve is for material='interpolative' only"),
             (dict(brightness=tmp_path / "missing.cbrt"), "brightness is for material='interpolative' only"),
             (dict(brightness=tmp_path / "missing.cbrt", material="interpolative"), "brightness: no such file"),
             (dict(material="metal"), 'material = "metal" is not one of: lambert, interpolative')]
    for kwargs, message in cases:
        kwargs = dict(kwargs)
        t = kwargs.pop("triangles", [[0, 1, 2]])
        with pytest.raises(chiaro.InputError, match=r"^Scene.add_object\('t'\): " + message):
            scene.add_object("t", v, t, **kwargs)
    assert scene.objects == []
    with pytest.raises(chiaro.InputError, match="triangle 0 names vertex 4294967296 of 3"):
        chiaro.Shape.from_mesh(v, np.array([[0, 1, 2**32]], np.int64))


# 5. Value objects pickle by their file form (multiprocessing fan-out, copy.copy).

def test_patterns_and_shapes_pickle_and_copy(breeze_pattern):
    import copy
    import pickle
    p = pickle.loads(pickle.dumps(breeze_pattern))
    assert p.to_json() == breeze_pattern.to_json()
    assert copy.copy(breeze_pattern).to_json() == breeze_pattern.to_json()
    s = chiaro.Shape.load("builtin:leaf")
    t = pickle.loads(pickle.dumps(s))
    assert (t.source, t.hash) == (s.source, s.hash)
    np.testing.assert_array_equal(t.vertices, s.vertices)
    np.testing.assert_array_equal(t.triangles, s.triangles)
    inst = breeze_pattern.instances[0]
    assert pickle.loads(pickle.dumps(inst)) == inst
    assert pickle.loads(pickle.dumps(chiaro.parameters("sun")[0])) == chiaro.parameters("sun")[0]
