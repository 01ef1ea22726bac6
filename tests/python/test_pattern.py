"""Patterns from Python: the same results as the CLI, parameters, instances, PATTERN.json."""
import json

import numpy as np
import pytest

import chiaro
from conftest import cli_error

ARGS = dict(width=96, height=80, seed=11, max_iterations=30, candidates=6)


def run_cli(cli, tmp_path, *extra):
    out = tmp_path / "cli.json"
    cli("pattern", "--size", "96x80", "--seed", 11, "--max-iterations", 30, "--candidates", 6, "--no-timing",
        "-o", out, "--mask", tmp_path / "cli_mask.png", "-q", *extra)
    return out


def test_same_pattern_bytes_and_mask_as_the_cli(cli, tmp_path):
    cli_json = run_cli(cli, tmp_path)
    opt = chiaro.PatternOptimizer(**ARGS)
    assert opt.run() == "max_iterations"
    opt.save(str(tmp_path / "py.json"), include_timing=False)
    assert (tmp_path / "py.json").read_bytes() == cli_json.read_bytes()
    # The mask: the same PNG bytes when written by the library, and the same float values.
    chiaro.write_image(str(tmp_path / "py_mask.png"), opt.reference_mask(), depth="uint8")
    assert (tmp_path / "py_mask.png").read_bytes() == (tmp_path / "cli_mask.png").read_bytes()
    cli("pattern", "--from", cli_json, "--mask", tmp_path / "cli_mask.exr", "-q")
    np.testing.assert_array_equal(chiaro.read_image(str(tmp_path / "cli_mask.exr")), opt.reference_mask())
    assert opt.pattern().to_json(False).encode() == cli_json.read_bytes()


def test_guide_path_and_thread_count_do_not_change_the_result(cli, tmp_path):
    guide = np.zeros((40, 48, 3), np.float32)
    guide[10:30, 12:36] = (0.2, 0.9, 0.4)
    chiaro.write_image(str(tmp_path / "guide.png"), guide)
    cli_json = run_cli(cli, tmp_path, "--guide", tmp_path / "guide.png", "--threads", 1)
    opt = chiaro.PatternOptimizer(str(tmp_path / "guide.png"), threads=2, **ARGS)
    opt.run()
    opt.save(str(tmp_path / "py.json"), include_timing=False)
    assert (tmp_path / "py.json").read_bytes() == cli_json.read_bytes()
    # The same guide as an array: the same instances (only the guide's record differs).
    arr = chiaro.read_image(str(tmp_path / "guide.png"))
    opt2 = chiaro.PatternOptimizer(arr, **ARGS)
    opt2.run()
    assert opt2.instances == opt.instances
    assert opt2.pattern().guide["source"] == "array"
    # Its hash: FNV-1a 64 of the value channel's float32 samples (what Python-written files record).
    value = np.clip(arr[..., :3].max(axis=2), 0, 1).astype(np.float32)
    h = 0xcbf29ce484222325
    for b in value.tobytes():
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    assert opt2.pattern().guide["hash"] == f"fnv1a64:{h:016x}"


def test_height_follows_the_guide_aspect():
    opt = chiaro.PatternOptimizer(np.ones((50, 100), np.float32), width=64, max_iterations=1)
    assert (opt.width, opt.height) == (64, 32)


def test_step_run_callback_and_budget():
    opt = chiaro.PatternOptimizer(width=64, height=64, seed=2, max_iterations=0, threads=1)
    s = opt.step()
    assert isinstance(s, chiaro.IterationStats) and s.iteration == 1
    seen = []
    assert opt.run(max_iterations=5, callback=lambda st: seen.append(st.iteration)) == "max_iterations"
    assert seen == [2, 3, 4, 5, 6] and opt.iterations == 6
    assert opt.run(callback=lambda st: st.iteration >= 8) == "interrupted"  # True from the callback stops
    assert opt.iterations == 8
    z = opt.z
    assert 0 < z < 1 and opt.reference_mask().shape == (64, 64)


