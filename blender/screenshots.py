"""The screenshots of docs/blender.md (docs/img/blender_*.png), in two steps:

    blender -b --factory-startup -P blender/screenshots.py -- setup BUILD OUT.blend
    xvfb-run -a -s '-screen 0 1600x1000x24' blender OUT.blend -P blender/screenshots.py -- shoot BUILD docs/img

The first builds a small scene with the add-on (installed from BUILD/chiaro_blender.zip,
BLENDER_USER_SCRIPTS set to a temporary folder) and saves it; the second opens it with the UI
(no splash: a file is given), arranges the areas, runs Optimise as the modal operator, Esc
simulated after a moment (needs --enable-event-simulate), and saves each panel's picture."""
import math
import os
import sys

import bpy
import numpy as np
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1:]
mode, build = args[0], os.path.abspath(args[1])


def enable():
    import addon_utils
    if not addon_utils.check("chiaro_blender")[1]:
        bpy.ops.preferences.addon_install(filepath=os.path.join(build, "chiaro_blender.zip"), overwrite=True)
        bpy.ops.preferences.addon_enable(module="chiaro_blender")


def setup(out):
    bpy.ops.wm.read_factory_settings(use_empty=False)
    enable()
    sc = bpy.context.scene
    for ob in list(sc.objects):
        bpy.data.objects.remove(ob)
    bpy.ops.mesh.primitive_plane_add(size=6)
    ground = bpy.context.object
    ground.name = "ground"
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, location=(0.5, 0.3, 0.6))
    ball = bpy.context.object
    ball.name = "ball"
    bpy.ops.object.shade_smooth()
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy = 3.0
    so = bpy.data.objects.new("sun", sun)
    sc.collection.objects.link(so)
    so.location = (2, -2, 5)
    so.rotation_euler = Vector((0.35, -0.25, 1.0)).normalized().to_track_quat("Z", "Y").to_euler()
    cam = bpy.data.cameras.new("camera")
    co = bpy.data.objects.new("camera", cam)
    sc.collection.objects.link(co)
    co.location = (6, -6, 5)
    co.rotation_euler = (math.radians(60), 0, math.radians(45))
    sc.camera = co
    sc.render.engine = "CYCLES"
    st = sun.chiaro if hasattr(sun, "chiaro") else sun.data.chiaro
    st.resolution_x = st.resolution_y = 128
    st.max_iterations = 100000
    for o in sc.objects:
        o.select_set(o in (ground, ball, so))
    bpy.context.view_layer.objects.active = so
    bpy.ops.chiaro.light_view()
    from chiaro_blender.bridge import array_to_image, chiaro
    st.guide = array_to_image("guide", chiaro.builtin_guide(128, 128))
    st.max_iterations = 150
    bpy.ops.chiaro.optimise()
    bpy.ops.chiaro.soften_apply()
    st.max_iterations = 100000  # the UI run is stopped by Esc
    for o in sc.objects:
        o.select_set(False)
    ball.select_set(True)
    bpy.context.view_layer.objects.active = ball
    bpy.ops.chiaro.initialise_brightness()
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(out))


