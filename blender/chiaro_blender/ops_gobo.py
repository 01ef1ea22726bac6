# The gobo from a sketch: Light view -> (paint the guide) -> Optimise -> Soften and apply,
# and Breeze. Long operators are generators (Job.work) stepped by a timer on Blender's main
# thread when invoked from the UI (progress bar, Esc cancels) and run through when called
# from a script (bpy.ops.chiaro.optimise() executes; headless Blender has no timers).
#
# Host conventions (docs/blender.md, "Conventions"): every poll says what is missing
# (poll_message_set), errors are reports (never a traceback), sizes beyond chiaro's are
# clamped with a warning, the memory a run needs is estimated before it starts, one long job
# at a time per Sun, an undo step for every operator that changes data.
import math
import os
import threading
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


def say(cls, message):
    """poll_message_set (Blender 3.0+): what the disabled button's tooltip and bpy.ops say."""
    if hasattr(cls, "poll_message_set"):
        cls.poll_message_set(message)


def sun_poll(cls, context):
    """True with a Sun lamp active; otherwise False, saying what is needed."""
    ob = context.object
    if ob is not None and ob.type == "LIGHT" and ob.data.type == "SUN":
        return True
    if ob is None:
        has_sun = context.scene is not None and any(o.type == "LIGHT" and o.data.type == "SUN"
                                                    for o in context.scene.objects)
        say(cls, "Select a Sun lamp (make it the active object)" if has_sun else
            "Add a Sun lamp and select it (the scene has none)")
    elif ob.type == "LIGHT":
        say(cls, "Select a Sun lamp ('%s' is a %s lamp; chiaro's gobo needs a Sun)" % (ob.name, ob.data.type.title()))
    else:
        say(cls, "Select a Sun lamp (the active object '%s' is a %s)" % (ob.name, ob.type.title()))
    return False


# The long jobs running now, one per Sun (its Light datablock): key -> (verb, Sun's name).
RUNNING = {}


def running_key(sun_ob):
    return sun_ob.data.as_pointer()


def busy(sun_ob):
    """'already optimising 'Sun'' when a long job runs on the Sun, else None."""
    job = RUNNING.get(running_key(sun_ob))
    return None if job is None else "already %s '%s' (Esc stops it)" % job


# Sizes and memory. chiaro takes at most SIZE_MAX pixels a side; bigger typed values are
# clamped with a warning. The memory a job needs is estimated from the size before it starts
# (a simple estimate of the add-on: peak bytes a pixel measured at 512²-2048² with the
# default settings and grown for larger sizes, plus a fixed part) and a job that would not
# fit in the memory available is refused.
BYTES_PER_PIXEL = {
    "light_view": lambda layers: 56,
    "shot_view": lambda layers: 56,
    "optimise": lambda layers: 128,
    "soften": lambda layers: 16 + 28 * layers,
    "breeze": lambda layers: 24 + 56 * layers,
}
FIXED_BYTES = 64 << 20


def available_memory():
    """Bytes of memory available now (Linux: MemAvailable), or None when unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


# The shot's pull-back (docs/shot.md, "Cost"): each sunlit camera sample is held (32 bytes),
# and 24 bytes per mask texel.
PULL_BACK_BYTES_PER_SAMPLE = 32
PULL_BACK_BYTES_PER_TEXEL = 24


def memory_needed(what, width, height, layers=1):
    return width * height * BYTES_PER_PIXEL[what](max(1, layers)) + FIXED_BYTES


def pull_back_memory(camera_width, camera_height, spp, width, height):
    return camera_width * camera_height * spp * PULL_BACK_BYTES_PER_SAMPLE + width * height * PULL_BACK_BYTES_PER_TEXEL


def check_memory(what, label, width, height, layers=1, extra=0):
    need = memory_needed(what, width, height, layers) + extra
    have = available_memory()
    if have is not None and need > 0.9 * have:
        raise RuntimeError("chiaro: %s at %d x %d px needs about %.1f GB of memory (the add-on's estimate from "
                           "the size), but %.1f GB is available; lower Width and Height"
                           % (label, width, height, need / 1e9, have / 1e9))
    return need


def checked_size(op, st):
    """(width, height) of the panel, clamped to chiaro's maximum with a warning that says so."""
    clamped = []
    for attr, name in (("resolution_x", "Width"), ("resolution_y", "Height")):
        v = getattr(st, attr)
        if v > props.SIZE_MAX:
            clamped.append("%s %d px" % (name, v))
            setattr(st, attr, props.SIZE_MAX)
    if clamped:
        op.report({"WARNING"}, "chiaro: %s clamped to %d px, chiaro's largest size ([pattern] width and height)"
                  % (" and ".join(clamped), props.SIZE_MAX))
    return st.resolution_x, st.resolution_y


