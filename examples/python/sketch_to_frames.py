#!/usr/bin/env python3
"""A guide sketched with numpy -> a light pattern -> a soft mask -> frames in a breeze.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sketch_to_frames.py --out out/py

Writes OUT/guide.png, OUT/pattern.json, OUT/mask.png, OUT/soft.exr and OUT/frame.####.png.
Smaller and faster: --size 128 --iterations 50 --frames 5 (the test runs it so).
"""
import argparse
import os

import numpy as np

import chiaro


def sketch(width, height):
    """Light where the artist wants it: a bright disc in shade, and a sunny gap top-right."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    u, v = x / width, y / height
    disc = np.clip(1.4 - np.hypot((u - 0.45) / 0.28, (v - 0.55) / 0.32), 0, 1)
    gap = np.clip(1.5 - np.hypot(u - 0.8, v - 0.2) / 0.08, 0, 1)
    return np.maximum(disc, gap).astype(np.float32)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/python", help="output folder")
    ap.add_argument("--size", type=int, default=384, help="pattern width = height, pixels")
    ap.add_argument("--iterations", type=int, default=600, help="optimisation iterations")
    ap.add_argument("--frames", type=int, default=24, help="breeze frames to write")
    ap.add_argument("--seed", type=int, default=7)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)

    guide = sketch(a.size, a.size)
    chiaro.write_image(os.path.join(a.out, "guide.png"), guide)

    opt = chiaro.PatternOptimizer(guide, "builtin:leaf", width=a.size, seed=a.seed, max_iterations=a.iterations)

    def progress(stats):
        if stats.iteration % 100 == 0:
            print(f"iteration {stats.iteration}: z = {stats.z_reference:.4f}, {stats.instances} instances")

    reason = opt.run(callback=progress)  # Ctrl-C stops here with KeyboardInterrupt, keeping the pattern
    print(f"stopped by {reason} after {opt.iterations} iterations, z = {opt.z:.4f}")
    opt.save(os.path.join(a.out, "pattern.json"))
    chiaro.write_image(os.path.join(a.out, "mask.png"), opt.reference_mask())

    pattern = opt.pattern()
    soft = chiaro.soften(pattern, plane_width=8.0, layer=[{"distance": 6.0, "share": 0.6}, {"distance": 14.0, "share": 0.4}])
    chiaro.write_image(os.path.join(a.out, "soft.exr"), soft)
    print(f"soft mask {soft.shape}: mean transmittance {soft.mean():.3f}")

    breeze = chiaro.Breeze(pattern, soften=dict(plane_width=8.0), frames=max(2, a.frames), group_along=0.01)
    for n in range(1, a.frames + 1):
        chiaro.write_image(os.path.join(a.out, f"frame.{n:04d}.png"), breeze.frame(n))
    print(f"wrote {a.frames} frames to {a.out}")


if __name__ == "__main__":
    main()
