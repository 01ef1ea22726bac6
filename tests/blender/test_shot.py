"""Fit to Shot, headless, on a scene of the built-in scene's size (a 40 m ground, a figure
and a sphere, the sun and the camera of chiaro's built-in scene) at 64 x 36 px: Shot View
renders the camera into "chiaro shot: SUN" at the camera's size (against Cycles' render of
the same shot: the same picture, not flipped); a painting (the left half of the shot white,
the right black) goes into that image; Optimise with Fit to Shot fits through the pull-back
(chiaro.shot_guide: guide and weight); Soften and Apply puts the gobo up; then Cycles (8
samples, direct light, black world) renders the shot with the gobo plane on and off. Their
ratio is the gobo's light fraction at each sunlit pixel (with a black world and no bounces
the render is the direct light, so the ratio is that of Diffuse Direct): it must be high
where the painting is white and low where it is black (a random gobo gives no difference,
an inverted one the opposite sign). Also: a perspective lens shift is refused, an
orthographic one reaches chiaro as the move it is."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import *  # noqa: E402,F403
from mathutils import Matrix  # noqa: E402

sc = empty_scene()
import chiaro_blender.bridge as bridge  # noqa: E402
from chiaro_blender.bridge import chiaro  # noqa: E402

# The built-in scene (src/render/src/primitives.cpp) in Blender's axes: chiaro (x, y, z) is
# Blender (x, -z, y).
bpy.ops.mesh.primitive_plane_add(size=40)
ground = bpy.context.object
bpy.ops.mesh.primitive_cylinder_add(vertices=24, radius=0.35, depth=1.6, location=(0, 0, 0.8))
figure_ob = bpy.context.object
bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=0.32, location=(1.15, -0.75, 0.32))
sun = add_sun((-0.45, -0.35, 1.0), energy=3.0, angle_deg=0.0)
cam_data = bpy.data.cameras.new("cam")
cam_data.sensor_fit = "VERTICAL"
cam_data.sensor_height = 24.0
cam_data.lens = 12.0 / math.tan(math.radians(18.0))  # 36 degrees vertical, as the built-in camera
cam = bpy.data.objects.new("cam", cam_data)
sc.collection.objects.link(cam)
cam.location = (3.0, -3.9, 3.1)
cam.rotation_euler = (Vector((0.15, -0.2, 0.8)) - cam.location).to_track_quat("-Z", "Y").to_euler()
sc.camera = cam
cycles(sc, size=(64, 36), samples=8)

st = sun.data.chiaro
st.resolution_x = st.resolution_y = 64
st.max_iterations = 300
st.seed = 5
st.frame_on = "CAMERA"
activate(sun)


def refusal(op, **kw):
    try:
        r = op(**kw)
    except RuntimeError as e:
        msg = str(e)
        assert "Traceback" not in msg, "a report, not a traceback: " + msg
        return msg
    raise AssertionError("%s was not refused (%s)" % (op.idname_py(), r))


# A perspective lens shift is an off-axis frustum chiaro's camera lacks: refused, naming it.
cam_data.shift_x = 0.1
m = refusal(bpy.ops.chiaro.shot_view)
assert "lens shift" in m and "'cam'" in m, m
st.fit_to = "SHOT"
st.shot = bridge.array_to_image("some painting", np.ones((36, 64), np.float32))
m = refusal(bpy.ops.chiaro.optimise)
assert "lens shift" in m, m
st.frame_on = "CAMERA"
m = refusal(bpy.ops.chiaro.light_view)
assert "lens shift" in m, "Frame: Camera refuses it too: " + m
cam_data.shift_x = 0.0
st.fit_to = "LIGHT_VIEW"
st.shot = None
# An orthographic shift moves the view by shift x ortho_scale along the camera's axes.
ortho = bpy.data.cameras.new("ortho")
ortho.type = "ORTHO"
ortho.ortho_scale = 4.0
ortho.shift_x, ortho.shift_y = 0.25, -0.1
ortho_ob = bpy.data.objects.new("ortho", ortho)
ortho_ob.matrix_world = Matrix.Translation((0.5, 0.0, 6.0))  # looking down -z: right = +x, up = +y
kw = bridge.camera_settings(sc, ortho_ob)
assert np.allclose(kw["position"], (1.5, 6.0, 0.4), atol=1e-6), "orthographic shift: %s" % (kw["position"],)
assert bridge.camera_shift_refusal(ortho_ob) is None

# Shot View: the camera's picture at its size into "chiaro shot: sun"; Fit to becomes Shot.
assert bpy.ops.chiaro.shot_view() == {"FINISHED"}
assert st.shot is not None and st.shot.name == "chiaro shot: sun", st.shot
assert tuple(st.shot.size) == (64, 36), "the shot image is the camera's 64 x 36 px: %s" % (tuple(st.shot.size),)
assert st.fit_to == "SHOT"
shot_view = bridge.image_to_array(st.shot)

# The painting: the left half of the shot in the sun, the right half in shade.
painting = np.zeros((36, 64), np.float32)
painting[:, :32] = 1.0
bridge.array_to_image(st.shot.name, painting, existing=st.shot)
st.frame_valid = False  # Optimise frames on the camera itself (Frame: Camera)
assert bpy.ops.chiaro.optimise() == {"FINISHED"}, "Optimise with Fit to Shot runs"
assert st.frame_valid, "Fit to Shot framed the plane on the camera's view"
pat = chiaro.Pattern.from_json(st.pattern.as_string())
assert pat.iterations == 300 and len(pat.instances) > 0, "a pattern of 300 iterations (%d)" % pat.iterations
# What Optimise handed the optimiser: the pull-back's guide and its weight map at 64 x 64.
import chiaro_blender.ops_gobo as ops_gobo  # noqa: E402
gen = ops_gobo.pull_back(bpy.context, sun, 64, 64)
try:
    while True:
        next(gen)
except StopIteration as stop:
    g, w = stop.value


class _Op:
    def report(self, kind, text):
        raise AssertionError("make_optimiser reported %s: %s" % (kind, text))


opt = ops_gobo.make_optimiser(_Op(), g, ["builtin:leaf"], st, dict(ops_gobo.pattern_params(st), weight=w))
assert g.shape == w.shape == (64, 64) and opt.weight is not None and opt.weight.shape == (64, 64), \
    "the optimiser fits the pull-back's guide with its weight map"
figure("shot_weight_min_mean_max", "%.3g / %.3g / %.3g" % (float(w.min()), float(w.mean()), float(w.max())))
assert bpy.ops.chiaro.soften_apply() == {"FINISHED"}

# Cycles: the shot without the gobo (against Shot View) and with it.
gobo = st.gobo
gobo.hide_render = True
off = render_cycles(sc, "shot_off")
gobo.hide_render = False
on = render_cycles(sc, "shot_on")


def lum(img):
    return 0.2126 * img[:, :, 0] + 0.7152 * img[:, :, 1] + 0.0722 * img[:, :, 2]


l_off, l_on = lum(off), lum(on)
corr_view = float(np.corrcoef(lum(shot_view).ravel(), l_off.ravel())[0, 1])
figure("shot_view_vs_cycles_correlation", "%.4f" % corr_view)
assert corr_view >= 0.95, "Shot View is the camera's picture as Cycles renders it (%.4f)" % corr_view
sunlit = l_off > 0.2 * float(l_off.max())
ratio = np.where(sunlit, l_on / np.maximum(l_off, 1e-9), 0.0)
white, black = sunlit & (painting > 0.5), sunlit & (painting < 0.5)
assert white.sum() > 100 and black.sum() > 100, "both halves have sunlit pixels (%d, %d)" % (white.sum(), black.sum())
r_white, r_black = float(ratio[white].mean()), float(ratio[black].mean())
corr = float(np.corrcoef(ratio[sunlit], painting[sunlit])[0, 1])
figure("shot_fit_light_fraction_white_black", "%.3f / %.3f" % (r_white, r_black))
figure("shot_fit_ratio_vs_painting_correlation", "%.3f" % corr)
assert r_white - r_black >= 0.4, "the gobo lights the white half (%.3f) more than the black (%.3f)" % (r_white, r_black)
assert corr >= 0.6, "the light fraction follows the painting (correlation %.3f)" % corr
