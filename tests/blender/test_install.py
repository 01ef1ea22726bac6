"""The add-on installs from the zip (Preferences > Add-ons > Install), registers every operator
and panel, uses the module and image module inside the zip, and unregisters cleanly."""
import os
import sys
import zipfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import *  # noqa: E402,F403

names = zipfile.ZipFile(ZIP).namelist()
assert ("chiaro_blender/__init__.py" in names and "chiaro_blender/chiaro/libchiaro_imageio.so" in names
        and any(n.startswith("chiaro_blender/chiaro/_chiaro") and n.endswith(".so") for n in names)), \
    "the zip holds the add-on, the extension and the image module"
bpy.ops.wm.read_factory_settings(use_empty=True)
mod = install_addon()
import addon_utils  # noqa: E402
assert addon_utils.check("chiaro_blender") == (True, True), "the add-on is enabled and loaded"
assert tuple(mod.bl_info["blender"]) == (3, 4, 0), "bl_info names Blender 3.4"
installed = os.path.dirname(mod.__file__)
assert installed.startswith(os.environ.get("BLENDER_USER_SCRIPTS", "/nonexistent")), "installed into the user scripts folder"
from chiaro_blender.bridge import chiaro  # noqa: E402
assert os.path.dirname(chiaro.__file__) == os.path.join(installed, "chiaro"), "the add-on imports its own chiaro module"
assert chiaro.image_module_path() == os.path.join(installed, "chiaro", "libchiaro_imageio.so"), "the image module is loaded from the add-on: " + chiaro.image_module_path()
ops = ["light_view", "shot_view", "optimise", "soften_apply", "breeze", "setup_material", "initialise_brightness",
       "restore_brightness", "export_brightness", "import_brightness"]
for op in ops:
    assert hasattr(bpy.types, "CHIARO_OT_" + op) and getattr(bpy.ops.chiaro, op).get_rna_type() is not None, "bpy.ops.chiaro.%s is registered" % op
for p in ("CHIARO_PT_sun", "CHIARO_PT_object", "CHIARO_PT_view3d"):
    assert hasattr(bpy.types, p), "panel %s is registered" % p
assert hasattr(bpy.types.Light, "chiaro") and hasattr(bpy.types.Object, "chiaro"), "settings on lights and objects"
# Settings are saved in the .blend.
sun = bpy.data.lights.new("s", "SUN")
sun.chiaro.max_iterations = 1234
sun.chiaro.layer_distances = "3 9"
ob = bpy.data.objects.new("s", sun)
bpy.context.scene.collection.objects.link(ob)
path = os.path.join(OUT, "settings.blend")
bpy.ops.wm.save_as_mainfile(filepath=path)
bpy.ops.wm.open_mainfile(filepath=path)
assert bpy.data.lights["s"].chiaro.max_iterations == 1234 and bpy.data.lights["s"].chiaro.layer_distances == "3 9", "the sun's settings survive save and load"
# A .blend saved before cell_size holds the former [pattern] cell (pixels) as an ID property:
# loading it converts it to cell_size = cell / resolution_x (the cells it meant).
st = bpy.data.lights["s"].chiaro
st.resolution_x = 128
st["cell"] = 16
bpy.ops.wm.save_as_mainfile(filepath=path)
bpy.ops.wm.open_mainfile(filepath=path)
st = bpy.data.lights["s"].chiaro
assert st.get("cell") is None and abs(st.cell_size - 0.125) < 1e-7, \
    "the saved cell = 16 px at 128 px is read as cell_size 0.125 (%r, %r)" % (st.get("cell"), st.cell_size)
bpy.ops.preferences.addon_disable(module="chiaro_blender")
assert not hasattr(bpy.types, "CHIARO_OT_optimise") and not hasattr(bpy.types, "CHIARO_PT_sun"), "disabled: unregistered"
assert not hasattr(bpy.types.Light, "chiaro"), "disabled: the settings are unregistered"
