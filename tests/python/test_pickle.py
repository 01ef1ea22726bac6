"""Pickling and copying of Scene and PatternOptimizer (Pattern and Shape pickle by their file
form too): value objects by their file form; an optimiser resumes as `chiaro pattern --continue`."""
import copy
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import chiaro
from conftest import scene_toml, toml_table

SCENE = scene_toml(sun={"plane_width": 6, "mask": "masks/sun_mask.png"}, box=False,
                   more=toml_table("[[object]]", name="tri", mesh="meshes/tri.obj", translate=[0, 0.5, 0]))


@pytest.fixture
def scene_file(tmp_path):
    """A scene whose mesh and mask are named relative to its folder."""
    folder = tmp_path / "project"
    (folder / "masks").mkdir(parents=True)
    (folder / "meshes").mkdir()
    (folder / "meshes" / "tri.obj").write_text("v -1 0 -1\nv 1 0 -1\nv 0 1 1\nf 1 2 3\n")
    mask = np.ones((8, 8), np.float32)
    mask[2:6, 2:6] = 0.0
    chiaro.write_image(folder / "masks" / "sun_mask.png", mask)
    (folder / "scene.toml").write_text(SCENE)
    return folder / "scene.toml"


def small_optimizer(**kw):
    return chiaro.PatternOptimizer(width=32, height=24, seed=4, candidates=4, threads=1, **kw)


def test_an_unpickled_optimizer_goes_on_as_the_original():
    opt = small_optimizer()
    opt.run(max_iterations=4)
    for clone in (pickle.loads(pickle.dumps(opt)), copy.copy(opt), copy.deepcopy(opt)):
        assert type(clone) is chiaro.PatternOptimizer and clone is not opt
        assert clone.iterations == 4 and clone.instances == opt.instances and clone.z == opt.z
        assert clone.params == opt.params and clone.shapes[0].vertices.tolist() == opt.shapes[0].vertices.tolist()
    clone = pickle.loads(pickle.dumps(opt))
    opt.run(max_iterations=5)
    clone.run(max_iterations=5)
    assert clone.iterations == opt.iterations == 9
    assert clone.pattern().to_json(include_timing=False) == opt.pattern().to_json(include_timing=False)


def test_pickling_keeps_an_array_guide_a_region_and_the_soft_objective():
    guide = np.linspace(0, 1, 24 * 32, dtype=np.float32).reshape(24, 32)
    opt = small_optimizer(guide=guide, objective="soft")
    opt.set_region(rect=(4, 4, 28, 20))
    opt.run(max_iterations=3)
    clone = pickle.loads(pickle.dumps(opt))
    assert clone.region.tolist() == opt.region.tolist() and clone.z_in_region == opt.z_in_region
    assert np.array_equal(clone.reference_mask(), opt.reference_mask())
    opt.run(max_iterations=3)
    clone.run(max_iterations=3)
    assert clone.pattern().to_json(include_timing=False) == opt.pattern().to_json(include_timing=False)
    with pytest.raises(chiaro.InputError, match="not a pickled"):
        chiaro.PatternOptimizer.__new__(chiaro.PatternOptimizer).__setstate__((2,))


def test_a_scene_pickles_by_its_file_form(scene_file, tmp_path, monkeypatch):
    scene = chiaro.Scene.load(scene_file)
    scene.set_sun(intensity=2.5, density=0.5)
    scene.set_render(spp=2, seed=2**64 - 1)
    scene.set_ambient(sky=(0.1, 0.2, 0.3))
    data = pickle.dumps(scene)
    # Elsewhere (another working directory), the relative mesh and mask still resolve.
    monkeypatch.chdir(tmp_path)
    for clone in (pickle.loads(data), copy.copy(scene), copy.deepcopy(scene)):
        assert clone.path == str(scene_file) and clone.objects == scene.objects and clone.cameras == scene.cameras
        assert clone.sun == scene.sun and clone.render_settings == scene.render_settings
        a = chiaro.Renderer(scene, threads=1).render(spp=1)
        b = chiaro.Renderer(clone, threads=1).render(spp=1)
        assert all(np.array_equal(a[k], b[k]) for k in a)
    built_in = pickle.loads(pickle.dumps(chiaro.Scene.builtin()))
    assert built_in.path == "built-in" and built_in.objects == chiaro.Scene.builtin().objects


def test_a_scene_without_a_file_form_is_refused(scene_file):
    with pytest.raises(TypeError, match="built from arrays"):
        pickle.dumps(chiaro.Scene())
    scene = chiaro.Scene.load(scene_file)
    scene.add_camera("extra", position=(0, 3, 3), look_at=(0, 0, 0))
    with pytest.raises(TypeError, match="added to it"):
        pickle.dumps(scene)


def _run_on(opt, scene, iterations):
    """In a worker process: the optimiser runs on; the scene tells its sun."""
    opt.run(max_iterations=iterations)
    return opt.pattern().to_json(include_timing=False), scene.sun["intensity"], scene.objects


def test_fan_out_through_a_process_pool(scene_file):
    opt = small_optimizer()
    opt.run(max_iterations=2)
    scene = chiaro.Scene.load(scene_file)
    scene.set_sun(intensity=3.0)
    # spawn: a forked child would inherit the parent's thread pool without its threads.
    with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
        text, intensity, objects = pool.submit(_run_on, opt, scene, 3).result(timeout=60)
    opt.run(max_iterations=3)
    assert text == opt.pattern().to_json(include_timing=False)
    assert intensity == 3.0 and objects == ["ground", "tri"]
