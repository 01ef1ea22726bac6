"""The interpolative material, headless: Set Up Material, Initialise Brightness (the attribute
equals chiaro's default s at the vertices), Restore (selection and brush), the shading
curve's lookup texture against chiaro's curve, .cbrt export/import, and an attribute edit ->
export -> chiaro's shade (Renderer.render, view 'edited', from the .cbrt) against Cycles'
render of the node group."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import *  # noqa: E402,F403

sc = empty_scene()
import chiaro_blender.bridge as bridge  # noqa: E402
import chiaro_blender.material as material  # noqa: E402
from chiaro_blender.bridge import chiaro  # noqa: E402
from mathutils.kdtree import KDTree  # noqa: E402

bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=0.5, location=(0.1, -0.2, 0.6))
ball = bpy.context.object
bpy.ops.object.shade_smooth()
light_dir = Vector((0.3, -0.2, 1.0)).normalized()
sun = add_sun(light_dir, energy=3.0)
activate(ball)
ball.chiaro.curve = "LINEAR"
assert bpy.ops.chiaro.setup_material() == {"FINISHED"}, "setup_material runs"
assert ball.active_material.node_tree.nodes.get("Group").node_tree.name.startswith(material.GROUP), "the material uses the node group"
a = ball.data.attributes[bridge.BRIGHTNESS_ATTRIBUTE]
assert a.data_type == "FLOAT_COLOR" and a.domain == "POINT", "the brightness attribute is a FLOAT_COLOR point attribute"
assert bpy.ops.chiaro.initialise_brightness() == {"FINISHED"}, "initialise_brightness runs"
s = material.read_attribute(ball)
nrm = np.empty(len(ball.data.vertices) * 3, np.float32)
ball.data.vertices.foreach_get("normal", nrm)
ndotl = nrm.reshape(-1, 3) @ np.array(light_dir, np.float32)
lit, dark = ndotl > 0.02, ndotl < -0.02
err = float(np.abs(s[lit] - ndotl[lit]).max())
figure("brightness_linear_vs_ndotl_max_err", "%.2e" % err)
assert err < 1e-3 and float(np.abs(s[dark]).max()) == 0.0, "linear curve, no shadows: s = max(0, n.l) at the vertices (max error %.2e)" % err


def check_against_chiaro(tag):
    """The attribute against chiaro's default s at its samples, matched by world position."""
    s = material.read_attribute(ball)
    it = material.Interp(bpy.context, ball)
    r = chiaro.Renderer(it.scene)
    default = r.default_brightness(ball.name)
    pos = it.scene.sample_positions(ball.name)["positions"]
    assert len(default) == pos.shape[0], "one default value per sample"
    kd = KDTree(len(ball.data.vertices))
    for v in ball.data.vertices:
        kd.insert(ball.matrix_world @ v.co, v.index)
    kd.balance()
    worst, far = 0.0, 0.0
    for k in range(pos.shape[0]):
        co, idx, dist = kd.find(bridge.to_blender(pos[k]))
        far = max(far, dist)
        worst = max(worst, abs(float(s[idx]) - float(default[k])))
    figure("brightness_%s_vs_chiaro_max_err" % tag, "%.2e" % worst)
    assert far < 1e-5, "%s: every sample sits on a Blender vertex (%.1e)" % (tag, far)
    assert worst <= 1e-3, "%s: the attribute equals chiaro's default s within 1e-3 (%.2e)" % (tag, worst)
    return it


check_against_chiaro("linear")
# A shadow caster and the smooth curve.
bpy.ops.mesh.primitive_cube_add(size=0.4, location=(0.3, -0.3, 1.5))
activate(ball)
ball.chiaro.curve = "SMOOTH"
bpy.ops.chiaro.setup_material()
bpy.ops.chiaro.initialise_brightness()
s_default = material.read_attribute(ball).copy()
assert float(np.abs(s_default[lit] - ndotl[lit]).max()) > 0.1, "the box's shadow and the curve change s"
check_against_chiaro("smooth_shadowed")

# The curve's lookup texture against chiaro's Fritsch-Carlson curve.
xs = np.linspace(0, 1, 20001)
for preset in ("LINEAR", "SMOOTH", "CEL"):
    ball.chiaro.curve = preset
    ng = material.node_group(ball.chiaro)
    img = [n for n in ng.nodes if n.type == "TEX_IMAGE"][0].image
    px = np.empty(img.size[0] * 4, np.float32)
    img.pixels.foreach_get(px)
    got = material.lut_lookup(px[0::4], xs)
    want = np.asarray(chiaro.ShadingCurve(preset.lower()).evaluate(xs.astype(np.float32)), np.float64)
    e = float(np.abs(got - want).max())
    figure("curve_lut_%s_max_err" % preset.lower(), "%.2e" % e)
    assert e < 1e-3, "%s: the lookup texture is within 1e-3 of chiaro's curve (%.2e)" % (preset, e)
ball.chiaro.curve = "SMOOTH"