def test_instances_edit_and_set_back():
    opt = chiaro.PatternOptimizer(width=64, height=64, seed=3, max_iterations=20, threads=1)
    opt.run()
    inst = opt.instances
    assert len(inst) > 0 and all(isinstance(i, chiaro.Instance) for i in inst)
    inst[0].scale = 1.5
    inst.append(chiaro.Instance(x=0.1, y=0.9, rot_z=45))
    opt.instances = inst
    assert opt.instances == inst
    p = opt.pattern()
    np.testing.assert_array_equal(p.render_mask(), opt.reference_mask())
    opt.instances = []
    assert opt.instances == [] and float(opt.reference_mask().min()) == 1.0
    with pytest.raises(chiaro.InputError):
        opt.instances = [chiaro.Instance(shape=3)]


def test_locked_instances_are_kept_by_the_optimiser():
    opt = chiaro.PatternOptimizer(width=64, height=64, seed=3, max_iterations=20, threads=1)
    opt.run()
    inst = opt.instances
    inst[0].locked = True
    kept = inst[0]
    assert kept.locked and "locked=True" in repr(kept)
    opt.instances = inst
    opt.run(max_iterations=60)
    assert kept in opt.instances
    assert chiaro.Pattern.from_json(opt.pattern().to_json()).instances == opt.instances


def test_pattern_file_round_trip(small_pattern, tmp_path, cli):
    p = chiaro.Pattern.load(str(small_pattern))
    p.save(str(tmp_path / "again.json"), include_timing=False)
    assert (tmp_path / "again.json").read_bytes() == small_pattern.read_bytes()
    assert p.params["seed"] == 5 and p.guide["source"] == "builtin:ellipse"
    # Re-render at another size: the CLI's bytes.
    cli("pattern", "--from", small_pattern, "--size", "48x48", "--mask", tmp_path / "r.exr", "-q")
    np.testing.assert_array_equal(chiaro.read_image(str(tmp_path / "r.exr")), p.render_mask(48))
    q = chiaro.Pattern.from_json(p.to_json())
    assert q.instances == p.instances and len(q.shapes) == 1


def test_shapes_from_files_and_arrays(tmp_path):
    leaf = chiaro.Shape.load("builtin:leaf")
    assert leaf.vertices.shape[1] == 3 and leaf.triangles.shape == (36, 3)
    tri = chiaro.Shape.from_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    opt = chiaro.PatternOptimizer(shapes=[leaf, tri], width=48, height=48, max_iterations=5, threads=1)
    opt.run()
    assert [s.source for s in opt.shapes] == ["builtin:leaf", "array"]
    obj = tmp_path / "tri.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert chiaro.Shape.load(str(obj)).source == str(obj)


def test_params_are_the_toml_keys():
    opt = chiaro.PatternOptimizer(width=40, height=40, cell_size=0.1, lambda_create=0.25, wrap=True, orient="none",
                                  max_iterations=1, seed=np.uint64(9))
    p = opt.params
    assert (p["cell_size"], p["lambda_create"], p["wrap"], p["orient"], p["seed"]) == (0.1, 0.25, True, "none", 9)
    assert "cell" not in p
    defaults = chiaro.PatternOptimizer(width=40, height=40).params
    assert defaults["candidates"] == 12 and defaults["max_iterations"] == 1000 and defaults["shape_size"] == 0.04


