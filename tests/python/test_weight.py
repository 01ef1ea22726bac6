"""Weights from Python: PatternOptimizer(weight=...), the weight property, pickling, refusals."""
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
