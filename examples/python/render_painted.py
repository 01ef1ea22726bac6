#!/usr/bin/env python3
"""A scene rendered through a light pattern, with a painted brightness.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/render_painted.py --out out/py

The built-in scene's interpolative object first shows its default brightness f_s (the sun
through the soft mask); then its shade is lifted by setting new brightness values, and the
brush strokes of examples/strokes.json are painted on it (as `chiaro paint` would), followed
by one dab where pixel (240, 265) of the main camera's 960x540 image hits it; saved as a .cbrt that `chiaro render` and
`chiaro shade --brightness` read too. Writes
OUT/default.png, OUT/painted.png and OUT/painted.cbrt.
Smaller and faster: --size 160x90 --iterations 40 (the test runs it so).
"""
import argparse
import os

import numpy as np

import chiaro


def srgb(aovs):
    """The beauty of a render as an sRGB-encoded (H, W, 3) array for PNG."""
    rgb = np.stack([aovs["beauty.R"], aovs["beauty.G"], aovs["beauty.B"]], axis=-1).clip(0, 1)
    return np.where(rgb <= 0.0031308, 12.92 * rgb, 1.055 * rgb ** (1 / 2.4) - 0.055).astype(np.float32)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/python", help="output folder")
    ap.add_argument("--size", default="640x360", help="render size WxH")
    ap.add_argument("--iterations", type=int, default=300, help="pattern optimisation iterations")
    a = ap.parse_args()
    width, height = (int(v) for v in a.size.split("x"))
    os.makedirs(a.out, exist_ok=True)

    # The light: the built-in guide -> a leaf pattern -> its soft mask on the sun's plane.
    opt = chiaro.PatternOptimizer(width=256, seed=3, max_iterations=a.iterations)
    opt.run()
    scene = chiaro.Scene.builtin()
    mask = chiaro.LightMask(chiaro.soften(opt.pattern()), scene)

    renderer = chiaro.Renderer(scene)
    painted_object = None
    for name in scene.objects:
        try:
            f_s = renderer.default_brightness(name, mask)
        except chiaro.InputError:
            continue  # not an interpolative object
        painted_object = name
        break
    if painted_object is None:
        raise SystemExit("the built-in scene has no interpolative object")

    default = renderer.render(width=width, height=height, spp=2, mask=mask, view="default")
    chiaro.write_image(os.path.join(a.out, "default.png"), srgb(default))

    # Paint: lift the shade (dark samples gain most), keep the lights.
    scene.set_brightness(painted_object, np.clip(0.35 + 0.65 * f_s, 0.0, 1.0))
    # Brush strokes (camera, pixel path, mode, radius in world units, amount, alpha) ...
    strokes = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "strokes.json")
    done = renderer.paint(strokes, painted_object, mask=mask)
    # ... and one dab at the world point seen through pixel (240, 265) of the main camera.
    hit = renderer.pick(240, 265, "main", width=960, height=540)
    dabbed = bool(hit) and hit["name"] == painted_object
    if dabbed:
        renderer.dab(painted_object, hit["position"], "increase", radius=0.15, amount=0.3, alpha=0.8, mask=mask)
    scene.save_brightness(painted_object, os.path.join(a.out, "painted.cbrt"))
    painted = renderer.render(width=width, height=height, spp=2, mask=mask, view="edited")
    chiaro.write_image(os.path.join(a.out, "painted.png"), srgb(painted))
    print(f"{painted_object}: {f_s.size} samples lifted, {done['dabs'] + dabbed} dabs; wrote {a.out}/default.png, painted.png, painted.cbrt")


if __name__ == "__main__":
    main()
