# The interpolative material in Blender: the node group "chiaro interpolative", the
# brightness s in a FLOAT_COLOR point attribute (linear float: byte colours would quantise s
# to 1/255), Initialise / Restore / .cbrt import and export through chiaro.
#
# s lives on chiaro's vertex samples (the object is handed over with a spacing so large that
# every face has resolution 1), which are the Blender mesh's vertices welded by position
# (bridge.vertex_samples). Corner-domain colours (denser than vertices) are averaged per vertex.
import os

import bpy
import numpy as np
from bpy.props import EnumProperty, FloatProperty, StringProperty

from . import bridge
from .bridge import chiaro

GROUP = "chiaro interpolative"
LUT_SIZE = 4096  # samples of the curve in the lookup texture (linear filtering between them)


def curve_key(st):
    c = bridge.curve_of(st)
    return c if isinstance(c, str) else "custom " + " ".join("%g,%g" % p for p in c)


def curve_lut(st):
    """The shading curve sampled at x = i / (LUT_SIZE - 1) (chiaro's ShadingCurve)."""
    curve = chiaro.ShadingCurve(bridge.curve_of(st))
    return np.asarray(curve.evaluate(np.linspace(0.0, 1.0, LUT_SIZE, dtype=np.float32)), np.float32)


def lut_lookup(values, x):
    """What the group's lookup texture gives at x (Cycles' linear filter, pixel centres at
    (i + 0.5) / N, extend): used by the tests to check the texture against chiaro."""
    n = values.size
    u = np.clip(np.asarray(x, np.float64), 0, 1) * (n - 1)
    i = np.clip(np.floor(u).astype(np.int64), 0, n - 2)
    t = u - i
    return values[i] * (1 - t) + values[i + 1] * t


def _socket(ng, io, kind, name, default=None):
    s = getattr(ng, io).new(kind, name)
    if default is not None:
        s.default_value = default
    return s


def _math(nt, op, a=None, b=None, c=None, loc=(0, 0), clamp=False):
    n = nt.nodes.new("ShaderNodeMath")
    n.operation = op
    n.use_clamp = clamp
    n.location = loc
    for i, v in enumerate((a, b, c)):
        if v is None:
            continue
        if isinstance(v, (int, float)):
            n.inputs[i].default_value = v
        else:
            nt.links.new(v, n.inputs[i])
    return n.outputs[0]


