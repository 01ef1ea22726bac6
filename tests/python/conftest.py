"""Shared fixtures of chiaro's Python tests (run by ctest: PYTHONPATH=<build>/python, CHIARO_CLI)."""
import json
import os
import signal
import subprocess
import threading
import time

import pytest

import chiaro


@pytest.fixture(scope="session")
def cli():
    """Runs the chiaro CLI; returns the CompletedProcess (text)."""
    path = os.environ.get("CHIARO_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("CHIARO_CLI is not set to the chiaro program")

    def run(*args, check=True):
        p = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"chiaro {' '.join(map(str, args))} failed ({p.returncode}): {p.stderr}")
        return p

    return run


def toml_value(value):
    """`value` (str, bool, int, float or a list or tuple of them) as a TOML value."""
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(map(toml_value, value)) + "]"
    return repr(value)


def toml_table(header, **keys):
    """A table of a scene file: its `header` ("[sun]", "[[object]]") and a line `key = value` a
    keyword, e.g. toml_table("[render]", size=[24, 16], spp=1)."""
    return f"\n{header}\n" + "".join(f"{key} = {toml_value(value)}\n" for key, value in keys.items())


def top_camera(width, height=5):
    """A scene file's [[camera]] "top": orthographic, looking down -y from y = `height`, `width` wide."""
    return toml_table("[[camera]]", name="top", type="orthographic", position=[0, height, 0], direction=[0, -1, 0],
                      up=[0, 0, -1], width=width)


def scene_toml(sun=None, box=True, width=24, height=16, more=""):
    """The tests' scene file, as tests/helpers.h's scene_toml: [render] of width x height at 1 spp;
    [sun] along (0.2, 1, 0.1) with the keys `sun` (default plane_width = 6); the "ground" plane
    (scale 20) and, if `box`, a unit "box" on it; the camera "main" at (2, 3, 4) looking at the
    origin; then `more` (more objects, cameras or tables)."""
    text = toml_table("[render]", size=[width, height], spp=1)
    text += toml_table("[sun]", direction=[0.2, 1.0, 0.1], **(sun if sun is not None else {"plane_width": 6}))
    text += toml_table("[[object]]", name="ground", primitive="plane", scale=20)
    if box:
        text += toml_table("[[object]]", name="box", primitive="box", translate=[0, 0.5, 0])
    return text + toml_table("[[camera]]", name="main", position=[2, 3, 4], look_at=[0, 0, 0]) + more


def ball_scene(spacing, size=24, ambient=None, **material):
    """A ball of radius 1 (the sphere primitive, radius 0.5, scaled by 2) in the interpolative
    material (linear curve, samples `spacing` apart; more keys of [object.material] as
    `material`) under the sun along (0.3, 1, 0.2), seen from above by top_camera(2.2) at
    size x size pixels: the image centre hits the ball's top (0, 1, 0). `ambient`: the
    ambient colour (default: the scene's)."""
    text = toml_table("[render]", size=[size, size], spp=1)
    text += toml_table("[sun]", direction=[0.3, 1, 0.2], up=[0, 0, -1])
    if ambient is not None:
        text += toml_table("[ambient]", colour=ambient)
    text += toml_table("[[object]]", name="ball", primitive="sphere", scale=2)
    text += toml_table("[object.material]", type="interpolative", curve=[[0, 0], [1, 1]], spacing=spacing, **material)
    return text + top_camera(2.2)


def sigint_after(seconds, before=None):
    """Starts a thread that sends this process SIGINT (as Ctrl-C) after `seconds`, calling
    `before()` just before; returns the thread (join it)."""
    def interrupt():
        time.sleep(seconds)
        if before is not None:
            before()
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=interrupt)
    t.start()
    return t


def cli_error(proc):
    """The message of the CLI's 'error: ...' line."""
    lines = [line for line in proc.stderr.splitlines() if line.startswith("error: ")]
    assert lines, proc.stderr
    return lines[-1][len("error: "):]


@pytest.fixture(scope="session")
def small_pattern(tmp_path_factory):
    """A small optimised pattern (96x96, builtin guide), saved without timing."""
    d = tmp_path_factory.mktemp("pattern")
    opt = chiaro.PatternOptimizer(width=96, height=96, seed=5, max_iterations=40)
    opt.run()
    path = d / "p.json"
    opt.save(str(path), include_timing=False)
    return path
