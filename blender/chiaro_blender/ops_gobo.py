# The gobo from a sketch: Light view -> (paint the guide) -> Optimise -> Soften and apply,
# and Breeze. Long operators are generators (Job.work) stepped by a timer on Blender's main
# thread when invoked from the UI (progress bar, Esc cancels) and run through when called
# from a script (bpy.ops.chiaro.optimise() executes; headless Blender has no timers).
import math
import os
import time

import bpy
import numpy as np
from bpy.props import BoolProperty
from mathutils import Matrix, Vector

from . import bridge, props
from .bridge import chiaro


class Cancelled(Exception):
    """Thrown into a Job's generator when the user presses Esc."""


def active_sun(context):
    ob = context.object
    if ob is not None and ob.type == "LIGHT" and ob.data.type == "SUN":
        return ob
    return None


class Job:
    """Mix-in for the long operators. work(context) yields a progress fraction in [0, 1]."""
    bl_options = {"REGISTER"}
    tick_s = 0.05

    @classmethod
    def poll(cls, context):
        return active_sun(context) is not None

    def run_all(self, context):
        for _ in self.work(context):
            pass

    def execute(self, context):
        try:
            self.run_all(context)
        except (chiaro.Error, RuntimeError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        self._gen = self.work(context)
        wm = context.window_manager
        self._timer = wm.event_timer_add(self.tick_s, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, 1000)
        return {"RUNNING_MODAL"}

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        for area in context.screen.areas if context.screen else ():
            area.tag_redraw()

    def modal(self, context, event):
        try:
            if event.type == "ESC":
                try:
                    self._gen.throw(Cancelled())
                    for _ in self._gen:  # the job's clean-up after a cancel
                        pass
                except StopIteration:
                    pass
                self._end(context)
                self.report({"INFO"}, "chiaro: cancelled (the best result so far is kept)")
                return {"CANCELLED"}
            if event.type == "TIMER":
                try:
                    f = next(self._gen)
                    context.window_manager.progress_update(int(1000 * min(max(f, 0.0), 1.0)))
                    if context.workspace is not None:
                        context.workspace.status_text_set("%s: %.0f%%%s  (Esc: stop and keep the best so far)" % (
                            self.bl_label, 100 * min(max(f, 0.0), 1.0), getattr(self, "status", "")))
                except StopIteration:
                    self._end(context)
                    return {"FINISHED"}
        except (chiaro.Error, RuntimeError, ValueError) as e:
            self._end(context)
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return {"PASS_THROUGH"}


def show_image(context, img):
    """Shows `img` in the first image editor of the screen (none in headless Blender)."""
    if context.screen is None:
        return
    for area in context.screen.areas:
        if area.type == "IMAGE_EDITOR":
            area.spaces.active.image = img
            area.tag_redraw()
            return


class CHIARO_OT_light_view(bpy.types.Operator):
    """Frame the mask plane on the selected objects and render chiaro's light view from the sun
    into an image (the canvas for the guide)"""
    bl_idname = "chiaro.light_view"
    bl_label = "Light View"
    bl_options = {"REGISTER", "UNDO"}
    reframe: BoolProperty(name="Reframe", default=True, description="Frame the selected objects again")

    @classmethod
    def poll(cls, context):
        return active_sun(context) is not None

    def execute(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        try:
            if self.reframe or not st.frame_valid:
                c, w, h = bridge.frame_objects(context, sun_ob, bridge.selected_or_all(context),
                                               st.resolution_x / st.resolution_y)
                st.frame_centre, st.frame_width, st.frame_height = c, w, h
                st.frame_valid = True
            handed = bridge.build_scene(context, sun_ob, camera=False)
            out = chiaro.Renderer(handed.scene, threads=st.threads or None).light_view(
                width=st.resolution_x, height=st.resolution_y, spp=st.light_view_spp, mask=False,
                aovs="beauty")
        except (chiaro.Error, RuntimeError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        rgb = np.dstack([out["beauty.R"], out["beauty.G"], out["beauty.B"]])
        img = bridge.array_to_image("chiaro light view: " + sun_ob.name, rgb, existing=st.light_view,
                                    colorspace="Linear")
        st.light_view = img
        if st.guide is None:
            st.guide = bridge.array_to_image("chiaro guide: " + sun_ob.name, np.clip(rgb, 0, 1), colorspace="Linear")
        show_image(context, st.guide)
        return {"FINISHED"}


def f32(x):
    """A float property's value as the decimal it was typed as (properties are float32:
    0.04 reads back as 0.03999999910593033, which the pattern file would record)."""
    return float("%.7g" % x)


def pattern_params(st):
    """The panel's [pattern] keys as the optimiser's keyword arguments."""
    kw = dict(width=st.resolution_x, height=st.resolution_y)
    for key in props.PANEL_PATTERN_KEYS:
        v = getattr(st, key)
        kw[key] = f32(v) if props.PATTERN_PARAMETERS[key].type == "float" else v
    return kw


def guide_array(st):
    if st.guide is None:
        raise RuntimeError("chiaro: no guide image (run Light View, paint it, or pick an image)")
    return chiaro.value_channel(bridge.image_to_array(st.guide)[:, :, :3])


def store_pattern(sun_ob, pattern):
    st = sun_ob.data.chiaro
    txt = st.pattern or bpy.data.texts.get("chiaro pattern: " + sun_ob.name) or \
        bpy.data.texts.new("chiaro pattern: " + sun_ob.name)
    txt.from_string(pattern.to_json())
    st.pattern = txt


def load_pattern(st):
    if st.pattern is None:
        raise RuntimeError("chiaro: no pattern yet (run Optimise)")
    return chiaro.Pattern.from_json(st.pattern.as_string(), st.pattern.name)


class CHIARO_OT_optimise(Job, bpy.types.Operator):
    """Optimise a light pattern that follows the guide (chiaro pattern); Esc stops and keeps the
    best pattern so far"""
    bl_idname = "chiaro.optimise"
    bl_label = "Optimise"

    def work(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        shapes = [s.strip() for s in st.shapes.split(";") if s.strip()] or ["builtin:leaf"]
        shapes = [bpy.path.abspath(s) if not s.startswith("builtin:") else s for s in shapes]
        opt = chiaro.PatternOptimizer(guide_array(st), shapes, threads=st.threads or None, **pattern_params(st))
        self.optimiser = opt
        last_preview = time.monotonic()
        try:
            while True:
                reason = opt.run(time_limit=0.1)
                if reason != "time_limit" or (st.time_limit > 0 and opt.elapsed_s >= st.time_limit):
                    break
                if not bpy.app.background and time.monotonic() - last_preview > 0.5:
                    st.preview = bridge.array_to_image("chiaro preview: " + sun_ob.name, opt.reference_mask(),
                                                       existing=st.preview, pack=False)
                    show_image(context, st.preview)
                    last_preview = time.monotonic()
                self.status = ", iteration %d, z = %.4f" % (opt.iterations, opt.z)
                yield opt.iterations / max(1, st.max_iterations)
        except Cancelled:
            pass
        store_pattern(sun_ob, opt.pattern())
        # The preview is not packed: the pattern (its text block) is what the .blend keeps.
        st.preview = bridge.array_to_image("chiaro preview: " + sun_ob.name, opt.reference_mask(), existing=st.preview,
                                           pack=False)
        show_image(context, st.preview)
        self.report({"INFO"}, "chiaro: %d iterations, z = %.4f" % (opt.iterations, opt.z))


def soften_params(sun_ob):
    st = sun_ob.data.chiaro
    # chiaro's range (SUN_ANGULAR_DIAMETER_MAX); soften refuses 0 (a point sun has no blur), so a
    # Blender sun of angle 0 softens by a hundredth of a degree.
    angle = min(chiaro.SUN_ANGULAR_DIAMETER_MAX, math.degrees(sun_ob.data.angle))
    return dict(plane_width=st.frame_width, sun_diameter=max(0.01, angle))


def plane_object(context, name, sun_ob, centre, width, height, image, extend=3.0):
    """A plane square to the sun at `centre` (Blender), the mask `image` across its central
    width x height (the plane is `extend` times larger; the mask's edge pixels continue
    beyond, as chiaro's wrap = clamp), seen only by shadow rays."""
    right, upp, d = bridge.plane_axes_blender(sun_ob)
    me = bpy.data.meshes.get(name)
    if me is None:
        me = bpy.data.meshes.new(name)
    else:
        me.clear_geometry()
    k = extend / 2
    verts = [(-k * width, -k * height, 0), (k * width, -k * height, 0), (k * width, k * height, 0), (-k * width, k * height, 0)]
    me.from_pydata(verts, [], [(0, 1, 2, 3)])
    uv = me.uv_layers.new(name="UVMap")
    for loop, (x, y, _) in zip(me.loops, [verts[i] for i in (0, 1, 2, 3)]):
        uv.data[loop.index].uv = (x / width + 0.5, y / height + 0.5)
    me.update()
    ob = bpy.data.objects.get(name)
    if ob is None:
        ob = bpy.data.objects.new(name, me)
        context.scene.collection.objects.link(ob)
    ob.data = me
    ob[bridge.GOBO_TAG] = sun_ob.name
    rot = Matrix((right, upp, d)).transposed().to_4x4()
    ob.matrix_world = Matrix.Translation(centre) @ rot
    for attr in ("visible_camera", "visible_diffuse", "visible_glossy", "visible_transmission", "visible_volume_scatter"):
        setattr(ob, attr, False)
    ob.visible_shadow = True
    ob.display_type = "WIRE"  # the viewport shows its outline, not a wall in front of the scene
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    tc = nt.nodes.new("ShaderNodeTexCoord")
    tex = nt.nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = "Linear"
    tex.extension = "EXTEND"
    tr = nt.nodes.new("ShaderNodeBsdfTransparent")
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(tc.outputs["UV"], tex.inputs["Vector"])
    nt.links.new(tex.outputs["Color"], tr.inputs["Color"])
    nt.links.new(tr.outputs[0], out.inputs["Surface"])
    tc.location, tex.location, tr.location, out.location = (-600, 0), (-400, 0), (-100, 0), (100, 0)
    mat.blend_method = "HASHED"  # EEVEE: alpha-hashed shadows
    mat.shadow_method = "HASHED"
    if image.source == "SEQUENCE":
        tex.image_user.frame_duration = image.get("chiaro_frames", 1)
        tex.image_user.frame_start = 1
        tex.image_user.frame_offset = 0
        tex.image_user.use_auto_refresh = True
        tex.image_user.use_cyclic = True
    me.materials.clear()
    me.materials.append(mat)
    cyc = context.scene.cycles if hasattr(context.scene, "cycles") else None
    if cyc is not None and cyc.transparent_max_bounces < 4:
        cyc.transparent_max_bounces = 4  # shadow rays pass the plane(s) as transparent bounces
    return ob


def load_image_file(path, name, pack=True):
    img = bpy.data.images.get(name)
    if img is not None:
        bpy.data.images.remove(img)
    img = bpy.data.images.load(path, check_existing=False)
    img.name = name
    img.colorspace_settings.name = "Non-Color"
    if pack:
        img.pack()  # the .blend keeps it (a file in an unsaved session's temporary folder goes)
    return img


def layer_list(st):
    ds = [float(x) for x in st.layer_distances.replace(",", " ").split()] or [6.0, 16.0]
    return [{"distance": d, "share": 1.0} for d in ds]


class CHIARO_OT_soften_apply(bpy.types.Operator):
    """Soften the pattern (chiaro soften) and set it up in the scene: a plane square to the sun
    at chiaro's mask plane, seen only by shadow rays, with the mask as its transparency"""
    bl_idname = "chiaro.soften_apply"
    bl_label = "Soften and Apply"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return active_sun(context) is not None

    def execute(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        try:
            pattern = load_pattern(st)
            if not st.frame_valid:
                raise RuntimeError("chiaro: no frame yet (run Light View)")
            folder = bridge.data_dir(bridge.safe_name(sun_ob.name))
            params = soften_params(sun_ob)
            layers = layer_list(st)
            res = chiaro.soften(pattern, width=st.resolution_x, height=st.resolution_y, keep_layers=True,
                                layer=layers, threads=st.threads or None, **params)
            path = os.path.join(folder, "mask.png")
            chiaro.write_image(path, res["mask"], depth="uint16")
            img = load_image_file(path, "chiaro mask: " + sun_ob.name)
            st.mask = img
            self.remove_planes(sun_ob)
            centre = Vector(st.frame_centre)
            if not st.per_layer:
                st.gobo = plane_object(context, "chiaro gobo: " + sun_ob.name, sun_ob, centre, st.frame_width,
                                       st.frame_height, img)
            else:
                _, _, d = bridge.plane_axes_blender(sun_ob)
                for k, (lay, sharp) in enumerate(zip(layers, res["sharp"])):
                    p = os.path.join(folder, "layer%d.png" % k)
                    chiaro.write_image(p, sharp, depth="uint16")
                    li = load_image_file(p, "chiaro layer %d: %s" % (k, sun_ob.name))
                    ob = plane_object(context, "chiaro gobo %d: %s" % (k, sun_ob.name), sun_ob,
                                      centre + d * lay["distance"], st.frame_width, st.frame_height, li)
                    if k == 0:
                        st.gobo = ob
        except (chiaro.Error, RuntimeError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        show_image(context, img)
        return {"FINISHED"}

    @staticmethod
    def remove_planes(sun_ob):
        for ob in list(bpy.data.objects):
            if ob.get(bridge.GOBO_TAG) == sun_ob.name:
                bpy.data.objects.remove(ob)


class CHIARO_OT_breeze(Job, bpy.types.Operator):
    """Render the pattern moving in a breeze (chiaro animate) as an image sequence on the gobo
    plane, frame f of the sequence on scene frame f"""
    bl_idname = "chiaro.breeze"
    bl_label = "Breeze"

    def work(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        pattern = load_pattern(st)
        if st.gobo is None or st.gobo.name not in context.scene.objects:
            raise RuntimeError("chiaro: no gobo plane (run Soften and Apply first)")
        folder = bridge.data_dir(bridge.safe_name(sun_ob.name), "breeze")
        breeze = chiaro.Breeze(pattern, width=st.resolution_x, height=st.resolution_y, threads=st.threads or None,
                               soften=dict(layer=layer_list(st), **soften_params(sun_ob)))
        n = st.breeze_frames
        first = None
        try:
            for f in range(1, n + 1):
                p = os.path.join(folder, "mask.%04d.png" % f)
                chiaro.write_image(p, breeze.frame(f), depth="uint16")
                first = first or p
                yield f / n
        except Cancelled:
            n = f - 1
        if first is None:
            return
        if not bpy.data.filepath:
            self.report({"WARNING"}, "chiaro: the breeze frames are in a temporary folder (%s) that goes when "
                                     "Blender quits; save the .blend first to keep them beside it" % folder)
        img = load_image_file(first, "chiaro breeze: " + sun_ob.name, pack=False)
        img.source = "SEQUENCE"
        img["chiaro_frames"] = n
        # The soft frames replace whatever planes Soften and Apply made (one per layer too):
        # one plane at the frame.
        CHIARO_OT_soften_apply.remove_planes(sun_ob)
        st.gobo = plane_object(context, "chiaro gobo: " + sun_ob.name, sun_ob, Vector(st.frame_centre),
                               st.frame_width, st.frame_height, img)


classes = (CHIARO_OT_light_view, CHIARO_OT_optimise, CHIARO_OT_soften_apply, CHIARO_OT_breeze)
