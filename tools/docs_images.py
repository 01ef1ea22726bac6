#!/usr/bin/env python3
"""Makes every picture of README.md and docs/ (docs/img/*.png) from chiaro itself:

    /usr/bin/python3 tools/docs_images.py BUILD [PART ...] [--out docs/img] [--work DIR]

PART is any of
  demo     the demo's files (`make demo`'s commands at their default sizes): the README's
           strip, the breeze frames, the interpolative material's views, the composite;
  python   the Python tutorial's blocks (docs/tutorial-python.md, run by tests/docs/run_blocks.py)
           and the arrays they write;
  studio   the studio tutorial's action log (docs/tutorial-studio.json) replayed under Xvfb, and
           its screenshots;
  shot     docs/shot.md's pictures: the built-in scene's shot, the painting over it
           (bench/shots/demo_bw.png), the gobo fitted through the pull-back (`pattern --shot`),
           the render through it, and another gobo re-lit in comp through gobo_uv (oiiotool's
           --st_warp, Nuke's STMap);
  blender  the add-on's panels (`make blender-screenshots`'s blender/screenshots.py) and a
           Cycles render through the soft mask (blender/docs_render.py), Blender under Xvfb;
default: all five. `make docs-images` runs it. Every input is built in or in the repository and
every seed fixed, so a rerun writes the same pictures (the studio's screenshots are drawn by
Mesa's llvmpipe: the same pixels on one machine), but for Blender's: blender_optimise.png
shows a modal run stopped by a simulated Esc after a moment (its iteration count depends on
the machine's speed), and Cycles' renders differ at the noise level from run to run (two runs:
26 % of the pixels, by at most 0.055; the cause is not known yet). Each picture is scaled down and
written as 8-bit PNG (a 256-colour palette where that keeps it under 250 KB)."""
import argparse
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MAX_BYTES = 250 * 1024
PYTHON = "/usr/bin/python3"  # Debian's python3 with numpy (a pyenv python3 may come first)


def run(cmd, cwd=None, env=None):
    print("docs-images:", " ".join(cmd), flush=True)
    r = subprocess.run(cmd, cwd=cwd, env=env)
    if r.returncode != 0:
        sys.exit("docs-images: failed (exit %d): %s" % (r.returncode, " ".join(cmd)))


class Images:
    def __init__(self, out, work):
        self.out, self.work = out, work
        os.makedirs(out, exist_ok=True)
        self.written = []

    def tmp(self, name):
        return os.path.join(self.work, "staging", name)

    def finish(self, staged, name):
        """Copies a staged 8-bit PNG to OUT/NAME, as a palette PNG when it is too big."""
        dst = os.path.join(self.out, name)
        if os.path.getsize(staged) > MAX_BYTES:
            pal = staged + ".pal.png"
            run(["ffmpeg", "-v", "error", "-y", "-i", staged, "-filter_complex",
                 "[0]split[a][b];[a]palettegen=max_colors=256:stats_mode=full[p];[b][p]paletteuse=dither=none",
                 "-frames:v", "1", pal])
            staged = pal
        if os.path.getsize(staged) > MAX_BYTES:
            sys.exit("docs-images: %s is %d bytes (more than %d)" % (name, os.path.getsize(staged), MAX_BYTES))
        shutil.copyfile(staged, dst + ".tmp")
        os.replace(dst + ".tmp", dst)  # atomic: a reader never sees half a picture
        self.written.append(dst)
        print("docs-images: wrote %s (%d bytes)" % (dst, os.path.getsize(dst)), flush=True)

    def one(self, src, name, width=None, height=None):
        """SRC scaled to WIDTH (or HEIGHT), grey or RGB, 8-bit PNG, as OUT/NAME."""
        os.makedirs(os.path.dirname(self.tmp(name)), exist_ok=True)
        staged = self.tmp(name)
        cmd = ["oiiotool", src, "--ch", "R,G,B" if channels(src) >= 3 else "0,0,0"]
        if width or height:
            cmd += ["--resize:filter=lanczos3", "%dx%d" % (width or 0, height or 0)]
        run(cmd + ["-d", "uint8", "--nosoftwareattrib", "-o", staged])
        self.finish(staged, name)

    def strip(self, srcs, name, height, pad=6):
        """SRCS side by side, each HEIGHT px tall, PAD px of white between them (ffmpeg's hstack)."""
        os.makedirs(os.path.dirname(self.tmp(name)), exist_ok=True)
        cmd = ["ffmpeg", "-v", "error", "-y"]
        for s in srcs:
            cmd += ["-i", s]
        graph = []
        for i in range(len(srcs)):
            last = i == len(srcs) - 1
            graph.append("[%d]format=rgb24,scale=-1:%d:flags=lanczos%s[s%d]"
                         % (i, height, "" if last else ",pad=iw+%d:ih:0:0:white" % pad, i))
        graph.append("".join("[s%d]" % i for i in range(len(srcs))) + "hstack=inputs=%d" % len(srcs))
        staged = self.tmp(name)
        run(cmd + ["-filter_complex", ";".join(graph), "-frames:v", "1", "-pix_fmt", "rgb24", staged])
        self.finish(staged, name)


