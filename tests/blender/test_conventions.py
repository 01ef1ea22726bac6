"""Blender's conventions and hostile inputs (issue 28), headless: every poll says what is
needed; every operator is in a menu (F3 finds it); every operator that changes data makes an
undo step; bad text, sizes and shapes are reports, not tracebacks; sizes beyond chiaro's are
clamped with a warning and a job that would not fit in memory is refused before it starts;
a second job on a Sun is refused; the time limit stops Optimise; Frame All | Selected; the
gobo plane goes into the active collection, drawn as bounds; the soften and motion fields
come from the parameter registry and reach chiaro; Initialise Brightness refuses modifiers
before any work; Export .cbrt warns when nothing is painted."""
import contextlib
import ctypes
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import *  # noqa: E402,F403

sc = empty_scene()
import chiaro_blender.ops_gobo as ops_gobo  # noqa: E402
import chiaro_blender.props as props  # noqa: E402
import chiaro_blender.ui as ui  # noqa: E402
import chiaro_blender.bridge as bridge  # noqa: E402
from chiaro_blender.bridge import chiaro  # noqa: E402

_libc = ctypes.CDLL(None)


@contextlib.contextmanager
def captured():
    """What Blender prints (operator reports go to stdout in background mode) while inside."""
    out = []
    sys.stdout.flush()
    _libc.fflush(None)
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as f:
        os.dup2(f.fileno(), 1)
        try:
            yield out
        finally:
            sys.stdout.flush()
            _libc.fflush(None)
            os.dup2(saved, 1)
            os.close(saved)
            f.seek(0)
            out.append(f.read().decode("utf-8", "replace"))
    sys.stdout.write(out[0])


def refusal(op, **kw):
    """bpy.ops raises the operator's ERROR report (or the poll message) as RuntimeError."""
    try:
        r = op(**kw)
    except RuntimeError as e:
        msg = str(e)
        assert "Traceback" not in msg and "Python:" not in msg, "a report, not a traceback: " + msg
        return msg
    raise AssertionError("%s was not refused (%s)" % (op.idname_py(), r))


OPERATORS = [n for n in dir(bpy.ops.chiaro) if not n.startswith("_")]
assert len(OPERATORS) == 11, OPERATORS

# Poll messages: an empty scene, an Area lamp, a mesh, a Sun for the material operators.
gobo_ops = ["light_view", "shot_view", "optimise", "soften_apply", "breeze"]
for op in gobo_ops:
    m = refusal(getattr(bpy.ops.chiaro, op))
    assert "Add a Sun lamp" in m and "context is incorrect" not in m, "%s, empty scene: %s" % (op, m)
for op in ["setup_material", "initialise_brightness", "restore_brightness", "export_brightness", "import_brightness"]:
    m = refusal(getattr(bpy.ops.chiaro, op))
    assert "Select a mesh" in m, "%s with nothing active: %s" % (op, m)
area = bpy.data.objects.new("area", bpy.data.lights.new("area", "AREA"))
sc.collection.objects.link(area)
activate(area)
for op in gobo_ops:
    m = refusal(getattr(bpy.ops.chiaro, op))
    assert "'area' is a Area lamp" in m and "Sun" in m, "%s, an Area lamp active: %s" % (op, m)
m = refusal(bpy.ops.chiaro.initialise_brightness)
assert "'area' is a Light" in m, "material operator on a lamp: " + m
m = refusal(bpy.ops.chiaro.use_as_guide)
assert "Open an image in the Image Editor" in m, "use_as_guide outside the image editor: " + m
bpy.data.objects.remove(area)

# Menus: every operator is in a menu Blender has (Object, Image, Vertex Paint, File).


class Recorder:
    def __init__(self):
        self.ops, self.menus = [], []

    def operator(self, idname, **kw):
        self.ops.append(idname)
        return type("Props", (), {})()

    def menu(self, idname, **kw):
        self.menus.append(idname)

    def separator(self):
        pass


def menu_contents(draw):
    rec = Recorder()
    draw(type("Menu", (), {"layout": rec})(), bpy.context)
    return rec


in_menus = set()
for blender_menu, fn in ui.MENU_HOOKS:
    assert fn in getattr(bpy.types, blender_menu)._dyn_ui_initialize(), "the add-on appends to " + blender_menu
    rec = menu_contents(fn)
    in_menus.update(rec.ops)
    for sub in rec.menus:
        in_menus.update(menu_contents(getattr(bpy.types, sub).draw).ops)
missing = sorted(set("chiaro." + n for n in OPERATORS) - in_menus)
assert not missing, "operators in no menu (F3 would not find them): %s" % missing
figure("conventions_operators_in_menus", len(in_menus))

# Undo: every operator that changes data registers an undo step; Export only writes a file.
for n in OPERATORS:
    opts = getattr(bpy.ops.chiaro, n).bl_options  # as Blender registered them
    if n == "export_brightness":
        assert "UNDO" not in opts, "export changes no data"
    else:
        assert {"REGISTER", "UNDO"} <= set(opts), "%s makes an undo step (bl_options %s)" % (n, set(opts))

