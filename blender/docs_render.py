"""Cycles renders of the screenshots' scene for the docs (tools/docs_images.py, part blender):

    blender -b OUT.blend -P blender/docs_render.py -- BUILD FOLDER

OUT.blend is what `blender/screenshots.py -- setup` saved (a ground, a ball with the
interpolative material, a Sun with a pattern softened and applied). Writes
FOLDER/cycles_render.png (Cycles through the soft mask's plane) and FOLDER/cycles_breeze.png
(frame 24 of a 24-frame Breeze on the same plane); fixed seed and sample count."""
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
build, folder = os.path.abspath(args[0]), os.path.abspath(args[1])
import addon_utils  # noqa: E402
if not addon_utils.check("chiaro_blender")[1]:
    bpy.ops.preferences.addon_install(filepath=os.path.join(build, "chiaro_blender.zip"), overwrite=True)
    bpy.ops.preferences.addon_enable(module="chiaro_blender")

sc = bpy.context.scene
sc.render.engine = "CYCLES"
sc.cycles.device = "CPU"
sc.cycles.samples = 16
sc.cycles.seed = 1
sc.cycles.use_denoising = False
sc.render.resolution_x, sc.render.resolution_y, sc.render.resolution_percentage = 480, 270, 100
sc.render.image_settings.file_format = "PNG"
sc.render.threads_mode = "FIXED"
sc.render.threads = 2


def render(name):
    sc.render.filepath = os.path.join(folder, name)
    bpy.ops.render.render(write_still=True)
    print("docs_render: wrote", sc.render.filepath)


render("cycles_render.png")
sun = bpy.data.objects["sun"]
for o in sc.objects:
    o.select_set(o is sun)
bpy.context.view_layer.objects.active = sun
sun.data.chiaro.breeze_frames = 24
bpy.ops.chiaro.breeze()
sc.frame_set(24)
render("cycles_breeze.png")