def test_config_file_then_kwargs(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[pattern]\ncell_size = 0.15\ncandidates = 3\n")
    opt = chiaro.PatternOptimizer(config=str(cfg), width=40, height=40, candidates=5)
    assert opt.params["cell_size"] == 0.15 and opt.params["candidates"] == 5


def test_the_former_cell_keyword_is_converted_with_a_warning():
    # cell (pixels) is read as cell_size = cell / width, and a FutureWarning says so.
    with pytest.warns(FutureWarning, match=r"pattern\.cell = 4 \(pixels\).*cell_size = 0\.1 \(4 / width 40\)"):
        opt = chiaro.PatternOptimizer(width=40, height=40, cell=4, max_iterations=1)
    assert opt.params["cell_size"] == 0.1 and "cell" not in opt.params
    with pytest.raises(chiaro.InputError, match="exclude each other"):
        chiaro.PatternOptimizer(width=40, height=40, cell=4, cell_size=0.1)


@pytest.mark.parametrize(
    "key, value, toml_value",
    [
        ("cell", 1, "1"),
        ("cell_size", 0, "0"),
        ("lambda_create", 1.5, "1.5"),
        ("candidates", 2.5, "2.5"),
        ("orient", "sideways", '"sideways"'),
        ("wrap", 1, "1"),
        ("seed", -1, "-1"),
        ("no_such_key", 1, "1"),
    ],
)
def test_bad_parameters_have_the_cli_message(cli, tmp_path, key, value, toml_value):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(f"[pattern]\n{key} = {toml_value}\n")
    p = cli("pattern", "--config", cfg, "-o", tmp_path / "p.json", "-q", check=False)
    assert p.returncode == 2
    cli_message = cli_error(p)
    with pytest.raises(chiaro.InputError) as e:
        chiaro.PatternOptimizer(**{key: value})
    # The CLI names the file and line, Python the class: the rest is the same.
    assert cli_message.startswith(f"{cfg}:2: ")
    assert str(e.value) == "PatternOptimizer: " + cli_message[len(f"{cfg}:2: "):]


def test_inconsistent_parameters_are_refused_as_by_the_cli(cli, tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[pattern]\nscale_min = 3.0\nscale_max = 2.0\n")
    p = cli("pattern", "--config", cfg, "-o", tmp_path / "p.json", "-q", check=False)
    with pytest.raises(chiaro.InputError) as e:
        chiaro.PatternOptimizer(scale_min=3.0, scale_max=2.0)
    assert p.returncode == 2
    # "FILE: message" from the CLI, "PatternOptimizer: message" from Python.
    assert str(e.value).split(": ", 1)[1] == cli_error(p)[len(f"{cfg}: "):]


def test_bad_inputs_raise_chiaro_errors(tmp_path):
    cases = [
        lambda: chiaro.PatternOptimizer(str(tmp_path / "missing.png")),
        lambda: chiaro.PatternOptimizer(shapes=str(tmp_path / "missing.obj")),
        lambda: chiaro.PatternOptimizer(shapes=[]),
        lambda: chiaro.PatternOptimizer(shapes=[42]),
        lambda: chiaro.PatternOptimizer(config=str(tmp_path / "missing.toml")),
        lambda: chiaro.PatternOptimizer(np.zeros((3,), np.float32)),
        lambda: chiaro.PatternOptimizer(width=[1, 2]),
        lambda: chiaro.PatternOptimizer(threads=1000),
        lambda: chiaro.Pattern.load(str(tmp_path / "missing.json")),
        lambda: chiaro.Pattern.from_json("{}", "x.json"),
        lambda: chiaro.Pattern.from_json("not json", "x.json"),
        lambda: chiaro.Shape.from_mesh([[0, 0, 0]], [[0, 1, 2]]),
        lambda: chiaro.Shape.load("builtin:leaf", orient="up"),
    ]
    for make in cases:
        with pytest.raises(chiaro.InputError) as e:
            make()
        assert str(e.value)


def test_pattern_json_messages_match_the_cli(cli, tmp_path, small_pattern):
    doc = json.loads(small_pattern.read_text())
    doc["instances"][0]["scale"] = -1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    p = cli("soften", bad, "-o", tmp_path / "s.png", "-q", check=False)
    with pytest.raises(chiaro.InputError) as e:
        chiaro.Pattern.load(str(bad))
    assert str(e.value) == cli_error(p)


def test_save_to_a_bad_place_is_an_os_error(small_pattern):
    p = chiaro.Pattern.load(str(small_pattern))
    with pytest.raises(chiaro.Error) as e:
        p.save("/proc/no/such/dir/p.json")
    assert isinstance(e.value, (chiaro.FileError, chiaro.InputError)) and "p.json" in str(e.value)


def test_soft_objective_fits_the_soft_mask():
    opt = chiaro.PatternOptimizer(width=64, height=64, seed=3, max_iterations=30, threads=1, objective="soft")
    opt.run()
    assert opt.iterations == 30 and 0 < opt.z < 1
    assert opt.pattern().params["objective"] == "soft"
    # the [soften] it fitted is recorded, so `chiaro soften` of the file alone makes that mask
    recorded = json.loads(opt.pattern().to_json())
    assert recorded["version"] == 4 and recorded["soften"]["sun_diameter"] > 0
    sharp = chiaro.PatternOptimizer(width=64, height=64, seed=3, max_iterations=5, threads=1)
    sharp.run()
    assert "soften" not in json.loads(sharp.pattern().to_json())


def test_max_memory_refuses_a_size_with_the_estimate(cli, tmp_path):
    # The library's estimate of a 256x256 optimisation is a few MB: a budget of 1 MB refuses it.
    with pytest.raises(chiaro.InputError) as e:
        chiaro.PatternOptimizer(width=256, max_memory=1 / 1024)
    message = str(e.value)
    assert "256x256" in message and "needs about" in message and "max_memory" in message
    p = cli("pattern", "--size", "256x256", "--max-memory", str(1 / 1024), "-o", tmp_path / "p.json", "-q",
            check=False)
    assert p.returncode == 2
    # The same estimate, in the same words, from the CLI (only the way to set the budget differs).
    assert cli_error(p).split(" more than ", 1)[0] == message.split(" more than ", 1)[0]
    assert "--max-memory GB" in cli_error(p)
    assert not (tmp_path / "p.json").exists()
    for bad in (0, -1, float("nan")):
        with pytest.raises(chiaro.InputError) as e:
            chiaro.PatternOptimizer(width=64, max_memory=bad)
        assert "max_memory" in str(e.value)
    assert chiaro.PatternOptimizer(width=64, max_memory=1).step().iteration == 1


def test_keywords_and_cli_flags_make_the_same_pattern(cli, tmp_path):
    # The keyword arguments and the CLI's flags are one overrides input of pattern_setup:
    # the same keys and values give the same parameters and the same PATTERN.json bytes.
    flags = tmp_path / "flags.json"
    cli("pattern", "--size", "40x32", "--seed", "18446744073709551615", "--candidates", "5", "--max-iterations", "6",
        "--target-z", "0.01", "--threads", "2", "--no-timing", "-q", "-o", flags)
    opt = chiaro.PatternOptimizer(width=40, height=32, seed=2**64 - 1, candidates=5, max_iterations=6, target_z=0.01,
                                  threads=1)
    assert opt.run() == "max_iterations"
    keywords = tmp_path / "keywords.json"
    opt.save(keywords, include_timing=False)
    assert json.loads(flags.read_text())["parameters"] == opt.params
    assert keywords.read_bytes() == flags.read_bytes()


def test_a_bad_keyword_value_is_a_value_error_naming_the_key():
    for kwargs, words in [
        ({"candidates": 0}, "PatternOptimizer: pattern.candidates = 0 is out of range [1, 1024]"),
        ({"candidates": 2.5}, "PatternOptimizer: pattern.candidates: expected an integer"),
        ({"seed": 2**64}, "PatternOptimizer: pattern.seed = 18446744073709551616: the integer does not fit in 64 bits"),
        ({"candidates": 2**64 - 1}, "PatternOptimizer: pattern.candidates = 18446744073709551615 is out of range [1, 1024]"),
        ({"orient": ["auto"]}, "PatternOptimizer: pattern.orient: unsupported value type list"),
    ]:
        with pytest.raises(ValueError) as e:
            chiaro.PatternOptimizer(**kwargs)
        assert str(e.value) == words


def test_step_runs_the_coarse_stage_as_run_does():
    # Coarse to fine is the optimiser's stepping state (docs/algorithms.md §1.9): step() under
    # an iteration budget gives run()'s bytes, and above working_size it is another result.
    args = dict(width=128, height=128, seed=4, max_iterations=10, candidates=4, threads=2)
    by_run = chiaro.PatternOptimizer(working_size=64, **args)
    assert by_run.run() == "max_iterations"
    by_step = chiaro.PatternOptimizer(working_size=64, **args)
    while by_step.iterations < 10:
        by_step.step()
    assert [(i.x, i.y, i.scale) for i in by_step.instances] == [(i.x, i.y, i.scale) for i in by_run.instances]
    off = chiaro.PatternOptimizer(working_size=0, **args)
    off.run()
    assert [(i.x, i.y) for i in off.instances] != [(i.x, i.y) for i in by_run.instances]