def info(path):
    """(width, height, channels) of an image, from oiiotool --info."""
    out = subprocess.run(["oiiotool", "--info", path], capture_output=True, text=True, check=True).stdout
    m = re.search(r"(\d+) x\s+(\d+), (\d+) channel", out)
    if not m:
        sys.exit("docs-images: cannot read the size of %s: %s" % (path, out))
    return int(m.group(1)), int(m.group(2)), int(m.group(3))


def channels(path):
    return info(path)[2]


def size(path):
    return info(path)[:2]


def demo(build, im):
    """`make demo`'s files (its commands and inputs), then the pictures of them."""
    w = os.path.join(im.work, "demo")
    os.makedirs(w, exist_ok=True)
    c = os.path.join(build, "bin", "chiaro")
    ex = os.path.join(ROOT, "examples")
    py = dict(os.environ, PYTHONPATH=os.path.join(build, "python"))
    reuse = os.environ.get("DOCS_IMAGES_REUSE") and os.path.exists(os.path.join(w, "composite.png"))
    make = (lambda *a, **k: None) if reuse else run  # DOCS_IMAGES_REUSE=1: the pictures only
    make([PYTHON, "-c", "import chiaro; chiaro.write_image('guide.png', chiaro.builtin_guide(512, 512), 'uint8')"],
        cwd=w, env=py)  # the default guide of `chiaro pattern` (builtin:ellipse)
    make([c, "pattern", "-o", "pattern.json", "--mask", "mask.png", "-q"], cwd=w)
    make([c, "soften", "pattern.json", "--config", ex + "/soften.toml", "-o", "mask_soft.png", "-q"], cwd=w)
    make([c, "animate", "pattern.json", "--config", ex + "/breeze.toml", "--frames", "1-120x24", "--overwrite",
         "-o", "anim/mask.####.png", "-q"], cwd=w)
    make([c, "render", "--mask", "mask_soft.png", "-o", "render.png", "--id-mask", "ids.png", "-q"], cwd=w)
    make([c, "shade", "--view", "default", "-o", "shade_default.png", "-q"], cwd=w)
    make([c, "paint", "--strokes", ex + "/strokes.json", "-o", "painted.cbrt", "-q"], cwd=w)
    make([c, "shade", "--brightness", "painted.cbrt", "-o", "shade_painted.png", "-q"], cwd=w)
    make([c, "shade", "--view", "lambert", "-o", "shade_lambert.png", "-q"], cwd=w)
    make([c, "render", "-o", "exposure_sun.png", "-q"], cwd=w)
    make([c, "render", "--sun-direction", "0.9,0.35,-0.5", "-o", "exposure_evening.png", "-q"], cwd=w)
    make([c, "composite", "--exposure", "exposure_evening.png", "--exposure", "exposure_sun.png",
         "--exposure", "render.png", "--exposure", "exposure_sun.png", "--exposure", "exposure_evening.png",
         "--mask", "ids.png", "--mask-colors", "#ff0000,#00ff00,#0000ff,#ffff00,#000000",
         "-o", "composite.png", "-q"], cwd=w)
    p = lambda n: os.path.join(w, n)
    im.strip([p("guide.png"), p("mask.png"), p("mask_soft.png"), p("render.png")], "strip_demo.png", 200)
    im.one(p("guide.png"), "demo_guide.png", 256)
    im.one(p("mask.png"), "demo_mask.png", 256)
    im.one(p("mask_soft.png"), "demo_mask_soft.png", 256)
    im.one(p("render.png"), "demo_render.png", 480)
    im.strip([p("anim/mask.%04d.png" % f) for f in (1, 25, 49, 73, 97)], "demo_breeze.png", 150, pad=4)
    im.strip([p("shade_default.png"), p("shade_painted.png"), p("shade_lambert.png")], "demo_material.png", 180)
    im.strip([p("exposure_evening.png"), p("exposure_sun.png"), p("render.png"), p("ids.png"), p("composite.png")],
             "demo_composite.png", 120, pad=4)


