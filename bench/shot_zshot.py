#!/usr/bin/python3
"""The z_shot benchmark of issue 27 (bench/RESULTS.md): how well a fit lands the light where
a painting of the shot asks for it.

z_shot = the mean over the sun-facing, unshadowed camera pixels (sun_unmasked > 0) of
|V(p) - sun(p) / sun_unmasked(p)|, V the painting, of the final render through the fitted
mask, after 1, 5 and 20 s of optimisation (pattern --time-limit). Rows:
  shot     chiaro pattern --shot: the pull-back's guide with its weight map n;
  W = 1    the same guide (chiaro shot) fitted without weights;
  direct   the painting itself used as a light-view guide (sanity row);
  sharp+soften  the shot row's sharp pattern softened by `chiaro soften --config SOFTEN`
           (examples/soften.toml; --scene the scene), rendered through that soft mask;
  soft     chiaro pattern --shot --objective soft --config SOFTEN: the soft objective fitted
           through the shot with the same layers, rendered through its own soft mask
           (--soft-mask); --rows soft is short for "sharp+soften,soft";
for the black-and-white and the grey painting of bench/shots/ (bench/shots/make_paintings.py),
on bench/shots/demo.toml and, when the data folder is there, the lion statue
(bench/shots/lion.toml.in). Needs build/bin/chiaro, oiiotool and numpy.

  /usr/bin/python3 bench/shot_zshot.py [--times 1,5,20] [--scenes demo,lion] [--size 256x256]
                   [--rows shot,W = 1,direct | soft] [--paintings bw,grey] [--soften examples/soften.toml]
                   [--iterations 20,80,250]   (iteration counts instead of time limits)
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHIARO = os.path.join(ROOT, "build", "bin", "chiaro")
SHOTS = os.path.join(ROOT, "bench", "shots")


def data_folder():
    for d in (os.path.join(ROOT, "..", "shared", "data"), os.path.join(ROOT, "..", "..", "shared", "data")):
        if os.path.isfile(os.path.join(d, "meshes", "odedstein_lionstatue.obj")):
            return os.path.abspath(d)
    return None


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: " + " ".join(args) + "\n" + r.stderr)
    return r


def read_fits(path, w, h):
    """A one-channel float FITS file as oiiotool writes it: the samples are the file's last
    w * h * 4 bytes, big-endian, bottom row first."""
    d = open(path, "rb").read()
    return np.flipud(np.frombuffer(d[len(d) - w * h * 4:], ">f4").reshape(h, w)).astype(np.float64)


def image_size(path):
    r = run(["oiiotool", "--info", path])
    dims = r.stdout.split(":", 1)[1].split(",")[0].split("x")
    return int(dims[0]), int(dims[1])


def read_channel(image, channel, tmp):
    """One channel of an image (a name such as "sun.G", or an index) as a float (H, W) array."""
    w, h = image_size(image)
    fits = os.path.join(tmp, "channel.fits")
    run(["oiiotool", "--nosoftwareattrib", image, "--eraseattrib", ".*", "--ch", str(channel), "-d", "float", "-o",
         fits])
    return read_fits(fits, w, h)


def read_value(png, tmp):
    """A grey painting's stored value as an (H, W) array in [0, 1]."""
    return read_channel(png, 0, tmp)


def z_shot(render_exr, painting, tmp):
    sun = read_channel(render_exr, "sun.G", tmp)
    un = read_channel(render_exr, "sun_unmasked.G", tmp)
    V = read_value(painting, tmp)
    lit = un > 1e-6
    return float(np.abs(V[lit] - sun[lit] / un[lit]).mean()), int(lit.sum())


