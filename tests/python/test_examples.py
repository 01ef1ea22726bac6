"""The examples in examples/python run as they stand (small sizes)."""
import os
import subprocess
import sys

import chiaro

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_sketch_to_frames(tmp_path):
    script = os.path.join(ROOT, "examples", "python", "sketch_to_frames.py")
    p = subprocess.run([sys.executable, script, "--out", str(tmp_path), "--size", "96", "--iterations", "30",
                        "--frames", "3"], capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    for name in ["guide.png", "pattern.json", "mask.png", "soft.exr", "frame.0001.png", "frame.0003.png"]:
        assert (tmp_path / name).exists(), name


def test_render_painted(tmp_path):
    script = os.path.join(ROOT, "examples", "python", "render_painted.py")
    p = subprocess.run([sys.executable, script, "--out", str(tmp_path), "--size", "160x90", "--iterations", "40"],
                       capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    for name in ["default.png", "painted.png", "painted.cbrt"]:
        assert (tmp_path / name).exists(), name
    # The painting lifted the shade: the edited render is brighter than the default one.
    default = chiaro.read_image(str(tmp_path / "default.png"))
    painted = chiaro.read_image(str(tmp_path / "painted.png"))
    assert painted.shape == default.shape == (90, 160, 3)
    assert float(painted.mean()) > float(default.mean()) + 1e-3
    # The CLI reads the painted brightness file.
    cli = os.environ.get("CHIARO_CLI")
    if cli:
        r = subprocess.run([cli, "shade", "--brightness", str(tmp_path / "painted.cbrt"), "--size", "32x18", "--spp",
                            "1", "-q", "-o", str(tmp_path / "shade.png")], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
