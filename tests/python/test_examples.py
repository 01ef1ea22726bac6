"""The examples in examples/python run as they stand (small sizes)."""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_sketch_to_frames(tmp_path):
    script = os.path.join(ROOT, "examples", "python", "sketch_to_frames.py")
    p = subprocess.run([sys.executable, script, "--out", str(tmp_path), "--size", "96", "--iterations", "30",
                        "--frames", "3"], capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    for name in ["guide.png", "pattern.json", "mask.png", "soft.exr", "frame.0001.png", "frame.0003.png"]:
        assert (tmp_path / name).exists(), name
