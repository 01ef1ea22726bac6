"""Weights from Python: PatternOptimizer(weight=...), the weight property, pickling, refusals."""
import json
import pickle

import numpy as np
import pytest

import chiaro

ARGS = dict(width=96, height=64, seed=5, candidates=4)


def ramp():
    w = np.tile(np.linspace(0.5, 4.0, 96, dtype=np.float32), (64, 1))
    w[:, :20] = 0
    return w


def instances(opt):
    return [(i.shape, i.x, i.y, i.rot_x, i.rot_y, i.rot_z, i.scale) for i in opt.instances]


def run(n=15, **kw):
    opt = chiaro.PatternOptimizer(**ARGS, **kw)
    for _ in range(n):
        opt.step()
    return opt


def test_a_constant_weight_is_the_unweighted_bytes():
    plain = run()
    for w in (np.ones((64, 96), np.float32), np.full((64, 96), 3, np.uint8)):
        opt = run(weight=w)
        assert opt.weight is None
        assert instances(opt) == instances(plain)


def test_a_weight_is_used_and_survives_pickling():
    w = ramp()
    opt = run(weight=w)
    got = opt.weight
    assert got.shape == (64, 96) and got.dtype == np.float32
    assert np.all(got[:, :20] == 0) and got[0, -1] == pytest.approx(4.0)
    assert instances(opt) != instances(run())
    copy = pickle.loads(pickle.dumps(opt))
    np.testing.assert_array_equal(copy.weight, got)
    for _ in range(5):
        opt.step()
        copy.step()
    assert instances(copy) == instances(opt)


def test_integer_maps_are_scaled_as_data_images():
    # uint8 / 255 (as data images elsewhere): only ratios count, so the same weights as floats.
    w8 = np.zeros((64, 96), np.uint8)
    w8[:, 30:60] = 51
    w8[:, 60:] = 255
    a = run(weight=w8)
    b = run(weight=w8.astype(np.float32) / 255)
    assert a.weight is not None
    assert instances(a) == instances(b)


@pytest.mark.parametrize("bad, words", [
    (np.full((64, 95), 1, np.float32), ["weight", "95x64", "96x64"]),
    (np.full((64, 96, 3), 1, np.float32), ["weight", "one channel"]),
    (np.zeros((64, 96), np.float32), ["weight", "0 everywhere"]),
])
def test_bad_weights_are_refused_naming_weight(bad, words):
    with pytest.raises(ValueError) as e:
        chiaro.PatternOptimizer(**ARGS, weight=bad)
    for w in words:
        assert w in str(e.value)


@pytest.mark.parametrize("value, word", [(-1.0, "negative"), (np.nan, "not a number")])
def test_negative_and_nan_weights_are_refused(value, word):
    w = ramp()
    w[10, 30] = value
    with pytest.raises(ValueError) as e:
        chiaro.PatternOptimizer(**ARGS, weight=w)
    assert "weight" in str(e.value) and word in str(e.value) and "(30, 10)" in str(e.value)


def test_the_saved_weight_is_recorded_as_the_cli_records_it(cli, tmp_path):
    # weight=path: PATTERN.json's "weight" (source, size, file hash) and every other byte as
    # `chiaro pattern --weight`; an array is recorded as source "array" with its content hash.
    w = tmp_path / "w.exr"
    chiaro.write_image(str(w), ramp())
    opt = chiaro.PatternOptimizer(**ARGS, max_iterations=6, weight=str(w))
    assert opt.run() == "max_iterations"
    opt.save(str(tmp_path / "py.json"), include_timing=False)
    cli("pattern", "-q", "--no-timing", "--size", "96x64", "--seed", 5, "--candidates", 4, "--max-iterations", 6,
        "--weight", w, "-o", tmp_path / "cli.json")
    py = (tmp_path / "py.json").read_text()
    assert py == (tmp_path / "cli.json").read_text()
    assert json.loads(py)["weight"] == {"source": str(w), "width": 96, "height": 64,
                                        "hash": json.loads(py)["weight"]["hash"]}
    assert json.loads(py)["version"] == 5
    a = run(n=1, weight=ramp()).pattern()
    assert json.loads(a.to_json())["weight"]["source"] == "array"
    # A constant map weighs nothing and is not recorded (version 4, as the CLI).
    assert "weight" not in json.loads(run(n=1, weight=np.ones((64, 96), np.float32)).pattern().to_json())
    # An array's pattern continued by the CLI: refused, naming --weight.
    a.save(str(tmp_path / "a.json"))
    p = cli("pattern", "-q", "--continue", tmp_path / "a.json", "--max-iterations", 3, "-o", tmp_path / "b.json",
            check=False)
    assert p.returncode == 2 and "--weight MAP" in p.stderr
