"""Region optimisation from Python: set_region(rect=/mask=), clear_region, region, z_in_region."""
import threading

import numpy as np
import pytest

import chiaro

ARGS = dict(width=96, height=80, seed=7, candidates=6)


def optimiser_with_pattern():
    opt = chiaro.PatternOptimizer(**ARGS)
    for _ in range(15):
        opt.step()
    return opt


def test_rect_region_leaves_the_outside_unchanged_and_z_inside_falls():
    opt = optimiser_with_pattern()
    before = opt.reference_mask().copy()
    assert opt.region is None
    opt.set_region(rect=(20, 16, 70, 60))
    region = opt.region
    assert region.shape == (80, 96) and region.dtype == np.float32
    expected = np.zeros((80, 96), np.float32)
    expected[16:60, 20:70] = 1
    np.testing.assert_array_equal(region, expected)
    z0 = opt.z_in_region
    for _ in range(30):
        opt.step()
    after = opt.reference_mask()
    outside = region == 0
    np.testing.assert_array_equal(after[outside], before[outside])
    assert not np.array_equal(after[~outside], before[~outside])  # it did change inside
    assert opt.z_in_region < z0
    opt.clear_region()
    assert opt.region is None
    assert opt.z_in_region == pytest.approx(opt.z)


def test_grey_mask_region():
    opt = optimiser_with_pattern()
    before = opt.reference_mask().copy()
    mask = np.zeros((80, 96), np.float32)
    yy, xx = np.mgrid[0:80, 0:96]
    mask[(xx - 48) ** 2 + (yy - 40) ** 2 < 30 ** 2] = 0.25  # grey: any value > 0 is inside
    opt.set_region(mask=mask)
    np.testing.assert_array_equal(opt.region, (mask > 0).astype(np.float32))
    for _ in range(20):
        opt.step()
    outside = mask == 0
    np.testing.assert_array_equal(opt.reference_mask()[outside], before[outside])


def test_same_region_and_seed_give_the_same_bytes():
    masks = []
    for threads in (1, 2):
        opt = chiaro.PatternOptimizer(threads=threads, **ARGS)
        opt.set_region(rect=(10, 10, 60, 50))
        for _ in range(10):
            opt.step()
        masks.append(opt.reference_mask())
    np.testing.assert_array_equal(masks[0], masks[1])


def test_bad_regions_raise_input_error():
    opt = chiaro.PatternOptimizer(**ARGS)
    with pytest.raises(chiaro.InputError, match="exactly one"):
        opt.set_region()
    with pytest.raises(chiaro.InputError, match="exactly one"):
        opt.set_region(rect=(0, 0, 5, 5), mask=np.ones((80, 96), np.float32))
    with pytest.raises(chiaro.InputError, match="four integers"):
        opt.set_region(rect=(0, 0, 5))
    with pytest.raises(chiaro.InputError):
        opt.set_region(rect=(50, 50, 50, 60))  # empty
    with pytest.raises(chiaro.InputError, match="optimisation size is 96x80"):
        opt.set_region(mask=np.ones((10, 10), np.float32))
    with pytest.raises(chiaro.InputError, match="one channel"):
        opt.set_region(mask=np.ones((80, 96, 3), np.float32))
    with pytest.raises(chiaro.InputError):
        opt.set_region(mask=np.zeros((80, 96), np.float32))  # no pixel inside
    assert opt.region is None
    with pytest.raises(TypeError):
        opt.set_region((0, 0, 5, 5))  # keyword only


def test_region_is_refused_while_a_run_is_going():
    opt = chiaro.PatternOptimizer(**ARGS)
    started, release = threading.Event(), threading.Event()
    errors = []

    def callback(stats):
        # Inside the run, from the running thread itself: refused too.
        try:
            opt.set_region(rect=(0, 0, 10, 10))
        except chiaro.InputError as e:
            errors.append(str(e))
        started.set()
        release.wait(10)
        return True

    t = threading.Thread(target=lambda: opt.run(max_iterations=1000, callback=callback))
    t.start()
    assert started.wait(30)
    for call in (lambda: opt.set_region(rect=(0, 0, 10, 10)), opt.clear_region, lambda: opt.z_in_region):
        with pytest.raises(chiaro.InputError, match="already running"):
            call()
    release.set()
    t.join(30)
    assert errors and "already running" in errors[0]
    assert opt.region is None
    opt.set_region(rect=(0, 0, 10, 10))  # allowed again once the run returned
    assert opt.region is not None