def python_part(build, im):
    """The Python tutorial's blocks, run as its test runs them, then the arrays they wrote."""
    w = os.path.join(im.work, "python")
    shutil.rmtree(w, ignore_errors=True)
    run([PYTHON, os.path.join(ROOT, "tests", "docs", "run_blocks.py"), build,
         os.path.join(ROOT, "docs", "tutorial-python.md"), "--keep", w])
    for src, name, width in (("guide.png", "py_guide.png", 200), ("mask.png", "py_mask.png", 200),
                             ("soft.png", "py_soft.png", 200), ("render.png", "py_render.png", 400),
                             ("composite.png", "py_composite.png", 400)):
        im.one(os.path.join(w, src), name, width)
    im.strip([os.path.join(w, "frame_%02d.png" % f) for f in (0, 12, 24, 36)], "py_frames.png", 150, pad=4)


STUDIO_SHOTS = ("lightview", "guide", "optimise", "leaves", "soft", "breeze")


def studio(build, im):
    """The studio tutorial's blocks (docs/tutorial-studio.md: its log docs/tutorial-studio.json
    replayed into a fresh project under Xvfb, then the CLI on the exports); its screenshots."""
    w = os.path.join(im.work, "studio")
    shutil.rmtree(w, ignore_errors=True)
    run([PYTHON, os.path.join(ROOT, "tests", "docs", "run_blocks.py"), build,
         os.path.join(ROOT, "docs", "tutorial-studio.md"), "--keep", w])
    project = os.path.join(w, "my-project")
    for s in STUDIO_SHOTS:
        im.one(os.path.join(project, "shots", s + ".png"), "studio_%s.png" % s, 720)
    im.one(os.path.join(project, "out", "mask_soft.png"), "studio_export_soft.png", 256)


def blender(build, im):
    """The add-on's panels (blender/screenshots.py, as `make blender-screenshots`) and a Cycles
    render of the same scene through the soft mask (blender/docs_render.py)."""
    w = os.path.join(im.work, "blender")
    shutil.rmtree(w, ignore_errors=True)
    os.makedirs(w)
    run([PYTHON, os.path.join(ROOT, "blender", "make_addon_zip.py"), os.path.join(build, "python", "chiaro"),
         os.path.join(build, "lib", "libchiaro_imageio.so"), os.path.join(build, "chiaro_blender.zip")])
    env = dict(os.environ, BLENDER_USER_SCRIPTS=os.path.join(w, "scripts"),
               BLENDER_USER_CONFIG=os.path.join(w, "config"))
    blend = os.path.join(w, "shots.blend")
    shots = os.path.join(w, "shots")
    run(["blender", "-b", "--factory-startup", "-noaudio", "--python-exit-code", "1",
         "-P", os.path.join(ROOT, "blender", "screenshots.py"), "--", "setup", build, blend], env=env)
    run(["xvfb-run", "-a", "-s", "-screen 0 1500x1500x24", "blender", blend, "--enable-event-simulate", "-noaudio",
         "-P", os.path.join(ROOT, "blender", "screenshots.py"), "--", "shoot", build, shots], env=env)
    run(["blender", "-b", blend, "-noaudio", "--python-exit-code", "1",
         "-P", os.path.join(ROOT, "blender", "docs_render.py"), "--", build, w], env=env)
    for n in ("blender_sun_panel", "blender_object_panel", "blender_view3d_panel", "blender_optimise"):
        src = os.path.join(shots, n + ".png")
        wd, _ = size(src)
        im.one(src, n + ".png", min(wd, 900))
    for n in ("cycles_render", "cycles_breeze"):
        im.one(os.path.join(w, n + ".png"), "blender_%s.png" % n, 480)


