"""Long calls: Ctrl-C, cancel(), the GIL, memory."""
import os
import threading
import time

import numpy as np
import pytest

import chiaro
from conftest import sigint_after


def slow_optimizer():
    # Big enough that an iteration takes milliseconds, with no iteration limit.
    return chiaro.PatternOptimizer(width=512, height=512, seed=1, max_iterations=0, initial_instances=400, threads=2)


def test_ctrl_c_stops_within_one_iteration_and_keeps_the_pattern():
    opt = slow_optimizer()
    opt.run(max_iterations=3)
    seen = []

    lock = threading.Lock()
    counts = []

    def opt_iterations_at_signal():
        with lock:
            return counts[-1] if counts else 0

    def on_iteration(s):
        with lock:
            counts.append(s.iteration)

    t = sigint_after(0.3, before=lambda: seen.append(opt_iterations_at_signal()))
    with pytest.raises(KeyboardInterrupt):
        opt.run(callback=on_iteration)
    t.join()
    # At most the iteration that was running when the signal came, and the next check.
    assert opt.iterations - seen[0] <= 2
    assert opt.iterations > 3
    before = opt.instances
    assert opt.pattern().stop_reason == "interrupted"
    assert opt.instances == before and len(before) > 0  # nothing lost
    opt.run(max_iterations=1)  # and it goes on
    assert opt.iterations > seen[0]


def test_cancel_from_another_thread():
    # The other thread cancels once the first iteration is done (not after a fixed delay,
    # which a loaded machine may not reach), so the run is interrupted mid-way.
    opt = slow_optimizer()
    first_done = threading.Event()

    def canceller():
        first_done.wait()
        opt.cancel()

    t = threading.Thread(target=canceller)
    t.start()
    t0 = time.monotonic()
    assert opt.run(callback=lambda stats: first_done.set()) == "interrupted"
    assert time.monotonic() - t0 < 5
    t.join()
    assert opt.iterations > 0


def test_a_python_thread_runs_during_an_optimisation():
    opt = slow_optimizer()
    opt.step()
    started = time.monotonic()
    per_iteration = 0.0
    count = [0]
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=counter)
    t.start()
    t0 = time.monotonic()
    opt.run(max_iterations=20)
    elapsed = time.monotonic() - t0
    at_end = count[0]
    stop.set()
    t.join()
    del started, per_iteration
    # A thread that never got the GIL back would count (almost) nothing while step() runs.
    assert at_end > 1000 * elapsed, (at_end, elapsed)


def test_a_second_thread_cannot_enter_a_running_optimizer():
    opt = slow_optimizer()
    errors = []

    def other():
        time.sleep(0.2)
        try:
            opt.step()
        except chiaro.InputError as e:
            errors.append(str(e))
        opt.cancel()

    t = threading.Thread(target=other)
    t.start()
    opt.run()
    t.join()
    assert errors == ["PatternOptimizer: already running in another thread"]


def rss_mb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS")


def assert_rss_stays(one, warm_up, runs):
    """Calls one() `warm_up` times (allocator pools), then `runs` times: RSS grows by < 10 MB."""
    for _ in range(warm_up):
        one()
    before = rss_mb()
    for _ in range(runs):
        one()
    grown = rss_mb() - before
    assert grown < 10.0, f"RSS grew by {grown:.1f} MB"


def test_no_leak_over_1000_optimisers():
    def one():
        opt = chiaro.PatternOptimizer(width=32, height=32, seed=3, max_iterations=10, candidates=4, threads=1)
        opt.run()
        opt.reference_mask()
        _ = opt.instances

    assert_rss_stays(one, warm_up=50, runs=1000)


def thread_count():
    return len(os.listdir("/proc/self/task"))