def node_group(st):
    """The node group for the object settings' curve: "chiaro interpolative" (a suffix names
    other curves). Inputs Dim / Moderate / Highlight (display colours, as chiaro takes them),
    Brightness (s), Live (0: s from Brightness; 1: f_s(n.l) of the Sun Direction, no shadows),
    Sun Direction; outputs Shader (emission, unlit), Colour (linear) and s."""
    key = curve_key(st)
    name = GROUP if key == "smooth" else "%s (%s)" % (GROUP, key)
    ng = bpy.data.node_groups.get(name)
    lut_name = "chiaro curve: " + key
    img = bpy.data.images.get(lut_name)
    if img is None or img.size[0] != LUT_SIZE:
        if img is not None:
            bpy.data.images.remove(img)
        img = bpy.data.images.new(lut_name, LUT_SIZE, 1, alpha=False, float_buffer=True)
        img.colorspace_settings.name = "Non-Color"
    lut = curve_lut(st)
    px = np.ones((LUT_SIZE, 4), np.float32)
    px[:, 0] = px[:, 1] = px[:, 2] = lut
    img.pixels.foreach_set(px.ravel())
    img.pack()
    img["chiaro_curve"] = key
    if ng is not None and ng.get("chiaro_curve") == key:
        return ng
    if ng is None:
        ng = bpy.data.node_groups.new(name, "ShaderNodeTree")
    ng.nodes.clear()
    ng.inputs.clear()
    ng.outputs.clear()
    ng["chiaro_curve"] = key
    nt = ng
    _socket(ng, "inputs", "NodeSocketColor", "Dim", (0.169, 0.180, 0.380, 1))
    _socket(ng, "inputs", "NodeSocketColor", "Moderate", (0.780, 0.451, 0.314, 1))
    _socket(ng, "inputs", "NodeSocketColor", "Highlight", (1.0, 0.929, 0.678, 1))
    _socket(ng, "inputs", "NodeSocketFloat", "Brightness", 0.5)
    _socket(ng, "inputs", "NodeSocketFloat", "Live", 0.0)
    _socket(ng, "inputs", "NodeSocketVector", "Sun Direction", (0.0, 0.0, 1.0))
    _socket(ng, "outputs", "NodeSocketShader", "Shader")
    _socket(ng, "outputs", "NodeSocketColor", "Colour")
    _socket(ng, "outputs", "NodeSocketFloat", "s")
    gi = nt.nodes.new("NodeGroupInput")
    gi.location = (-1400, 0)
    go = nt.nodes.new("NodeGroupOutput")
    go.location = (900, 0)
    # Live: s = f_s(max(0, n.l)) through the lookup texture.
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    geo.location = (-1400, -400)
    dot = nt.nodes.new("ShaderNodeVectorMath")
    dot.operation = "DOT_PRODUCT"
    dot.location = (-1200, -400)
    nt.links.new(geo.outputs["Normal"], dot.inputs[0])
    nt.links.new(gi.outputs["Sun Direction"], dot.inputs[1])
    x = _math(nt, "MAXIMUM", dot.outputs["Value"], 0.0, loc=(-1000, -400), clamp=True)
    u = _math(nt, "MULTIPLY_ADD", x, (LUT_SIZE - 1) / LUT_SIZE, 0.5 / LUT_SIZE, loc=(-850, -400))
    xyz = nt.nodes.new("ShaderNodeCombineXYZ")
    xyz.location = (-700, -400)
    nt.links.new(u, xyz.inputs[0])
    xyz.inputs[1].default_value = 0.5
    tex = nt.nodes.new("ShaderNodeTexImage")
    tex.location = (-550, -400)
    tex.image = img
    tex.interpolation = "Linear"
    tex.extension = "EXTEND"
    nt.links.new(xyz.outputs[0], tex.inputs["Vector"])
    sep_lut = nt.nodes.new("ShaderNodeSeparateColor")
    sep_lut.location = (-300, -400)
    nt.links.new(tex.outputs["Color"], sep_lut.inputs[0])
    mix_s = nt.nodes.new("ShaderNodeMix")
    mix_s.data_type = "FLOAT"
    mix_s.clamp_factor = True
    mix_s.location = (-150, -200)
    nt.links.new(gi.outputs["Live"], mix_s.inputs["Factor"])
    nt.links.new(gi.outputs["Brightness"], mix_s.inputs[2])
    nt.links.new(sep_lut.outputs[0], mix_s.inputs[3])
    s = _math(nt, "MAXIMUM", mix_s.outputs[0], 0.0, loc=(0, -200), clamp=True)
    # c = lerp(lerp(dim, mid, 2s), high, 2s - 1) on the display colours.
    f1 = _math(nt, "MULTIPLY", s, 2.0, loc=(150, -100), clamp=True)
    f2 = _math(nt, "MULTIPLY_ADD", s, 2.0, -1.0, loc=(150, -250), clamp=True)
    m1 = nt.nodes.new("ShaderNodeMixRGB")
    m1.location = (300, 100)
    nt.links.new(f1, m1.inputs[0])
    nt.links.new(gi.outputs["Dim"], m1.inputs[1])
    nt.links.new(gi.outputs["Moderate"], m1.inputs[2])
    m2 = nt.nodes.new("ShaderNodeMixRGB")
    m2.location = (450, 100)
    nt.links.new(f2, m2.inputs[0])
    nt.links.new(m1.outputs[0], m2.inputs[1])
    nt.links.new(gi.outputs["Highlight"], m2.inputs[2])
    # The display colour decoded to linear (the sRGB curve, exactly), as chiaro's beauty.
    sep = nt.nodes.new("ShaderNodeSeparateColor")
    sep.location = (600, 100)
    nt.links.new(m2.outputs[0], sep.inputs[0])
    comb = nt.nodes.new("ShaderNodeCombineColor")
    comb.location = (1300, 100)
    for ch in range(3):
        y = 400 - 250 * ch
        d = sep.outputs[ch]
        lo = _math(nt, "DIVIDE", d, 12.92, loc=(750, y))
        hi = _math(nt, "POWER", _math(nt, "MULTIPLY_ADD", d, 1 / 1.055, 0.055 / 1.055, loc=(750, y - 80)), 2.4,
                   loc=(900, y - 80))
        t = _math(nt, "GREATER_THAN", d, 0.04045, loc=(900, y + 60))
        out = _math(nt, "MULTIPLY_ADD", t, _math(nt, "SUBTRACT", hi, lo, loc=(1050, y - 40)), lo, loc=(1150, y))
        nt.links.new(out, comb.inputs[ch])
    em = nt.nodes.new("ShaderNodeEmission")
    em.location = (1450, 100)
    nt.links.new(comb.outputs[0], em.inputs["Color"])
    go.location = (1650, 0)
    nt.links.new(em.outputs[0], go.inputs["Shader"])
    nt.links.new(comb.outputs[0], go.inputs["Colour"])
    nt.links.new(s, go.inputs["s"])
    return ng


