# chiaro for Blender: gobos from a sketch and the interpolative material, a thin layer over
# the chiaro Python module (docs/blender.md). `make blender-addon` zips this folder with the
# built module (chiaro/_chiaro*.so and the image module libchiaro_imageio.so beside it).
bl_info = {
    "name": "chiaro",
    "author": "chiaro",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Sun lamp > chiaro; Properties > Object > chiaro interpolative; 3D View > Sidebar > chiaro; "
                "3D View > Object > chiaro; Image Editor > Image > chiaro; File > Import/Export > .cbrt",
    "description": "Dappled light: a gobo optimised from a sketch, soft shadows, a breeze; the interpolative material",
    "category": "Lighting",
}

if "bpy" in locals():  # F8 / script reload
    import importlib
    for _m in ("bridge", "props", "ops_gobo", "material", "ui"):
        if _m in locals():
            importlib.reload(locals()[_m])

import bpy  # noqa: E402

from . import bridge, material, ops_gobo, props, ui  # noqa: E402

_classes = ops_gobo.classes + material.classes + ui.classes


def register():
    props.register()
    for c in _classes:
        bpy.utils.register_class(c)
    ui.register_menus()


def unregister():
    ui.unregister_menus()
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
    props.unregister()