def with_view(pattern_json, view):
    """Records a shot's mask plane in a pattern fitted without --shot (so that render
    --pattern lights the same plane)."""
    with open(pattern_json) as f:
        p = json.load(f)
    p["view"] = view
    with open(pattern_json, "w") as f:
        f.write(json.dumps(p, indent=1) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--times", default="1,5,20")
    ap.add_argument("--scenes", default="demo,lion")
    ap.add_argument("--size", default="256x256")
    ap.add_argument("--threads", default="0")
    ap.add_argument("--rows", default="shot,W = 1,direct")
    ap.add_argument("--paintings", default="bw,grey")
    ap.add_argument("--iterations", default="",
                    help="e.g. 20,80,250: fit each row for these iteration counts instead of --times (no time limit)")
    ap.add_argument("--soften", default=os.path.join(ROOT, "examples", "soften.toml"))
    a = ap.parse_args()
    if a.rows == "soft":
        a.rows = "sharp+soften,soft"
    times = [float(t) for t in a.times.split(",")]
    budget = lambda t: ["--time-limit", str(t), "--max-iterations", "0"]
    unit = "s"
    if a.iterations:
        times = [int(n) for n in a.iterations.split(",")]
        budget = lambda n: ["--max-iterations", str(n)]
        unit = "it"
    tmp = tempfile.mkdtemp(prefix="zshot_")
    scenes = {}
    for name in a.scenes.split(","):
        if name == "demo":
            scenes["demo"] = (os.path.join(SHOTS, "demo.toml"), "main")
        elif name == "lion":
            data = data_folder()
            if not data:
                print("lion: skipped (no ../shared/data/meshes/odedstein_lionstatue.obj)")
                continue
            text = open(os.path.join(SHOTS, "lion.toml.in")).read().replace("@DATA@", data)
            path = os.path.join(tmp, "lion.toml")
            open(path, "w").write(text)
            scenes["lion"] = (path, "eye")
    print("scene  painting  row          " + "  ".join("z_shot@%g%s" % (t, unit) for t in times) + "   (pixels)")
    for name, (scene, camera) in scenes.items():
        for kind in a.paintings.split(","):
            painting = os.path.join(SHOTS, "%s_%s.png" % (name, kind))
            if not os.path.exists(painting):
                print("%s %s: no painting %s (bench/shots/make_paintings.py)" % (name, kind, painting))
                continue
            # The pull-back alone, for the W = 1 row and the frame.
            g, w, v = (os.path.join(tmp, x) for x in ("g.exr", "w.exr", "view.json"))
            run([CHIARO, "shot", scene, "--camera", camera, "--painting", painting, "--size", a.size, "-o", g,
                 "--weight-out", w, "--view-out", v, "-q"])
            view = json.load(open(v))
            rows = {row: [] for row in a.rows.split(",")}
            pixels = 0
            for t in times:
                for row in rows:
                    p = os.path.join(tmp, "p.json")
                    common = ["--size", a.size] + budget(t) + ["--threads", a.threads, "-q", "--no-timing", "-o", p]
                    mask = []
                    if row in ("shot", "sharp+soften"):
                        run([CHIARO, "pattern", "--scene", scene, "--camera", camera, "--shot", painting] + common)
                        if row == "sharp+soften":
                            m = os.path.join(tmp, "m.exr")
                            run([CHIARO, "soften", p, "--config", a.soften, "--scene", scene, "-o", m, "-q",
                                 "--threads", a.threads])
                            mask = ["--mask", m]
                    elif row == "soft":
                        m = os.path.join(tmp, "m.exr")
                        run([CHIARO, "pattern", "--scene", scene, "--camera", camera, "--shot", painting, "--objective",
                             "soft", "--config", a.soften, "--soft-mask", m] + common)
                        mask = ["--mask", m]
                    else:
                        run([CHIARO, "pattern", "--guide", g if row == "W = 1" else painting] + common)
                        with_view(p, view)
                    out = os.path.join(tmp, "r.exr")
                    run([CHIARO, "render", scene, "--camera", camera, "--pattern", p, "-o", out, "-q",
                         "--threads", a.threads] + mask)
                    z, pixels = z_shot(out, painting, tmp)
                    rows[row].append(z)
            for row, zs in rows.items():
                print("%-6s %-9s %-12s " % (name, kind, row) + "  ".join("%9.4f" % z for z in zs) +
                      "   (%d)" % pixels, flush=True)


if __name__ == "__main__":
    main()