def test_two_stages_on_one_context_use_only_its_threads(small_pattern):
    base = thread_count()
    ctx = chiaro.Context(threads=2)
    assert ctx.threads == 2 and thread_count() == base + 1  # one worker + the caller
    opt = chiaro.PatternOptimizer(width=256, height=256, max_iterations=0, context=ctx)
    peak = [0]
    stop = threading.Event()

    def soften_loop():
        while not stop.is_set():
            chiaro.soften(str(small_pattern), width=128, context=ctx)
            peak[0] = max(peak[0], thread_count())

    t = threading.Thread(target=soften_loop)
    t.start()
    opt.run(max_iterations=30, callback=lambda s: peak.__setitem__(0, max(peak[0], thread_count())))
    stop.set()
    t.join()
    # The context's worker, plus this test's own Python thread: nothing else was started.
    assert peak[0] <= base + 1 + 1, (base, peak[0])
    assert opt.threads == 2


def test_ctrl_c_stops_a_soft_mask_render(small_pattern):
    t = sigint_after(0.3)
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        for _ in range(1000):
            chiaro.soften(str(small_pattern), width=1024, height=1024)
    assert time.monotonic() - t0 < 30
    t.join()
    assert chiaro.soften(str(small_pattern), width=32).shape == (32, 32)  # usable afterwards


def small_scene():
    """A plane and an interpolative ball, a camera and the sun (the built-in scene's kinds of
    objects at a fraction of its triangles: a Renderer of it builds in milliseconds)."""
    scene = chiaro.Scene()
    plane, ball = chiaro.primitive_mesh("plane"), chiaro.primitive_mesh("sphere")
    scene.add_object("ground", plane["vertices"], plane["triangles"], scale=4)
    scene.add_object("ball", ball["vertices"], ball["triangles"], normals=ball["normals"], translate=(0, 0.5, 0),
                     material="interpolative", spacing=0.1)
    scene.add_camera("main", position=(0, 2, 4), look_at=(0, 0.5, 0))
    scene.set_sun(direction=(0.3, 1, 0.2))  # towards the sun: above the horizon, as a scene file needs
    return scene


def test_no_leak_over_500_renderers():
    scene = small_scene()

    def one():
        r = chiaro.Renderer(scene, threads=1)
        out = r.render(width=16, height=9, spp=1)  # computes the ball's default brightness too
        assert out["beauty.R"].shape == (9, 16) and out["beauty.A"].max() == 1

    assert_rss_stays(one, warm_up=20, runs=500)


def test_an_optimiser_and_a_renderer_on_one_context_use_only_its_threads():
    """As the C++ Threads.TwoStagesOnOneTwoThreadContextStartNoMoreThreadsThanTheContextHas:
    an optimiser stepping in one Python thread and a Renderer rendering in another."""
    base = thread_count()
    ctx = chiaro.Context(threads=2)
    assert thread_count() == base + 1  # its one worker
    scene = chiaro.Scene.builtin()
    opt = chiaro.PatternOptimizer(width=128, height=128, seed=2, max_iterations=0, context=ctx)
    peak = [thread_count()]
    renders = [0]
    last = {}
    stop = threading.Event()
    errors = []

    def render_loop():
        try:
            r = chiaro.Renderer(scene, ctx)  # the BVH is built on the context's threads too
            peak[0] = max(peak[0], thread_count())
            while not stop.is_set() or renders[0] == 0:
                last.update(r.render(width=48, height=27, spp=1))
                renders[0] += 1
                peak[0] = max(peak[0], thread_count())
        except Exception as e:  # reported below
            errors.append(e)

    t = threading.Thread(target=render_loop)
    t.start()
    for _ in range(30):
        opt.step()
        peak[0] = max(peak[0], thread_count())
    stop.set()
    t.join()
    assert not errors, errors
    assert renders[0] > 0 and opt.iterations == 30
    # The context's worker and this test's render thread: nothing else was started.
    assert peak[0] <= base + 1 + 1, (base, peak[0])
    # Sharing a context changes no result.
    alone = chiaro.PatternOptimizer(width=128, height=128, seed=2, max_iterations=0, threads=1)
    for _ in range(30):
        alone.step()
    assert [(i.x, i.y) for i in alone.instances] == [(i.x, i.y) for i in opt.instances]
    image = chiaro.Renderer(scene, threads=1).render(width=48, height=27, spp=1)
    np.testing.assert_array_equal(image["beauty.R"], last["beauty.R"])
    del opt, alone
    t = None
    ctx = None
    assert thread_count() <= base + 1  # the context's worker went with it (or is going)