def first_sun(context):
    ob = context.object
    if ob is not None and ob.type == "LIGHT" and ob.data.type == "SUN":
        return ob
    for ob in context.scene.objects:
        if ob.type == "LIGHT" and ob.data.type == "SUN" and not ob.hide_render:
            return ob
    return None


def setup_material(context, ob):
    st = ob.chiaro
    st.interpolative = True
    ng = node_group(st)
    mat = bpy.data.materials.get("chiaro: " + ob.name) or bpy.data.materials.new("chiaro: " + ob.name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_type = "GEOMETRY"
    attr.attribute_name = bridge.BRIGHTNESS_ATTRIBUTE
    attr.location = (-500, 0)
    sep = nt.nodes.new("ShaderNodeSeparateColor")
    sep.location = (-300, 0)
    nt.links.new(attr.outputs["Color"], sep.inputs[0])
    g = nt.nodes.new("ShaderNodeGroup")
    g.node_tree = ng
    g.location = (-100, 0)
    g.inputs["Dim"].default_value = (*st.dim, 1)
    g.inputs["Moderate"].default_value = (*st.mid, 1)
    g.inputs["Highlight"].default_value = (*st.high, 1)
    sun = first_sun(context)
    if sun is not None:
        d = sun.matrix_world.to_3x3().normalized().col[2]  # the lamp's +Z: towards the sun
        g.inputs["Sun Direction"].default_value = tuple(d.normalized())
    nt.links.new(sep.outputs[0], g.inputs["Brightness"])
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.location = (150, 0)
    nt.links.new(g.outputs["Shader"], out.inputs["Surface"])
    ob.data.materials.clear()
    ob.data.materials.append(mat)
    if bridge.BRIGHTNESS_ATTRIBUTE not in ob.data.attributes:
        a = ob.data.attributes.new(bridge.BRIGHTNESS_ATTRIBUTE, "FLOAT_COLOR", "POINT")
        a.data.foreach_set("color", np.full(len(ob.data.vertices) * 4, 0.5, np.float32))
    ob.data.attributes.active_color = ob.data.attributes[bridge.BRIGHTNESS_ATTRIBUTE]
    return mat


def read_attribute(ob):
    """s per vertex from the attribute (POINT, or CORNER averaged per vertex)."""
    me = ob.data
    a = me.attributes.get(bridge.BRIGHTNESS_ATTRIBUTE)
    nv = len(me.vertices)
    if a is None:
        raise RuntimeError("chiaro: %s has no '%s' attribute (run Initialise Brightness)" %
                           (ob.name, bridge.BRIGHTNESS_ATTRIBUTE))
    vals = np.empty(len(a.data) * 4, np.float32)
    a.data.foreach_get("color", vals)
    vals = vals.reshape(-1, 4)[:, 0]
    if a.domain == "POINT":
        return vals
    if a.domain == "CORNER":
        lv = np.empty(len(me.loops), np.int32)
        me.loops.foreach_get("vertex_index", lv)
        s = np.bincount(lv, weights=vals, minlength=nv)
        n = np.bincount(lv, minlength=nv)
        return (s / np.maximum(n, 1)).astype(np.float32)
    raise RuntimeError("chiaro: the '%s' attribute must be on points or face corners" % bridge.BRIGHTNESS_ATTRIBUTE)


def write_attribute(ob, per_vertex, where=None):
    """Writes s per vertex into the POINT attribute (where: a boolean vertex mask)."""
    me = ob.data
    a = me.attributes.get(bridge.BRIGHTNESS_ATTRIBUTE)
    if a is not None and (a.domain != "POINT" or a.data_type != "FLOAT_COLOR"):
        old = read_attribute(ob)
        me.attributes.remove(a)
        a = None
        if where is not None:
            per_vertex = np.where(where, per_vertex, old)
            where = None
    if a is None:
        a = me.attributes.new(bridge.BRIGHTNESS_ATTRIBUTE, "FLOAT_COLOR", "POINT")
    cur = np.empty(len(me.vertices) * 4, np.float32)
    a.data.foreach_get("color", cur)
    cur = cur.reshape(-1, 4)
    s = np.clip(np.asarray(per_vertex, np.float32), 0, 1)
    sel = np.ones(len(me.vertices), bool) if where is None else where
    cur[sel, 0] = cur[sel, 1] = cur[sel, 2] = s[sel]
    cur[sel, 3] = 1
    a.data.foreach_set("color", cur.ravel())
    me.attributes.active_color = a
    me.update()


def check_object(context, ob):
    """Refuses, before the scene is handed over, an object chiaro would not see or whose
    modifiers change its vertices (the attribute lives on the base mesh)."""
    if ob not in bridge.scene_meshes(context):
        raise RuntimeError("chiaro: %s is not visible in the render" % ob.name)
    ev = ob.evaluated_get(context.evaluated_depsgraph_get())
    n = len(ev.data.vertices) if ev.data is not None else len(ob.data.vertices)
    if n != len(ob.data.vertices):
        mods = ", ".join(m.name for m in ob.modifiers if m.show_render) or "its modifiers"
        raise RuntimeError("chiaro: %s's modifiers (%s) change its vertices (%d, not %d); apply them first"
                           % (ob.name, mods, n, len(ob.data.vertices)))


class Interp:
    """An interpolative object handed to chiaro: the scene (with its sun) and the
    vertex -> sample map."""

    def __init__(self, context, ob):
        if not ob.chiaro.interpolative:
            raise RuntimeError("chiaro: %s does not have the interpolative material (Set Up Material)" % ob.name)
        check_object(context, ob)  # before any work: the whole scene goes to chiaro below
        sun = first_sun(context)
        mask = None
        if sun is not None and sun.data.chiaro.mask is not None and sun.data.chiaro.gobo is not None:
            mask = bpy.path.abspath(sun.data.chiaro.mask.filepath)
            if not os.path.isfile(mask):  # packed in the .blend, its file gone: write it again
                mask = os.path.join(bridge.data_dir(bridge.safe_name(sun.name)), "mask.png")
                chiaro.write_image(mask, bridge.image_to_array(sun.data.chiaro.mask)[:, :, :3], depth="uint16")
        self.handed = bridge.build_scene(context, sun, mask_path=mask, camera=False)
        if ob.name not in self.handed.objects:
            raise RuntimeError("chiaro: %s is not visible in the render" % ob.name)
        _, handed, used, co = self.handed.objects[ob.name]
        if co.shape[0] != len(ob.data.vertices):
            raise RuntimeError("chiaro: %s's modifiers change its vertices; apply them first" % ob.name)
        self.sample = bridge.vertex_samples(handed, used, co)
        self.nsamples = int(self.sample.max()) + 1
        self.ob = ob
        self.scene = self.handed.scene
        self._renderer = None

    @property
    def renderer(self):
        if self._renderer is None:
            self._renderer = chiaro.Renderer(self.scene)
        return self._renderer

    def to_vertices(self, per_sample):
        v = np.asarray(per_sample, np.float32)[: self.nsamples]
        out = np.zeros(self.sample.size, np.float32)
        used = self.sample >= 0
        out[used] = v[self.sample[used]]
        return out

    def to_samples(self, per_vertex):
        out = np.zeros(self.nsamples, np.float32)
        used = self.sample >= 0
        out[self.sample[used]] = np.asarray(per_vertex, np.float32)[used]
        return out

    def default(self):
        return self.to_vertices(self.renderer.default_brightness(self.ob.name))


def _say(cls, message):
    if hasattr(cls, "poll_message_set"):  # Blender 3.0+
        cls.poll_message_set(message)


def _interp_poll(cls, context):
    """A mesh active in Object, Vertex Paint or Edit mode; otherwise says what is needed."""
    ob = context.object
    if ob is None:
        _say(cls, "Select a mesh (the interpolative material works on the active mesh)")
        return False
    if ob.type != "MESH":
        _say(cls, "Select a mesh (the active object '%s' is a %s)" % (ob.name, ob.type.title()))
        return False
    if ob.mode not in ("OBJECT", "VERTEX_PAINT", "EDIT"):
        _say(cls, "Switch to Object, Vertex Paint or Edit mode")
        return False
    return True


class _ObjectModeOp:
    """Runs in object mode (attribute writes) and returns to the mode it found."""

    def execute(self, context):
        ob = context.object
        mode = ob.mode
        if mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")
        try:
            self.run(context, ob)
        except (chiaro.Error, RuntimeError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        finally:
            if mode != "OBJECT":
                bpy.ops.object.mode_set(mode=mode)
        return {"FINISHED"}


class CHIARO_OT_setup_material(_ObjectModeOp, bpy.types.Operator):
    """Give the object chiaro's interpolative material (node group "chiaro interpolative", the
    brightness from the chiaro_s colour attribute)"""
    bl_idname = "chiaro.setup_material"
    bl_label = "Set Up Interpolative Material"
    bl_options = {"REGISTER", "UNDO"}
    poll = classmethod(_interp_poll)

    def run(self, context, ob):
        setup_material(context, ob)


class CHIARO_OT_initialise_brightness(_ObjectModeOp, bpy.types.Operator):
    """Compute chiaro's default brightness s (the sun with shadows and the light mask, through
    the shading curve) and write it into the chiaro_s attribute"""
    bl_idname = "chiaro.initialise_brightness"
    bl_label = "Initialise Brightness"
    bl_options = {"REGISTER", "UNDO"}
    poll = classmethod(_interp_poll)

    def run(self, context, ob):
        if not ob.chiaro.interpolative:
            setup_material(context, ob)
        write_attribute(ob, Interp(context, ob).default())


class CHIARO_OT_restore_brightness(_ObjectModeOp, bpy.types.Operator):
    """Return the brightness to chiaro's default: on the selected vertices, or under a brush at
    the 3D cursor (chiaro's restore dab)"""
    bl_idname = "chiaro.restore_brightness"
    bl_label = "Restore Brightness"
    bl_options = {"REGISTER", "UNDO"}
    poll = classmethod(_interp_poll)
    where: EnumProperty(name="Where", items=[("SELECTED", "Selected", "The selected vertices (all if none)"),
                                            ("CURSOR", "Brush at Cursor", "A restore dab at the 3D cursor")],
                        default="SELECTED")
    radius: FloatProperty(name="Radius", default=0.1, min=1e-6)
    alpha: FloatProperty(name="Strength", default=1.0, min=0.0, max=1.0)

    def run(self, context, ob):
        it = Interp(context, ob)
        cur = read_attribute(ob)
        if self.where == "SELECTED":
            sel = np.empty(len(ob.data.vertices), bool)
            ob.data.vertices.foreach_get("select", sel)
            if not sel.any():
                sel[:] = True
            write_attribute(ob, it.default(), where=sel)
            return
        it.scene.set_brightness(ob.name, np.clip(it.to_samples(cur), 0, 1))
        it.renderer.dab(ob.name, bridge.to_chiaro(context.scene.cursor.location), "restore", radius=self.radius,
                        alpha=self.alpha)
        write_attribute(ob, it.to_vertices(it.scene.brightness(ob.name)))


class _CbrtFileOp(_ObjectModeOp):
    """An operator on a .cbrt file: the file browser opens at the object's cbrt_path."""
    filepath: StringProperty(subtype="FILE_PATH")
    poll = classmethod(_interp_poll)

    def invoke(self, context, event):
        if not self.filepath:
            self.filepath = bpy.path.abspath(context.object.chiaro.cbrt_path)
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}


class CHIARO_OT_export_brightness(_CbrtFileOp, bpy.types.Operator):
    """Write the chiaro_s attribute as a .cbrt brightness file (bound to the object's mesh as
    the add-on hands it to chiaro)"""
    bl_idname = "chiaro.export_brightness"
    bl_label = "Export .cbrt"

    def run(self, context, ob):
        s = read_attribute(ob)
        it = Interp(context, ob)
        path = bpy.path.abspath(self.filepath or ob.chiaro.cbrt_path)
        it.scene.set_brightness(ob.name, np.clip(it.to_samples(s), 0, 1))
        it.scene.save_brightness(ob.name, path)
        if s.size and float(s.min()) == float(s.max()):
            self.report({"WARNING"}, "chiaro: wrote %s, but %s's brightness is %g everywhere: nothing is painted or "
                                     "initialised (run Initialise Brightness first)" % (path, ob.name, float(s[0])))


class CHIARO_OT_import_brightness(_CbrtFileOp, bpy.types.Operator):
    """Read a .cbrt brightness file into the chiaro_s attribute (its vertex samples; samples
    along edges and inside faces are dropped)"""
    bl_idname = "chiaro.import_brightness"
    bl_label = "Import .cbrt"
    bl_options = {"REGISTER", "UNDO"}

    def run(self, context, ob):
        it = Interp(context, ob)
        it.scene.load_brightness(ob.name, bpy.path.abspath(self.filepath or ob.chiaro.cbrt_path))
        write_attribute(ob, it.to_vertices(it.scene.brightness(ob.name)))


classes = (CHIARO_OT_setup_material, CHIARO_OT_initialise_brightness, CHIARO_OT_restore_brightness,
           CHIARO_OT_export_brightness, CHIARO_OT_import_brightness)