# Restore: the selected vertices, then a brush at the 3D cursor.
material.write_attribute(ball, np.ones(len(ball.data.vertices), np.float32))
sel = np.zeros(len(ball.data.vertices), bool)
sel[::3] = True
ball.data.vertices.foreach_set("select", sel)
assert bpy.ops.chiaro.restore_brightness(where="SELECTED") == {"FINISHED"}, "restore (selected) runs"
s = material.read_attribute(ball)
assert np.allclose(s[sel], s_default[sel], atol=1e-6) and np.all(s[~sel] == 1.0), "restore returns exactly the selected vertices to the default"
material.write_attribute(ball, np.ones(len(ball.data.vertices), np.float32))
top = int(np.argmax(ndotl))
sc.cursor.location = ball.matrix_world @ ball.data.vertices[top].co
assert bpy.ops.chiaro.restore_brightness(where="CURSOR", radius=0.15, alpha=1.0) == {"FINISHED"}, "restore (cursor) runs"
s = material.read_attribute(ball)
wco = np.array([ball.matrix_world @ v.co for v in ball.data.vertices])
dist = np.linalg.norm(wco - np.array(sc.cursor.location), axis=1)
assert abs(s[top] - s_default[top]) < 1e-6, "the brush centre is restored to the default"
assert np.all(s[dist > 0.15 + 1e-4] == 1.0) and np.any(s[(dist < 0.1)] < 1.0), "only the brush area changes"

# .cbrt round trip, and the file binds to the object's own mesh (moving it keeps the edits).
rng = np.random.default_rng(1)
edit = rng.random(len(ball.data.vertices)).astype(np.float32)
material.write_attribute(ball, edit)
path = os.path.join(OUT, "ball.cbrt")
assert bpy.ops.chiaro.export_brightness(filepath=path) == {"FINISHED"} and os.path.getsize(path) > 0, "export writes a .cbrt"
material.write_attribute(ball, np.zeros(len(ball.data.vertices), np.float32))
ball.location = (1.0, 2.0, 0.3)
ball.rotation_euler = (0.3, 0.2, 0.1)
bpy.context.view_layer.update()
assert bpy.ops.chiaro.import_brightness(filepath=path) == {"FINISHED"}, "import runs on the moved object"
assert np.array_equal(material.read_attribute(ball), edit), ".cbrt round trip: the attribute comes back bit for bit"
bpy.ops.mesh.primitive_cube_add(size=1)
other = bpy.context.object
bpy.ops.chiaro.setup_material()
try:
    bpy.ops.chiaro.import_brightness(filepath=path)
    refused = ""
except RuntimeError as e:  # the operator's error report
    refused = str(e)
assert "different mesh" in refused, "a .cbrt of another mesh is refused: " + refused.strip()

# An edit -> export -> chiaro's shade against Cycles' render of the node group.
for ob in list(sc.objects):
    if ob.type == "MESH":
        bpy.data.objects.remove(ob)
sc.cursor.location = (0, 0, 0)
bpy.ops.mesh.primitive_grid_add(x_subdivisions=12, y_subdivisions=12, size=2.0)
grid = bpy.context.object
grid.chiaro.dim, grid.chiaro.mid, grid.chiaro.high = (0.10, 0.15, 0.40), (0.75, 0.45, 0.30), (1.0, 0.95, 0.70)
bpy.ops.chiaro.setup_material()
co = np.array([v.co for v in grid.data.vertices])
edit = (0.5 + 0.5 * np.sin(2.5 * co[:, 0]) * np.cos(1.7 * co[:, 1])).astype(np.float32)
material.write_attribute(grid, edit)
path = os.path.join(OUT, "grid.cbrt")
bpy.ops.chiaro.export_brightness(filepath=path)
add_top_camera(sc, 1.8)
cycles(sc, size=(64, 64), samples=4)
cyc = render_cycles(sc, "cycles_grid")[:, :, :3]
handed = bridge.build_scene(bpy.context, sun)
handed.scene.load_brightness(grid.name, path)
ch = chiaro.Renderer(handed.scene).render(spp=4, view="edited", aovs="beauty")
assert float(ch["beauty.A"].min()) == 1.0, "the grid fills the view"
chi = np.dstack([ch["beauty.R"], ch["beauty.G"], ch["beauty.B"]])
chiaro.write_image(os.path.join(OUT, "chiaro_grid.exr"), chi)
diff = np.abs(cyc - chi)
figure("shade_vs_cycles_mean_abs", "%.2e" % float(diff.mean()))
figure("shade_vs_cycles_max_abs", "%.2e" % float(diff.max()))
assert float(np.ptp(chi)) > 0.3, "the edit makes a visible pattern"
assert float(diff.mean()) < 2e-3 and float(diff.max()) < 2e-2, \
    "chiaro's shade of the exported edit matches Cycles' node group (mean %.2e, max %.2e; linear)" % (
        float(diff.mean()), float(diff.max()))
grid.chiaro.mid = (0.2, 0.9, 0.3)
g = grid.active_material.node_tree.nodes["Group"]
assert tuple(round(c, 6) for c in g.inputs["Moderate"].default_value[:3]) == (0.2, 0.9, 0.3), "changing a colour updates the material's node group input"
