"""Shared by the headless Blender tests (tests/blender/run.sh runs each test_*.py as
`blender -b --factory-startup --python-exit-code 1 -P test_x.py -- BUILD OUTDIR`)."""
import math
import os
import sys

import bpy
import numpy as np
from mathutils import Vector

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
BUILD = os.path.abspath(ARGS[0] if ARGS else "build")
OUT = os.path.abspath(ARGS[1] if len(ARGS) > 1 else "/tmp/chiaro_blender_tests")
ZIP = os.path.join(BUILD, "chiaro_blender.zip")
os.makedirs(OUT, exist_ok=True)
FIGURES = []


def install_addon():
    """Installs the add-on from the zip as Preferences > Add-ons > Install does, and enables it."""
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="chiaro_blender")
    import chiaro_blender  # noqa: F401
    return chiaro_blender


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    install_addon()
    sc = bpy.context.scene
    w = bpy.data.worlds.new("w")
    w.use_nodes = True
    w.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    sc.world = w
    return sc


def cycles(sc, size=(96, 96), samples=4):
    """Cycles on the CPU, direct light only, few samples, a near box filter, linear EXR out."""
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.samples = samples
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.use_denoising = False
    sc.cycles.max_bounces = 0
    sc.cycles.diffuse_bounces = sc.cycles.glossy_bounces = sc.cycles.transmission_bounces = 0
    sc.cycles.volume_bounces = 0
    sc.cycles.filter_width = 0.01
    sc.cycles.seed = 1
    sc.render.resolution_x, sc.render.resolution_y = size
    sc.render.resolution_percentage = 100
    sc.render.threads_mode = "FIXED"
    sc.render.threads = 2
    sc.view_settings.view_transform = "Standard"
    sc.render.image_settings.file_format = "OPEN_EXR"
    sc.render.image_settings.color_depth = "32"
    sc.render.image_settings.color_mode = "RGBA"
    sc.render.film_transparent = False


def render_cycles(sc, name):
    path = os.path.join(OUT, name + ".exr")
    sc.render.filepath = path
    bpy.ops.render.render(write_still=True)
    import chiaro_blender.bridge as b
    return b.chiaro.read_image(path)


def add_sun(direction_b, energy=3.0, angle_deg=0.0, name="sun"):
    sun = bpy.data.lights.new(name, "SUN")
    sun.energy = energy
    sun.angle = math.radians(angle_deg)
    ob = bpy.data.objects.new(name, sun)
    bpy.context.scene.collection.objects.link(ob)
    ob.rotation_euler = Vector(direction_b).normalized().to_track_quat("Z", "Y").to_euler()
    return ob


def add_top_camera(sc, width, height=6.0, name="cam"):
    cam = bpy.data.cameras.new(name)
    cam.type = "ORTHO"
    cam.ortho_scale = width
    ob = bpy.data.objects.new(name, cam)
    sc.collection.objects.link(ob)
    ob.location = (0, 0, height)
    ob.rotation_euler = (0, 0, 0)  # looks down -z
    sc.camera = ob
    return ob


def activate(ob, select=()):
    for o in bpy.context.scene.objects:
        o.select_set(False)
    for o in select:
        o.select_set(True)
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob


def figure(name, value):
    FIGURES.append((name, value))
    print("FIGURE %s = %s" % (name, value))
    with open(os.path.join(OUT, "figures.txt"), "a") as f:
        f.write("%s %s\n" % (name, value))
