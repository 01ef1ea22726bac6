"""CPU time of the hand-over of a 1M-triangle grid (bench/RESULTS.md, "Issue 15 — Blender add-on"):

    BLENDER_USER_SCRIPTS=$(mktemp -d) blender -b --factory-startup -noaudio -P blender/bench_handover.py -- BUILD
"""
import sys
import time

import bpy
import numpy as np

build = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "build"
bpy.ops.preferences.addon_install(filepath=build + "/chiaro_blender.zip", overwrite=True)
bpy.ops.preferences.addon_enable(module="chiaro_blender")
import chiaro_blender.bridge as bridge  # noqa: E402

bpy.ops.mesh.primitive_grid_add(x_subdivisions=708, y_subdivisions=708, size=10)
ob = bpy.context.object
dg = bpy.context.evaluated_depsgraph_get()
for k in range(3):
    c0 = time.process_time()
    ev = ob.evaluated_get(dg)
    me = ev.to_mesh()
    me.calc_loop_triangles()
    me.calc_normals_split()
    ev.to_mesh_clear()
    c1 = time.process_time()
    v, t, n, hd, used, co = bridge.mesh_arrays(ob, dg)  # includes its own to_mesh etc.
    c2 = time.process_time()
    s = bridge.vertex_samples(hd, used, co)
    c3 = time.process_time()
    sc = bridge.chiaro.Scene()
    sc.add_object("g", v, t, normals=n, transform=bridge.B2C @ np.array(ob.matrix_world))
    c4 = time.process_time()
    print("HANDOVER cpu: to_mesh+tris+normals %.3f s, mesh_arrays %.3f s, vertex_samples %.3f s, add_object %.3f s; "
          "%d triangles, %d vertices handed" % (c1 - c0, c2 - c1, c3 - c2, c4 - c3, t.shape[0], v.shape[0]))
