"""The gobo from a sketch, headless: Light View, Optimise, Soften and Apply, Breeze; then the
scene the add-on set up, rendered by Cycles (direct light, 4 samples), against chiaro's render
of the same scene: luminance correlation >= 0.99 on the receiver and the lit area (the sun
above half its maximum) within 2%, for the still mask and a breeze frame."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import *  # noqa: E402,F403

sc = empty_scene()
import chiaro_blender.bridge as bridge  # noqa: E402
from chiaro_blender.bridge import chiaro  # noqa: E402

bpy.ops.mesh.primitive_plane_add(size=6)
ground = bpy.context.object
bpy.ops.mesh.primitive_cube_add(size=0.6, location=(0.4, 0.2, 0.9))
box = bpy.context.object
sun = add_sun((0.35, -0.25, 1.0), energy=3.0, angle_deg=0.0)
add_top_camera(sc, 4.0)
d_up = Vector((0.35, -0.25, 1.0)).normalized().z
cycles(sc, size=(96, 96), samples=4)
st = sun.data.chiaro
st.resolution_x = st.resolution_y = 64
st.max_iterations = 200
st.seed = 3
activate(sun, [ground, box])
assert bpy.ops.chiaro.light_view() == {"FINISHED"}, "light_view runs"
assert st.frame_valid and st.light_view is not None and tuple(st.light_view.size) == (64, 64), "light view image 64x64"
lv = bridge.image_to_array(st.light_view)
expect = 0.8 * 3.0 / math.pi * d_up  # the ground (albedo 0.8) lit at n.l = d_up
assert abs(float(np.max(lv[:, :, 0])) - expect) < 1e-3, \
    "the light view shows the lit ground (%.4f, expected %.4f)" % (float(np.max(lv[:, :, 0])), expect)
# The guide (as if painted): light in a block at the top left, shadow elsewhere.
guide = np.zeros((64, 64), np.float32)
guide[6:30, 6:38] = 1.0
st.guide = bridge.array_to_image("guide", guide)
assert bpy.ops.chiaro.optimise() == {"FINISHED"}, "optimise runs"
pat = chiaro.Pattern.from_json(st.pattern.as_string())
assert pat.iterations == 200 and len(pat.instances) > 0, "the pattern has 200 iterations and instances"
assert st.preview is not None, "the preview image is set"
assert bpy.ops.chiaro.soften_apply() == {"FINISHED"}, "soften_apply runs"
gobo = st.gobo
assert (gobo is not None and gobo.visible_shadow and not gobo.visible_camera and not gobo.visible_diffuse
        and not gobo.visible_glossy and not gobo.visible_transmission and not gobo.visible_volume_scatter), \
    "the gobo plane is seen by shadow rays only"
n = gobo.matrix_world.to_3x3().col[2].normalized()
d = sun.matrix_world.to_3x3().col[2].normalized()
assert abs(n.dot(d)) > 1 - 1e-6, "the plane is square to the sun"


def lum(img):
    return 0.2126 * img[:, :, 0] + 0.7152 * img[:, :, 1] + 0.0722 * img[:, :, 2]


def compare(tag, mask_path, min_corr=0.99, max_area=0.02):
    cyc = render_cycles(sc, "cycles_" + tag)
    handed = bridge.build_scene(bpy.context, sun, mask_path=mask_path)
    ch = chiaro.Renderer(handed.scene).render(spp=4, aovs=["beauty", "sun"])
    chi = np.dstack([ch["sun.R"], ch["sun.G"], ch["sun.B"]])
    chiaro.write_image(os.path.join(OUT, "chiaro_%s.exr" % tag), chi)
    receiver = ch["beauty.A"] > 0.999
    a, b = lum(cyc)[receiver], lum(chi)[receiver]
    corr = float(np.corrcoef(a, b)[0, 1])
    area_c = float(np.mean(a > 0.5 * a.max()))
    area_b = float(np.mean(b > 0.5 * b.max()))
    rel = abs(area_c - area_b) / area_b
    figure("gobo_%s_correlation" % tag, "%.4f" % corr)
    figure("gobo_%s_lit_area_cycles" % tag, "%.4f" % area_c)
    figure("gobo_%s_lit_area_chiaro" % tag, "%.4f" % area_b)
    figure("gobo_%s_lit_area_rel_diff" % tag, "%.4f" % rel)
    assert corr >= min_corr, "%s: luminance correlation %.4f >= %g" % (tag, corr, min_corr)
    assert rel <= max_area, "%s: lit area %.4f vs %.4f within %g" % (tag, area_c, area_b, max_area)
    assert 0.05 < area_b < 0.95, "%s: the mask makes a pattern (lit area %.3f)" % (tag, area_b)
    return cyc, chi


# The light follows the guide the right way round: the soft mask (top-left origin, as chiaro
# projects it) against the guide painted in Blender's image, and against it flipped.
m = chiaro.read_image(bpy.path.abspath(st.mask.filepath))
m = m if m.ndim == 2 else m[:, :, 0]
g = guide
cors = [float(np.corrcoef(m.ravel(), x.ravel())[0, 1]) for x in (g, g[::-1], g[:, ::-1], g.T[::-1])]
figure("gobo_mask_vs_guide_correlation", "%.3f (flipped: %.3f, mirrored: %.3f, turned: %.3f)" % tuple(cors))
assert cors[0] > 0.5 and cors[0] > max(cors[1:]) + 0.2, "the light falls where the guide is white, not flipped"
sc.frame_set(1)
compare("still", bpy.path.abspath(st.mask.filepath))
# Initialise Brightness sees the gobo: the scene it hands to chiaro has the sun's mask.
import chiaro_blender.material as material  # noqa: E402
box.chiaro.interpolative = True
it = material.Interp(bpy.context, box)
assert os.path.samefile(it.scene.mask, bpy.path.abspath(st.mask.filepath)), "Initialise Brightness lights through the mask"
unmasked = chiaro.Renderer(it.scene).default_brightness(box.name, mask=False)
masked = chiaro.Renderer(it.scene).default_brightness(box.name)
assert bool(np.all(masked <= unmasked + 1e-6)), "the mask only takes light away"
box.chiaro.interpolative = False
st.breeze_frames = 3
assert bpy.ops.chiaro.breeze() == {"FINISHED"}, "breeze runs"
img = st.gobo.active_material.node_tree.nodes["Image Texture"].image
assert img.source == "SEQUENCE", "the plane shows an image sequence"
folder = os.path.dirname(bpy.path.abspath(img.filepath))
frames = sorted(f for f in os.listdir(folder) if f.startswith("mask.") and f.endswith(".png"))
assert frames == ["mask.0001.png", "mask.0002.png", "mask.0003.png"], "three breeze frames written: %s" % frames
sc.frame_set(3)
c3, _ = compare("breeze3", os.path.join(folder, "mask.0003.png"))
sc.frame_set(1)
c1 = render_cycles(sc, "cycles_breeze1")
assert float(np.abs(c3 - c1).max()) > 0.05, "the breeze moves the light between frames 1 and 3 (bound to the frame)"

# One plane per soft layer, each at its distance with the sharp layer; Cycles' sun angle
# blurs it. Against chiaro's render through the soft mask of the same layers and diameter.
sun.data.angle = math.radians(2.0)
st.per_layer = True
st.layer_distances = "1 3"
assert bpy.ops.chiaro.soften_apply() == {"FINISHED"}, "soften_apply (per layer) runs"
planes = sorted((ob for ob in sc.objects if ob.get(bridge.GOBO_TAG) == sun.name), key=lambda o: o.name)
assert len(planes) == 2, "one plane per layer"
c0 = Vector(st.frame_centre)
for ob, dist in zip(planes, (1.0, 3.0)):
    h = (ob.matrix_world.translation - c0).dot(d)
    assert abs(h - dist) < 1e-4, "%s at its layer's distance %.2f above the frame (%.4f)" % (ob.name, dist, h)
sc.cycles.samples = 16
compare("layers", bpy.path.abspath(st.mask.filepath), min_corr=0.97, max_area=0.05)

# Saved in the .blend: the settings, the pattern (a text block) and the add-on's images
# (packed: generated images lose their pixels otherwise).
lv_before = bridge.image_to_array(st.light_view)
guide_before = bridge.image_to_array(st.guide)
pattern_before = st.pattern.as_string()
path = os.path.join(OUT, "gobo.blend")
bpy.ops.wm.save_as_mainfile(filepath=path)
bpy.ops.wm.open_mainfile(filepath=path)
st = bpy.data.objects["sun"].data.chiaro
assert st.frame_valid and st.per_layer and st.layer_distances == "1 3", "the settings survive save and load"
assert st.pattern is not None and st.pattern.as_string() == pattern_before, "the pattern survives save and load"
assert np.array_equal(bridge.image_to_array(st.light_view), lv_before), "the light view's pixels survive save and load"
assert np.array_equal(bridge.image_to_array(st.guide), guide_before), "the guide's pixels survive save and load"
import json  # noqa: E402
params = json.loads(st.pattern.as_string())["parameters"]
assert params["shape_size"] == 0.04 and params["max_iterations"] == 200 and params["seed"] == 3, "the pattern records the parameters as typed (0.04, not float32's 0.0399999991)"
# Breeze after per-layer planes: the soft frames replace them, one plane at the frame.
st.breeze_frames = 2
activate(bpy.data.objects["sun"])
assert bpy.ops.chiaro.breeze() == {"FINISHED"}, "breeze after per-layer planes runs"
planes = [ob for ob in bpy.context.scene.objects if ob.get(bridge.GOBO_TAG) == "sun"]
assert len(planes) == 1 and (planes[0].matrix_world.translation - Vector(st.frame_centre)).length < 1e-5, "one breeze plane at the frame replaces the layer planes"
# Saved .blend: the breeze frames beside it under //chiaro/, kept as //-relative paths (moving
# the project folder keeps the animated gobo).
img = planes[0].active_material.node_tree.nodes["Image Texture"].image
assert img.filepath == "//chiaro/sun/breeze/mask.0001.png", "the sequence's path is relative: " + img.filepath
assert os.path.samefile(bpy.path.abspath(img.filepath), os.path.join(OUT, "chiaro", "sun", "breeze", "mask.0001.png")), \
    "it resolves beside the .blend"
assert planes[0].display_type == "BOUNDS", "the plane draws as bounds, not as a wire across the view"