def check_frame_aspect(st, width, height):
    """Refuses a frame made at another aspect than width x height (the mask would stretch)."""
    if not st.frame_valid:
        return
    a, b = st.frame_width / st.frame_height, width / height
    if abs(a - b) > 0.01 * b:
        raise RuntimeError("chiaro: the frame was made for another shape (%.3g:1) than %d x %d px (%.3g:1); "
                           "run Light View again" % (a, width, height, b))


class Job:
    """Mix-in for the long operators. work(context) yields a progress fraction in [0, 1].
    One job at a time per Sun (RUNNING); Esc stops it and keeps the result so far (an undo
    step like a finished run); Ctrl-Z is held back while it runs."""
    bl_options = {"REGISTER", "UNDO"}
    tick_s = 0.05
    verb = "running"
    stopped = "chiaro: stopped (the best result so far is kept)"

    @classmethod
    def poll(cls, context):
        if not sun_poll(cls, context):
            return False
        why = busy(context.object)
        if why:
            say(cls, why[0].upper() + why[1:])
            return False
        return True

    def _claim(self, context):
        sun_ob = active_sun(context)
        why = busy(sun_ob)
        if why:
            raise RuntimeError("chiaro: " + why)
        self._key = running_key(sun_ob)
        RUNNING[self._key] = (self.verb, sun_ob.name)

    def _release(self):
        key = getattr(self, "_key", None)
        if key is not None:
            RUNNING.pop(key, None)
            self._key = None

    def run_all(self, context):
        for _ in self.work(context):
            pass

    def execute(self, context):
        try:
            self._claim(context)
            self.run_all(context)
        except (chiaro.Error, RuntimeError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        finally:
            self._release()
        return {"FINISHED"}

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            self._claim(context)
        except RuntimeError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self._gen = self.work(context)
        wm = context.window_manager
        self._timer = wm.event_timer_add(self.tick_s, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, 1000)
        return {"RUNNING_MODAL"}

    def _end(self, context):
        self._release()
        wm = context.window_manager
        if getattr(self, "_timer", None) is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        for area in context.screen.areas if context.screen else ():
            area.tag_redraw()

    def cancel(self, context):
        """Blender ends the modal operator (a file is opened, Blender quits): the job stops
        without storing anything (its data may be gone)."""
        gen = getattr(self, "_gen", None)
        if gen is not None:
            gen.close()
        self._end(context)

    def modal(self, context, event):
        try:
            if event.type == "Z" and (event.ctrl or event.oskey):
                # An undo step now would take the Sun away under the job.
                if event.value == "PRESS":
                    self.report({"WARNING"}, "chiaro: %s runs; press Esc first to undo" % self.bl_label)
                return {"RUNNING_MODAL"}
            if event.type == "ESC":
                try:
                    self._gen.throw(Cancelled())
                    for _ in self._gen:  # the job's clean-up after a cancel
                        pass
                except StopIteration:
                    pass
                self._end(context)
                self.report({"INFO"}, self.stopped)
                return {"FINISHED"}  # the kept result is an undo step
            if event.type == "TIMER":
                try:
                    f = next(self._gen)
                    if f is None:  # no fraction known (Light View)
                        text = "%s  (Esc: stop)" % self.bl_label
                    else:
                        f = min(max(f, 0.0), 1.0)
                        context.window_manager.progress_update(int(1000 * f))
                        text = "%s: %.0f%%%s  (Esc: stop and keep the best so far)" % (
                            self.bl_label, 100 * f, getattr(self, "status", ""))
                    if context.workspace is not None:
                        context.workspace.status_text_set(text)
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


def on_worker(call, cancel, fraction=None):
    """call(). In the UI on a worker thread (chiaro releases the GIL), yielding `fraction`
    while it runs, so Blender keeps redrawing and sees Esc, which calls cancel() (chiaro's
    cancel, from any thread) at once rather than when the call ends. Headless, a plain call."""
    if bpy.app.background:
        return call()
    out = {}

    def target():
        try:
            out["value"] = call()
        except BaseException as e:  # handed to the main thread below
            out["error"] = e

    worker = threading.Thread(target=target, name="chiaro", daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            yield fraction
    except (Cancelled, GeneratorExit):
        cancel()
        worker.join()
        raise
    worker.join()
    if "error" in out:
        raise out["error"]
    return out["value"]


class CHIARO_OT_light_view(Job, bpy.types.Operator):
    """Frame the mask plane on the selected objects and render chiaro's light view from the sun
    into an image (the canvas for the guide)"""
    bl_idname = "chiaro.light_view"
    bl_label = "Light View"
    verb = "rendering the light view of"
    stopped = "chiaro: Light View stopped (the light view and the frame are unchanged)"
    reframe: BoolProperty(name="Reframe", default=True, description="Frame the objects again (the panel's Frame)")

    def work(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        width, height = checked_size(self, st)
        check_memory("light_view", "Light View", width, height)
        before = (st.frame_valid, tuple(st.frame_centre), st.frame_width, st.frame_height)
        if self.reframe or not st.frame_valid:
            if st.frame_on == "CAMERA":
                c, w, h = bridge.frame_camera(context, sun_ob, width, height)
            else:
                c, w, h = bridge.frame_objects(context, sun_ob, bridge.frame_targets(context, st.frame_on),
                                               width / height)
            st.frame_centre, st.frame_width, st.frame_height = c, w, h
            st.frame_valid = True
        else:
            check_frame_aspect(st, width, height)
        handed = bridge.build_scene(context, sun_ob, camera=False)
        renderer = chiaro.Renderer(handed.scene, threads=st.threads or None)
        try:
            out = yield from on_worker(lambda: renderer.light_view(width=width, height=height, spp=st.light_view_spp,
                                                                   mask=False, aovs="beauty"), renderer.cancel)
        except Cancelled:
            st.frame_valid, st.frame_centre, st.frame_width, st.frame_height = before
            return
        rgb = np.dstack([out["beauty.R"], out["beauty.G"], out["beauty.B"]])
        img = bridge.array_to_image("chiaro light view: " + sun_ob.name, rgb, existing=st.light_view,
                                    colorspace="Linear")
        st.light_view = img
        if st.guide is None:
            st.guide = bridge.array_to_image("chiaro guide: " + sun_ob.name, np.clip(rgb, 0, 1), colorspace="Linear")
        show_image(context, st.guide)


def camera_poll(cls, context):
    """A Job's poll and, for the shot's operators, the scene's active camera."""
    if not Job.poll.__func__(cls, context):
        return False
    cam = context.scene.camera if context.scene is not None else None
    if cam is None or cam.type != "CAMERA":
        say(cls, "Set the scene's active camera (Scene properties > Camera): the shot is its view")
        return False
    return True


class CHIARO_OT_shot_view(Job, bpy.types.Operator):
    """Render the active camera's view with chiaro (the scene as the add-on hands it over, without
    the gobo) into the image "chiaro shot: SUN", the canvas to paint the light on (white = sun,
    black = shade); Fit to becomes Shot"""
    bl_idname = "chiaro.shot_view"
    bl_label = "Shot View"
    verb = "rendering the shot view of"
    stopped = "chiaro: Shot View stopped (the shot image is unchanged)"

    poll = classmethod(camera_poll)

    def work(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        bridge.shot_camera(context, "Shot View")
        cw, ch = bridge.shot_size(context.scene)
        check_memory("shot_view", "Shot View", cw, ch)
        handed = bridge.build_scene(context, sun_ob, camera=True)
        renderer = chiaro.Renderer(handed.scene, threads=st.threads or None)
        try:
            out = yield from on_worker(lambda: renderer.render(spp=st.shot_spp, mask=False, aovs="beauty"),
                                       renderer.cancel)
        except Cancelled:
            return
        rgb = np.clip(np.dstack([out["beauty.R"], out["beauty.G"], out["beauty.B"]]), 0.0, 1.0)
        name = "chiaro shot: " + sun_ob.name
        st.shot = bridge.array_to_image(name, rgb, existing=bpy.data.images.get(name), colorspace="Linear")
        st.fit_to = "SHOT"
        show_image(context, st.shot)


def f32(x):
    """A float property's value as the decimal it was typed as (properties are float32:
    0.04 reads back as 0.03999999910593033, which the pattern file would record)."""
    return float("%.7g" % x)


def _fields(st, section, keys, prefix=""):
    params = {"pattern": props.PATTERN_PARAMETERS, "soften": props.SOFTEN_PARAMETERS,
              "motion": props.MOTION_PARAMETERS}[section]
    kw = {}
    for key in keys:
        v = getattr(st, prefix + key)
        t = params[key].type
        if t == "float":
            v = f32(v)
        elif t == "text" and props.HOST_OVERRIDES.get(section, {}).get(key, {}).get("subtype") == "FILE_PATH" and v:
            v = bpy.path.abspath(v)
        kw[key] = v
    return kw


def pattern_params(st):
    """The panel's [pattern] keys as the optimiser's keyword arguments."""
    kw = dict(width=st.resolution_x, height=st.resolution_y)
    kw.update(_fields(st, "pattern", props.PANEL_PATTERN_KEYS))
    return kw


def motion_params(st):
    """The panel's [motion] keys (Light.chiaro.motion_KEY) as Breeze's keyword arguments."""
    return _fields(st, "motion", props.MOTION_KEYS, "motion_")


def check_guide(st, width, height):
    """The guide's pixels against the pattern's size: the same shape, or a refusal that says
    what to change (a square mask on a 4:3 frame lands stretched)."""
    if st.guide is None:
        raise RuntimeError("chiaro: no guide image (run Light View, paint it, or pick an image)")
    gw, gh = st.guide.size
    if gw == 0 or gh == 0:
        raise RuntimeError("chiaro: the guide '%s' has no pixels" % st.guide.name)
    if abs(gw * height - gh * width) > max(gw, gh, width, height):  # more than a pixel's worth
        raise RuntimeError("chiaro: the guide '%s' is %d x %d px (%.3g:1) but the pattern is %d x %d px (%.3g:1); "
                           "set Height to %d and run Light View again, or use a guide of the frame's shape"
                           % (st.guide.name, gw, gh, gw / gh, width, height, width / height,
                              max(1, round(width * gh / gw))))


def guide_array(st):
    if st.guide is None:
        raise RuntimeError("chiaro: no guide image (run Light View, paint it, or pick an image)")
    return chiaro.value_channel(bridge.image_to_array(st.guide)[:, :, :3])


def pull_back(context, sun_ob, width, height):
    """Fit to Shot (docs/shot.md): the Sun's shot painting pulled back through the active
    camera onto the mask plane of width x height px, as chiaro.shot_guide does for the
    scene as build_scene hands it over. Frames the plane on the camera first when the Sun
    has no frame (Frame: Camera). A generator (the pull-back runs on a worker thread in the
    UI; Esc waits for it: it has no cancel). Returns (guide, weight), (H, W) float32."""
    st = sun_ob.data.chiaro
    if st.shot is None:
        raise RuntimeError("chiaro: Fit to is Shot but there is no shot painting (run Shot View and paint on "
                           "\"chiaro shot: %s\", or pick an image as the Shot painting)" % sun_ob.name)
    bridge.shot_camera(context, "Fit to Shot")
    painting = bridge.image_to_array(st.shot)[:, :, :3]
    cw, ch = bridge.shot_size(context.scene)
    check_memory("optimise", "Optimise", width, height,
                 extra=pull_back_memory(cw, ch, st.shot_spp, width, height))
    if not st.frame_valid:
        c, w, h = bridge.frame_camera(context, sun_ob, width, height)
        st.frame_centre, st.frame_width, st.frame_height = c, w, h
        st.frame_valid = True
    check_frame_aspect(st, width, height)
    handed = bridge.build_scene(context, sun_ob, camera=True)
    try:
        shot = yield from on_worker(lambda: chiaro.shot_guide(handed.scene, "camera", painting, (width, height),
                                                              spp=st.shot_spp, threads=st.threads or None),
                                    lambda: None)
    except chiaro.Error as e:
        raise RuntimeError("chiaro: Fit to Shot: %s" % e) from None
    if shot.samples == 0:
        raise RuntimeError("chiaro: Fit to Shot: the sun lights nothing the camera sees (no sunlit camera sample "
                           "reads the mask), so the painting says nothing about the gobo")
    return shot.guide, shot.weight


def make_optimiser(op, guide, shapes, st, kw):
    """chiaro.PatternOptimizer(guide, shapes, **kw). A chiaro module from before weight maps
    (issue 27) takes no weight=: the shot's guide is then fitted unweighted, with a warning."""
    try:
        return chiaro.PatternOptimizer(guide, shapes, threads=st.threads or None, **kw)
    except (TypeError, chiaro.Error) as e:
        if "weight" not in kw or (isinstance(e, chiaro.Error) and "weight" not in str(e)):
            raise
    kw = {k: v for k, v in kw.items() if k != "weight"}
    op.report({"WARNING"}, "chiaro: this chiaro module's PatternOptimizer takes no weight map: the shot's guide is "
                           "fitted without the weights (every mask pixel counts the same); update the add-on")
    return chiaro.PatternOptimizer(guide, shapes, threads=st.threads or None, **kw)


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
    verb = "optimising"
    chunk_s = 0.1  # run() slices between the modal operator's looks at the events (Esc)

    def work(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        width, height = checked_size(self, st)
        shapes = [s.strip() for s in st.shapes.split(";") if s.strip()] or ["builtin:leaf"]
        shapes = [bpy.path.abspath(s) if not s.startswith("builtin:") else s for s in shapes]
        kw = pattern_params(st)
        if st.fit_to == "SHOT":
            before = (st.frame_valid, tuple(st.frame_centre), st.frame_width, st.frame_height)
            try:
                guide, kw["weight"] = yield from pull_back(context, sun_ob, width, height)
            except Cancelled:
                st.frame_valid, st.frame_centre, st.frame_width, st.frame_height = before
                self.stopped = "chiaro: Optimise stopped in the shot's pull-back (the pattern and the frame unchanged)"
                return
        else:
            check_guide(st, width, height)
            check_frame_aspect(st, width, height)
            check_memory("optimise", "Optimise", width, height)
            guide = guide_array(st)
        opt = make_optimiser(self, guide, shapes, st, kw)
        self.optimiser = opt
        limit = f32(st.time_limit)
        last_preview = time.monotonic()
        try:
            while True:
                # The time limit passes through to the optimiser: each slice is at most what
                # is left of it, so a run stops at the limit (inside an iteration where the
                # library can), not a slice or an iteration later.
                chunk = self.chunk_s
                if limit > 0:
                    left = limit - opt.elapsed_s
                    if left <= 0:
                        break
                    chunk = min(chunk, left)
                reason = yield from on_worker(lambda: opt.run(time_limit=chunk), opt.cancel,
                                              opt.iterations / max(1, st.max_iterations))
                if reason != "time_limit":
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
    """[soften]: the keys the scene sets (HOST_KEYS) and the panel's soften_KEY fields."""
    st = sun_ob.data.chiaro
    # chiaro's range (SUN_ANGULAR_DIAMETER_MAX); soften refuses 0 (a point sun has no blur), so a
    # Blender sun of angle 0 softens by a hundredth of a degree.
    angle = min(chiaro.SUN_ANGULAR_DIAMETER_MAX, math.degrees(sun_ob.data.angle))
    kw = dict(plane_width=st.frame_width, sun_diameter=max(0.01, angle))
    kw.update(_fields(st, "soften", props.SOFTEN_KEYS, "soften_"))
    return kw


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
        # Into the active collection, as Blender's Add menu does.
        coll = context.collection if context.collection is not None else context.scene.collection
        coll.objects.link(ob)
    ob.data = me
    ob[bridge.GOBO_TAG] = sun_ob.name
    rot = Matrix((right, upp, d)).transposed().to_4x4()
    ob.matrix_world = Matrix.Translation(centre) @ rot
    for attr in ("visible_camera", "visible_diffuse", "visible_glossy", "visible_transmission", "visible_volume_scatter"):
        setattr(ob, attr, False)
    ob.visible_shadow = True
    # The viewport draws its bounds (a rectangle), not a wall in front of the scene nor a wire.
    ob.display_type = "BOUNDS"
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


def blend_path(path):
    """`path` relative to the saved .blend ('//chiaro/...'), as Blender keeps its own paths,
    so moving the project folder keeps the image; absolute when the .blend is not saved."""
    if not bpy.data.filepath:
        return path
    try:
        return bpy.path.relpath(path)
    except ValueError:  # another drive (Windows)
        return path


def load_image_file(path, name, pack=True):
    img = bpy.data.images.get(name)
    if img is not None:
        bpy.data.images.remove(img)
    img = bpy.data.images.load(path, check_existing=False)
    img.name = name
    img.filepath = blend_path(path)
    img.colorspace_settings.name = "Non-Color"
    if pack:
        img.pack()  # the .blend keeps it (a file in an unsaved session's temporary folder goes)
    return img


def layer_list(st):
    """[[soften.layer]] of the Layer distances text; a word that is not a number is reported."""
    ds = []
    for tok in st.layer_distances.replace(",", " ").split():
        try:
            d = float(tok)
        except ValueError:
            d = float("nan")
        if not math.isfinite(d):
            raise RuntimeError("chiaro: Layer distances: '%s' is not a number (distances in world units separated "
                               "by spaces, e.g. '6 16')" % tok)
        ds.append(d)
    return [{"distance": d, "share": 1.0} for d in ds or [6.0, 16.0]]


class CHIARO_OT_soften_apply(bpy.types.Operator):
    """Soften the pattern (chiaro soften) and set it up in the scene: a plane square to the sun
    at chiaro's mask plane, seen only by shadow rays, with the mask as its transparency"""
    bl_idname = "chiaro.soften_apply"
    bl_label = "Soften and Apply"
    bl_options = {"REGISTER", "UNDO"}

    poll = classmethod(sun_poll)

    def execute(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        try:
            layers = layer_list(st)
            params = soften_params(sun_ob)
            width, height = checked_size(self, st)
            pattern = load_pattern(st)
            if not st.frame_valid:
                raise RuntimeError("chiaro: no frame yet (run Light View)")
            check_frame_aspect(st, width, height)
            check_memory("soften", "Soften", width, height, len(layers))
            folder = bridge.data_dir(bridge.safe_name(sun_ob.name))
            res = chiaro.soften(pattern, width=width, height=height, keep_layers=True,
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
        except (chiaro.Error, RuntimeError, ValueError) as e:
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
    verb = "rendering the breeze of"

    def work(self, context):
        sun_ob = active_sun(context)
        st = sun_ob.data.chiaro
        layers = layer_list(st)
        soften = dict(layer=layers, **soften_params(sun_ob))
        motion = motion_params(st)
        width, height = checked_size(self, st)
        pattern = load_pattern(st)
        if st.gobo is None or st.gobo.name not in context.scene.objects:
            raise RuntimeError("chiaro: no gobo plane (run Soften and Apply first)")
        check_frame_aspect(st, width, height)
        check_memory("breeze", "Breeze", width, height, len(layers))
        folder = bridge.data_dir(bridge.safe_name(sun_ob.name), "breeze")
        breeze = chiaro.Breeze(pattern, width=width, height=height, threads=st.threads or None, soften=soften,
                               **motion)
        n = st.breeze_frames
        if n > breeze.shot_length:
            raise RuntimeError("chiaro: Frames %d is more than the shot's %d frames (Shot length, or Excitation "
                               "frames when it is 0)" % (n, breeze.shot_length))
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
        else:
            self.report({"INFO"}, "chiaro: %d breeze frames in %s (mask.####.png, relative to the .blend)"
                        % (n, blend_path(folder).rstrip("/\\") + "/"))
        img = load_image_file(first, "chiaro breeze: " + sun_ob.name, pack=False)
        img.source = "SEQUENCE"
        img["chiaro_frames"] = n
        # The soft frames replace whatever planes Soften and Apply made (one per layer too):
        # one plane at the frame.
        CHIARO_OT_soften_apply.remove_planes(sun_ob)
        st.gobo = plane_object(context, "chiaro gobo: " + sun_ob.name, sun_ob, Vector(st.frame_centre),
                               st.frame_width, st.frame_height, img)


class CHIARO_OT_use_as_guide(bpy.types.Operator):
    """Use the Image Editor's image as the active Sun's guide (the sketch Optimise follows)"""
    bl_idname = "chiaro.use_as_guide"
    bl_label = "Use as Guide"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        space = context.space_data
        if space is None or space.type != "IMAGE_EDITOR" or space.image is None:
            say(cls, "Open an image in the Image Editor")
            return False
        return sun_poll(cls, context)

    def execute(self, context):
        st = active_sun(context).data.chiaro
        st.guide = context.space_data.image
        w, h = st.guide.size
        if (w, h) != (st.resolution_x, st.resolution_y):
            self.report({"WARNING"}, "chiaro: the guide is %d x %d px, the pattern %d x %d px (Optimise refuses "
                                     "another shape)" % (w, h, st.resolution_x, st.resolution_y))
        return {"FINISHED"}


classes = (CHIARO_OT_light_view, CHIARO_OT_shot_view, CHIARO_OT_optimise, CHIARO_OT_soften_apply, CHIARO_OT_breeze,
           CHIARO_OT_use_as_guide)
