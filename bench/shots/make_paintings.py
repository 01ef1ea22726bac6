#!/usr/bin/python3
"""Makes the z_shot benchmark's paintings (bench/shot_zshot.py) from each scene's camera
render: the objects' pixels come from `chiaro render --id-mask` (object i in colour i:
ground #ff0000, statue or lion #00ff00, ball #0000ff), and regions are painted on them:

  *_bw.png    black and white: light on the upper half of the statue, a lit ellipse on the
              ground, shade everywhere else (the ball in shade);
  *_grey.png  grey: the statue at 0.5, the ball at 0.75, the ground a left-to-right ramp
              from 0.2 to 0.9.

  /usr/bin/python3 bench/shots/make_paintings.py    (writes bench/shots/{demo,lion}_{bw,grey}.png)
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from shot_zshot import CHIARO, data_folder, read_channel, run  # noqa: E402


def read_rgb(png, tmp):
    return np.stack([read_channel(png, c, tmp) for c in range(3)], axis=2)


def write_grey_png(path, v, tmp):
    h, w = v.shape
    pgm = os.path.join(tmp, "p.pgm")
    with open(pgm, "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (w, h))
        f.write(np.clip(np.round(v * 255), 0, 255).astype(np.uint8).tobytes())
    run(["oiiotool", pgm, "-o", path])


def paint(scene, camera, name, tmp):
    ids_png = os.path.join(tmp, name + "_ids.png")
    run([CHIARO, "render", scene, "--camera", camera, "--no-mask", "-q", "-o", os.path.join(tmp, "b.png"),
         "--id-mask", ids_png])
    ids = read_rgb(ids_png, tmp)
    h, w, _ = ids.shape
    ground = (ids[..., 0] > 0.5) & (ids[..., 1] < 0.5) & (ids[..., 2] < 0.5)
    statue = (ids[..., 1] > 0.5) & (ids[..., 0] < 0.5) & (ids[..., 2] < 0.5)
    ball = (ids[..., 2] > 0.5) & (ids[..., 0] < 0.5) & (ids[..., 1] < 0.5)
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    rows = np.nonzero(statue.any(axis=1))[0]
    mid = 0.5 * (rows.min() + rows.max()) if rows.size else h / 2
    ellipse = ((x - 0.3 * w) / (0.22 * w)) ** 2 + ((y - 0.78 * h) / (0.15 * h)) ** 2 <= 1
    bw = np.zeros((h, w))
    bw[statue & (y < mid)] = 1
    bw[ground & ellipse] = 1
    grey = np.zeros((h, w))
    grey[statue] = 0.5
    grey[ball] = 0.75
    grey[ground] = (0.2 + 0.7 * x / (w - 1))[ground]
    write_grey_png(os.path.join(HERE, name + "_bw.png"), bw, tmp)
    write_grey_png(os.path.join(HERE, name + "_grey.png"), grey, tmp)
    print(name, "painted:", w, "x", h)


def main():
    tmp = tempfile.mkdtemp(prefix="paint_")
    paint(os.path.join(HERE, "demo.toml"), "main", "demo", tmp)
    data = data_folder()
    if data:
        scene = os.path.join(tmp, "lion.toml")
        open(scene, "w").write(open(os.path.join(HERE, "lion.toml.in")).read().replace("@DATA@", data))
        paint(scene, "eye", "lion", tmp)
    else:
        print("lion: skipped (no ../shared/data)")


if __name__ == "__main__":
    main()