# The soften and motion fields are the registry's scalar keys (but those the scene sets).
st_rna = props.ChiaroSunSettings.bl_rna.properties
for section, prefix in (("soften", "soften_"), ("motion", "motion_")):
    for p in chiaro.parameters(section):
        if p.type not in ("int", "float", "bool", "choice", "text", "seed") or p.name in props.HOST_KEYS.get(section, ()):
            assert prefix + p.name not in st_rna, "%s.%s is the host's" % (section, p.name)
            continue
        rp = st_rna[prefix + p.name]
        want = props.HOST_OVERRIDES.get(section, {}).get(p.name, {}).get("default", p.default)
        got = rp.default if rp.type != "ENUM" else rp.default
        assert (abs(got - want) < 1e-6 * max(1, abs(want)) if rp.type == "FLOAT" else got == want), \
            "%s%s defaults to the registry's %r (%r)" % (prefix, p.name, want, got)
        assert p.name in rp.description, "%s%s's tooltip names the key" % (prefix, p.name)

# A small scene: ground, box, sun; Light View, Optimise at 32 x 32.
bpy.ops.mesh.primitive_plane_add(size=6)
ground = bpy.context.object
bpy.ops.mesh.primitive_cube_add(size=0.6, location=(0.4, 0.2, 0.9))
box = bpy.context.object
sun = add_sun((0.35, -0.25, 1.0), energy=3.0)
st = sun.data.chiaro
st.resolution_x = st.resolution_y = 32
st.max_iterations = 30

# Shot View needs the scene's camera (the poll says so); Fit to Shot needs a painting.
activate(sun)
m = refusal(bpy.ops.chiaro.shot_view)
assert "Set the scene's active camera" in m, "shot_view without a camera: " + m
st.fit_to = "SHOT"
m = refusal(bpy.ops.chiaro.optimise)
assert "Fit to is Shot but there is no shot painting" in m and "Shot View" in m, m
st.fit_to = "LIGHT_VIEW"

# Frame: Selected with no mesh selected is refused; All frames every mesh; Selected the box.
st.frame_on = "SELECTED"
m = refusal(bpy.ops.chiaro.light_view)
assert "no render-visible mesh is selected" in m and "Frame to All" in m, m
st.frame_on = "ALL"
assert bpy.ops.chiaro.light_view() == {"FINISHED"}
w_all = st.frame_width
activate(sun, [box])
st.frame_on = "SELECTED"
assert bpy.ops.chiaro.light_view() == {"FINISHED"}
figure("conventions_frame_all_vs_selected_width", "%.3f / %.3f" % (w_all, st.frame_width))
assert st.frame_width < 0.5 * w_all, "Selected frames the box, not the ground (%.3f vs %.3f)" % (st.frame_width, w_all)

# Frame: Camera without a camera is refused; with an orthographic camera 2 wide looking down
# at the box, the frame covers what the camera sees in the sun, not the whole ground, and
# lies over the camera's view (projected along the sun onto the ground), above the meshes.
selected = (tuple(st.frame_centre), st.frame_width, st.frame_height)
st.frame_on = "CAMERA"
m = refusal(bpy.ops.chiaro.light_view)
assert "no active camera" in m and "Frame to All" in m, m
sc = bpy.context.scene
size_before = (sc.render.resolution_x, sc.render.resolution_y)
sc.render.resolution_x = sc.render.resolution_y = 64
cam = add_top_camera(sc, 2.0)
cam.location = (0.4, 0.2, 6.0)
activate(sun)
assert bpy.ops.chiaro.light_view() == {"FINISHED"}
c = Vector(st.frame_centre)
d = bridge.plane_axes_blender(sun)[2]
on_ground = c - d * (c.z / d.z)
figure("conventions_frame_camera_width", "%.3f (All %.3f)" % (st.frame_width, w_all))
assert 1.5 < st.frame_width < 0.6 * w_all, "Camera frames its 2-wide view (%.3f, All %.3f)" % (st.frame_width, w_all)
assert (on_ground.xy - Vector((0.4, 0.2))).length < 0.5, "the frame is over the camera's view: %s" % on_ground
assert c.z > 1.2, "the gobo plane is above the box (%.3f)" % c.z
bpy.data.objects.remove(cam)
sc.render.resolution_x, sc.render.resolution_y = size_before
st.frame_on = "SELECTED"
st.frame_centre, st.frame_width, st.frame_height = selected

# A guide of another shape is refused with what to change.
st.guide = bridge.array_to_image("guide 4:3", np.ones((30, 40), np.float32))
m = refusal(bpy.ops.chiaro.optimise)
assert "40 x 30 px" in m and "set Height to 24" in m, "a 4:3 guide for a square pattern: " + m
g = np.zeros((32, 32), np.float32)
g[4:20, 4:24] = 1
st.guide = bridge.array_to_image("guide", g)
# A frame made at another aspect: the size changed since Light View.
st.resolution_x = 48
m = refusal(bpy.ops.chiaro.optimise)
assert "run Light View again" in m, m
st.resolution_x = 32