def shot(build, im):
    """docs/shot.md's pictures: fit the built-in scene's shot to a painting, render the fit,
    and re-light another gobo in comp through the render's gobo_uv layer."""
    w = os.path.join(im.work, "shot")
    os.makedirs(w, exist_ok=True)
    c = os.path.join(build, "bin", "chiaro")
    painting = os.path.join(ROOT, "bench", "shots", "demo_bw.png")
    run([c, "render", "--no-mask", "-o", "plain.png", "-q"], cwd=w)
    run([c, "pattern", "--shot", painting, "--size", "256x256", "--max-iterations", "300", "--no-timing",
         "-o", "pattern.json", "--mask", "gobo.png", "-q"], cwd=w)
    run([c, "render", "--pattern", "pattern.json", "-o", "fit.exr", "-q"], cwd=w)
    # Another gobo for the comp: the default guide's pattern, at the same size.
    run([c, "pattern", "--size", "256x256", "--max-iterations", "300", "--no-timing", "-o", "other.json",
         "--mask", "other.png", "-q"], cwd=w)
    wp, hp = size(os.path.join(w, "plain.png"))
    # The painting over the shot: the shot dimmed, the painting's white added in yellow.
    run(["oiiotool", "plain.png", "--ch", "R,G,B", "--mulc", "0.6", painting, "--ch", "0,0,0",
         "--resize:filter=box", "%dx%d" % (wp, hp), "--mulc", "0.55,0.45,0.1", "--add", "--clamp:min=0:max=1",
         "-d", "uint8", "-o", "painted_over.png"], cwd=w)
    # The fit's render, and the comp: beauty - sun + sun_unmasked x other(gobo_uv), gobo_uv an
    # STMap with v up (flip_t).
    rgb = lambda layer: ["fit.exr", "--ch", "%s.R,%s.G,%s.B" % (layer, layer, layer), "--chnames", "R,G,B"]
    run(["oiiotool"] + rgb("beauty") + ["--colorconvert", "linear", "sRGB", "-d", "uint8", "-o", "fit.png"], cwd=w)
    # (as docs/scene.md "Re-lighting the gobo in comp": --st_warp writes the first image's data
    # window, so the mask's is first padded to cover the render, and the result cut to it)
    wm, hm = size(os.path.join(w, "other.png"))
    window = "0,0,%d,%d" % (max(wp, wm) - 1, max(hp, hm) - 1)
    run(["oiiotool", "other.png", "--crop", window, "fit.exr", "--ch", "gobo_uv.R,gobo_uv.G",
         "--st_warp:filter=triangle:flip_t=1", "--ch", "0,0,0", "--fullpixels", "--cut", "0,0,%d,%d" % (wp - 1, hp - 1),
         "--chnames", "R,G,B", "-o", "warped.exr"], cwd=w)
    run(["oiiotool"] + rgb("beauty") + rgb("sun") + ["--sub"] + rgb("sun_unmasked") + ["warped.exr", "--mul", "--add",
         "--colorconvert", "linear", "sRGB", "-d", "uint8", "-o", "relit.png"], cwd=w)
    p = lambda n: os.path.join(w, n)
    im.strip([p("plain.png"), p("painted_over.png"), p("gobo.png"), p("fit.png")], "shot_strip.png", 200)
    im.strip([p("other.png"), p("relit.png")], "shot_stmap.png", 200)


PARTS = {"demo": demo, "python": python_part, "studio": studio, "shot": shot, "blender": blender}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build", help="the build folder (build/bin/chiaro, build/python)")
    ap.add_argument("parts", nargs="*", help="any of %s (default: all)" % ", ".join(PARTS))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "img"), help="where the pictures go")
    ap.add_argument("--work", help="scratch folder (default BUILD/docs-images)")
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    work = os.path.abspath(a.work or os.path.join(build, "docs-images"))
    for part in a.parts:
        if part not in PARTS:
            ap.error("unknown part %r (parts: %s)" % (part, ", ".join(PARTS)))
    im = Images(os.path.abspath(a.out), work)
    for part in a.parts or list(PARTS):
        PARTS[part](build, im)
    print("docs-images: %d pictures in %s" % (len(im.written), im.out))


if __name__ == "__main__":
    main()
