"""bench/RESULTS.md "Issue 15 — Blender add-on" (run by hand, not by the tests):

    BLENDER_USER_SCRIPTS=$(mktemp -d) blender -b --factory-startup -noaudio -P blender/bench.py -- BUILD OUT [ROUNDS]

1. Optimise in Blender against `chiaro pattern`, the same guide PNG, parameters and iterations,
   alternated ROUNDS times in this one process: the operator's wall time (Optimise to the
   pattern in its text block) against the CLI's whole process (and each one's own elapsed_s).
   The two patterns are compared byte for byte (timing left out).
2. The gobo's set-up on a 1M-triangle scene (a subdivided grid and a sphere): the scene handed
   to chiaro (build_scene), Light View (frame, scene, 512^2 light view) and Soften and Apply."""
import os
import subprocess
import sys
import time

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
build, out = os.path.abspath(args[0]), os.path.abspath(args[1])
rounds = int(args[2]) if len(args) > 2 else 3
os.makedirs(out, exist_ok=True)
bpy.ops.preferences.addon_install(filepath=os.path.join(build, "chiaro_blender.zip"), overwrite=True)
bpy.ops.preferences.addon_enable(module="chiaro_blender")
import chiaro_blender.bridge as bridge  # noqa: E402
from chiaro_blender.bridge import chiaro  # noqa: E402

cli = os.path.join(build, "bin", "chiaro")
SIZE, ITER, SEED = 256, 300, 1
guide_png = os.path.join(out, "guide.png")
chiaro.write_image(guide_png, chiaro.builtin_guide(SIZE, SIZE), depth="uint8")

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.preferences.addon_enable(module="chiaro_blender")
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
bpy.context.scene.collection.objects.link(sun)
bpy.context.view_layer.objects.active = sun
st = sun.data.chiaro
st.resolution_x = st.resolution_y = SIZE
st.max_iterations, st.seed, st.threads = ITER, SEED, 2
st.guide = bpy.data.images.load(guide_png)
rows = []
for r in range(rounds):
    t0 = time.perf_counter()
    p = subprocess.run([cli, "pattern", "--guide", guide_png, "--size", "%dx%d" % (SIZE, SIZE), "--seed", str(SEED),
                        "--max-iterations", str(ITER), "--threads", "2", "-q",
                        "-o", os.path.join(out, "cli.json")], check=True)
    t_cli = time.perf_counter() - t0
    t0 = time.perf_counter()
    bpy.ops.chiaro.optimise()
    t_op = time.perf_counter() - t0
    pat = chiaro.Pattern.from_json(st.pattern.as_string())
    cli_pat = chiaro.Pattern.load(os.path.join(out, "cli.json"))
    import json
    a, b = json.loads(pat.to_json(include_timing=False)), json.loads(cli_pat.to_json(include_timing=False))
    same = a == b
    diff = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    same_inst = pat.instances == cli_pat.instances
    rows.append((t_cli, t_op, pat.elapsed_s, cli_pat.elapsed_s))
    print("BENCH optimise round %d: cli %.3f s (its optimiser %.3f s), add-on %.3f s (its optimiser %.3f s), same JSON %s (differing keys: %s), same instances %s"
          % (r + 1, t_cli, cli_pat.elapsed_s, t_op, pat.elapsed_s, same, diff, same_inst))
cl = sorted(x[0] for x in rows)[len(rows) // 2]
op = sorted(x[1] for x in rows)[len(rows) // 2]
ce = sorted(x[3] for x in rows)[len(rows) // 2]
ae = sorted(x[2] for x in rows)[len(rows) // 2]
ov = sorted((x[1] - x[2]) / x[2] for x in rows)[len(rows) // 2]
print("BENCH optimise median: add-on optimiser %.3f s, cli optimiser %.3f s (ratio %.3f); the add-on's own share "
      "(operator wall - its optimiser) / its optimiser: %.3f" % (ae, ce, ae / ce, ov))
print("BENCH optimise median: cli %.3f s (optimiser %.3f s), add-on %.3f s, add-on / cli process %.3f, "
      "add-on / cli optimiser %.3f" % (cl, ce, op, op / cl, op / ce))

# 2. 1M triangles.
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.preferences.addon_enable(module="chiaro_blender")
bpy.ops.mesh.primitive_grid_add(x_subdivisions=708, y_subdivisions=708, size=10)
bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=1.0, location=(0, 0, 1.2))
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
bpy.context.scene.collection.objects.link(sun)
sun.rotation_euler = (0.4, 0.2, 0.3)
tris = sum(len(o.data.polygons) * 2 if o.name.startswith("Grid") else sum(len(p.vertices) - 2 for p in o.data.polygons)
           for o in bpy.context.scene.objects if o.type == "MESH")
print("BENCH triangles %d" % tris)
for o in bpy.context.scene.objects:
    o.select_set(o.type == "MESH")
bpy.context.view_layer.objects.active = sun
st = sun.data.chiaro
st.resolution_x = st.resolution_y = 512
st.threads = 2
for r in range(rounds):
    t0 = time.perf_counter()
    h = bridge.build_scene(bpy.context, sun, camera=False)
    t_scene = time.perf_counter() - t0
    t0 = time.perf_counter()
    bpy.ops.chiaro.light_view()
    t_lv = time.perf_counter() - t0
    if r == 0:
        st.max_iterations = 50
        bpy.ops.chiaro.optimise()
    t0 = time.perf_counter()
    bpy.ops.chiaro.soften_apply()
    t_apply = time.perf_counter() - t0
    print("BENCH 1M round %d: build_scene %.3f s, Light View %.3f s, Soften and Apply %.3f s, total set-up %.3f s"
          % (r + 1, t_scene, t_lv, t_apply, t_lv + t_apply))
