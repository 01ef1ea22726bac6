"""Shared fixtures of chiaro's Python tests (run by ctest: PYTHONPATH=<build>/python, CHIARO_CLI)."""
import os
import subprocess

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


def top_camera(width):
    """A scene file's [[camera]] "top": orthographic, looking down -y from y = 5, `width` wide."""
    return f"""
[[camera]]
name = "top"
type = "orthographic"
position = [0, 5, 0]
direction = [0, -1, 0]
up = [0, 0, -1]
width = {width}
"""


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