def shoot(folder):
    enable()
    os.makedirs(folder, exist_ok=True)
    w = bpy.context.window_manager.windows[0]
    scr = w.screen
    areas = {a.type: a for a in scr.areas}
    big = areas["VIEW_3D"]
    side = areas["PROPERTIES"]
    sun, ball = bpy.data.objects["sun"], bpy.data.objects["ball"]
    state = {"step": 0}

    def save_area(area, name, scale=0.75):
        path = os.path.join(folder, name)
        with bpy.context.temp_override(window=w, area=area, screen=scr):
            bpy.ops.screen.screenshot_area(filepath=path)
        img = bpy.data.images.load(path)
        img.scale(int(img.size[0] * scale), int(img.size[1] * scale))
        img.filepath_raw = path
        img.file_format = "PNG"
        img.save()
        bpy.data.images.remove(img)
        print("screenshots: wrote", path)

    def select(ob):
        for o in bpy.context.scene.objects:
            o.select_set(False)
        ob.select_set(True)
        bpy.context.view_layer.objects.active = ob

    def tick():
        s = state["step"]
        state["step"] += 1
        if s == 0:
            select(sun)
            # Light View as the modal operator (on a worker thread): done by step 5.
            with bpy.context.temp_override(window=w, area=big, screen=scr):
                state["lv"] = str(bpy.ops.chiaro.light_view("INVOKE_DEFAULT", reframe=False))
            big.type = "PROPERTIES"
        elif s == 1:
            big.spaces.active.context = "DATA"
        elif s == 2:
            save_area(big, "blender_sun_panel.png")
            select(ball)
            big.spaces.active.context = "OBJECT"
        elif s == 3:
            save_area(big, "blender_object_panel.png")
            big.type = "VIEW_3D"
            big.spaces.active.show_region_ui = True
            big.spaces.active.region_3d.view_perspective = "CAMERA"
            select(sun)
        elif s == 4:
            # Click the sidebar's "chiaro" tab (the fourth, under Item, Tool and View).
            x, y = big.x + big.width - 10, big.y + big.height - 220
            try:
                w.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
                w.event_simulate(type="LEFTMOUSE", value="PRESS", x=x, y=y)
                w.event_simulate(type="LEFTMOUSE", value="RELEASE", x=x, y=y)
            except Exception as e:
                print("screenshots: no event simulation:", e)
        elif s == 5:
            import chiaro_blender.ops_gobo as ops_gobo
            state["lv"] += " finished" if not ops_gobo.RUNNING else " still running"
            save_area(big, "blender_view3d_panel.png", scale=0.6)
            big.type = "IMAGE_EDITOR"
            big.spaces.active.image = sun.data.chiaro.guide
            with bpy.context.temp_override(window=w, area=big, screen=scr):
                bpy.ops.chiaro.optimise("INVOKE_DEFAULT")
            state["t0"] = sun.data.chiaro.preview
        elif s == 6:
            # While it runs: a second Optimise on the same Sun is refused (its poll says why),
            # and Ctrl-Z is held back (an undo step would take the Sun away under the job).
            with bpy.context.temp_override(window=w, area=big, screen=scr):
                try:
                    state["second"] = "accepted: %s" % bpy.ops.chiaro.optimise("INVOKE_DEFAULT")
                except RuntimeError as e:
                    state["second"] = "refused: %s" % e
                try:
                    w.event_simulate(type="Z", value="PRESS", ctrl=True)
                    w.event_simulate(type="Z", value="RELEASE", ctrl=True)
                except Exception as e:
                    print("screenshots: no event simulation:", e)
            print("screenshots: a second Optimise while one runs:", state["second"])
        elif s < 10:
            pass  # the modal optimisation runs; its preview updates the image editor
        elif s == 10:
            region = [r for r in big.regions if r.type == "WINDOW"][0]
            with bpy.context.temp_override(window=w, area=big, region=region, screen=scr):
                bpy.ops.image.view_all(fit_view=True)
        elif s == 11:
            path = os.path.join(folder, "blender_optimise.png")
            with bpy.context.temp_override(window=w, screen=scr):
                bpy.ops.screen.screenshot(filepath=path)  # the whole window: the progress bar too
            img = bpy.data.images.load(path)
            img.scale(int(img.size[0] * 0.5), int(img.size[1] * 0.5))
            img.save()
            bpy.data.images.remove(img)
            with bpy.context.temp_override(window=w, area=big, screen=scr):
                try:
                    w.event_simulate(type="ESC", value="PRESS")
                    w.event_simulate(type="ESC", value="RELEASE")
                except Exception as e:  # without --enable-event-simulate
                    print("screenshots: no event simulation:", e)
        elif s == 12:
            # Esc made an undo step: Ctrl-Z returns the pattern of the saved file.
            from chiaro_blender.bridge import chiaro
            st = sun.data.chiaro
            state["esc"] = chiaro.Pattern.from_json(st.pattern.as_string()).iterations, st.max_iterations
            state["esc_text"] = st.pattern.as_string()
            with bpy.context.temp_override(window=w, area=big, screen=scr):
                state["undo"] = str(bpy.ops.ed.undo())
        elif s == 13:
            from chiaro_blender.bridge import chiaro
            done, most = state["esc"]
            print("screenshots: after Esc the pattern has %d iterations (of %d)" % (done, most))
            with open(os.path.join(folder, "modal_esc.txt"), "w") as f:
                f.write("%d %d\n" % (done, most))
            with open(os.path.join(folder, "second_run.txt"), "w") as f:
                f.write(state.get("second", "not tried") + "\n")
            with open(os.path.join(folder, "light_view.txt"), "w") as f:
                f.write(state.get("lv", "not tried") + "\n")
            st = bpy.data.objects["sun"].data.chiaro  # undo replaced the datablocks
            undone = chiaro.Pattern.from_json(st.pattern.as_string()).iterations
            changed = int(st.pattern.as_string() != state["esc_text"])
            print("screenshots: Ctrl-Z after Esc (%s): the pattern has %d iterations (changed: %d)"
                  % (state["undo"], undone, changed))
            with open(os.path.join(folder, "undo.txt"), "w") as f:
                f.write("%d %d %d\n" % (done, undone, changed))
            bpy.ops.wm.quit_blender()
            return None
        return 1.0

    def safe_tick():
        try:
            return tick()
        except Exception:
            import traceback
            traceback.print_exc()
            bpy.ops.wm.quit_blender()
            return None

    bpy.app.timers.register(safe_tick, first_interval=1.0)


if mode == "setup":
    setup(args[2])
else:
    shoot(os.path.abspath(args[2]))