# The time limit stops Optimise (it is passed through to the optimiser, not checked after).
st.max_iterations, st.time_limit = 10**9, 0.3
assert bpy.ops.chiaro.optimise() == {"FINISHED"}
pat = chiaro.Pattern.from_json(st.pattern.as_string())
assert pat.iterations < 10**9, "the 0.3 s limit stopped it (%d iterations)" % pat.iterations
st.max_iterations, st.time_limit = 30, 0.0
assert bpy.ops.chiaro.optimise() == {"FINISHED"}

# One job per Sun: while one runs (the modal operator's registry), a second is refused.
key = ops_gobo.running_key(sun)
ops_gobo.RUNNING[key] = ("optimising", sun.name)
try:
    for op in (bpy.ops.chiaro.optimise, bpy.ops.chiaro.breeze):
        m = refusal(op)
        assert "already optimising 'sun'" in m.lower(), m
finally:
    del ops_gobo.RUNNING[key]
other = add_sun((0.0, 0.3, 1.0), name="sun2")
activate(other)
ops_gobo.RUNNING[key] = ("optimising", sun.name)
try:
    assert bpy.types.CHIARO_OT_optimise.poll(bpy.context), "another Sun is free"
finally:
    del ops_gobo.RUNNING[key]
bpy.data.objects.remove(other)

# Bad text: a report naming the field, never Python's ValueError.
activate(sun, [box])
st.layer_distances = "six"
m = refusal(bpy.ops.chiaro.soften_apply)
assert "Layer distances: 'six' is not a number" in m, m
st.layer_distances = "6 16"
st.soften_edge = "open"
st.soften_background = "not a colour"
m = refusal(bpy.ops.chiaro.soften_apply)
assert "background" in m, "a bad [soften] text field reaches chiaro and its message: " + m
st.soften_background = props.SOFTEN_PARAMETERS["background"].default

# The gobo plane: in the active collection, drawn as bounds.
coll = bpy.data.collections.new("lights")
sc.collection.children.link(coll)
bpy.context.view_layer.active_layer_collection = bpy.context.view_layer.layer_collection.children["lights"]
activate(sun, [box])
assert bpy.ops.chiaro.soften_apply() == {"FINISHED"}
assert st.gobo.name in coll.objects and st.gobo.name not in sc.collection.objects, "the plane is in the active collection"
assert st.gobo.display_type == "BOUNDS", "the plane draws as bounds"

# The motion fields reach Breeze: a 2-frame shot refuses 3 frames.
st.motion_length, st.breeze_frames = 2, 3
m = refusal(bpy.ops.chiaro.breeze)
assert "Frames 3 is more than the shot's 2 frames" in m, m
st.motion_length = 0

# Huge sizes: clamped with a warning, then refused before any work when memory is short
# (the memory available made 2 GiB here; the estimate at 8192^2 is about 8.7 GB).
saved = ops_gobo.available_memory
ops_gobo.available_memory = lambda: 2 << 30
try:
    st.resolution_x, st.resolution_y = 20000, 9000
    with captured() as out:
        m = refusal(bpy.ops.chiaro.light_view)
    assert "Width 20000 px and Height 9000 px clamped to 8192 px" in out[0], "the clamp is reported: " + out[0][-300:]
    assert st.resolution_x == st.resolution_y == 8192, "the fields show the size used"
    assert "Light View at 8192 x 8192 px needs about" in m and "2.1 GB is available" in m, m
    need = ops_gobo.memory_needed("optimise", 8192, 8192)
    figure("conventions_optimise_8192_estimate_GB", "%.1f" % (need / 1e9))
    m = refusal(bpy.ops.chiaro.optimise)
    assert "Optimise at 8192 x 8192 px needs about %.1f GB" % (need / 1e9) in m, m
finally:
    ops_gobo.available_memory = saved
    st.resolution_x = st.resolution_y = 32

# The material: modifiers refused before the scene is handed over; the custom curve's text.
activate(box)
assert bpy.ops.chiaro.setup_material() == {"FINISHED"}
mod = box.modifiers.new("Subdivision", "SUBSURF")
m = refusal(bpy.ops.chiaro.initialise_brightness)
assert "modifiers (Subdivision) change its vertices" in m, m
box.modifiers.remove(mod)
box.chiaro.curve = "CUSTOM"
box.chiaro.curve_points = "0,0 half 1,1"
m = refusal(bpy.ops.chiaro.setup_material)
assert "Points: 'half' is not an x,y pair" in m, m
box.chiaro.curve = "SMOOTH"
# Export before Initialise: written, with a warning that nothing is painted.
path = os.path.join(OUT, "blank.cbrt")
with captured() as out:
    assert bpy.ops.chiaro.export_brightness(filepath=path) == {"FINISHED"}
assert os.path.isfile(path) and "nothing is painted or initialised" in out[0], out[0][-300:]
