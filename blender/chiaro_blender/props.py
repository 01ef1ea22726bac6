# The add-on's settings, stored in the .blend: per Sun lamp (Light.chiaro) the frame, the
# guide and the pattern's parameters ([pattern], [soften], [motion] keys of
# docs/parameters.md with the CLI's defaults); per object (Object.chiaro) the interpolative
# material's colours and curve.
import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty,
                       PointerProperty, StringProperty)


class ChiaroSunSettings(bpy.types.PropertyGroup):
    # The frame (the mask plane), set by Light view; Blender world coordinates.
    frame_valid: BoolProperty(name="Framed", default=False)
    frame_centre: FloatVectorProperty(name="Frame centre", size=3, subtype="TRANSLATION")
    frame_width: FloatProperty(name="Frame width", default=8.0, min=1e-6, unit="LENGTH")
    frame_height: FloatProperty(name="Frame height", default=8.0, min=1e-6, unit="LENGTH")
    resolution_x: IntProperty(name="Width", description="Light view and pattern width, pixels",
                              default=256, min=8, max=8192)
    resolution_y: IntProperty(name="Height", description="Light view and pattern height, pixels",
                              default=256, min=8, max=8192)
    light_view_spp: IntProperty(name="Light view samples", default=1, min=1, max=64)
    light_view: PointerProperty(name="Light view", type=bpy.types.Image)
    guide: PointerProperty(name="Guide", type=bpy.types.Image,
                           description="The sketch the pattern follows (its HSV value: white = light)")
    # [pattern]
    shapes: StringProperty(name="Shapes", default="builtin:leaf",
                           description="Elemental shapes: 'builtin:leaf' or mesh paths, separated by ';'")
    seed: IntProperty(name="Seed", default=1, min=0)
    max_iterations: IntProperty(name="Iterations", default=300, min=1, max=1000000000)
    time_limit: FloatProperty(name="Time limit", description="Seconds; 0 = off", default=0.0, min=0.0)
    candidates: IntProperty(name="Candidates", default=12, min=1, max=1024)
    cell: IntProperty(name="Cell", default=8, min=2, max=512)
    shape_size: FloatProperty(name="Shape size", default=0.04, min=1e-4, max=1.0)
    scale_min: FloatProperty(name="Scale min", default=0.5, min=0.001, max=100)
    scale_max: FloatProperty(name="Scale max", default=2.0, min=0.001, max=100)
    tilt_max: FloatProperty(name="Tilt max", default=30.0, min=0.0, max=90.0)
    objective: EnumProperty(name="Objective", items=[("sharp", "Sharp", "The guide against the sharp pattern"),
                                                     ("soft", "Soft", "The guide against the soft mask")],
                            default="sharp")
    threads: IntProperty(name="Threads", description="0 = all cores", default=0, min=0, max=256)
    pattern: PointerProperty(name="Pattern", type=bpy.types.Text,
                             description="The optimised pattern (PATTERN.json) in a text block")
    preview: PointerProperty(name="Preview", type=bpy.types.Image)
    # Soften and apply
    mask: PointerProperty(name="Mask", type=bpy.types.Image)
    gobo: PointerProperty(name="Gobo plane", type=bpy.types.Object)
    per_layer: BoolProperty(name="One plane per layer", default=False,
                            description="A plane per soft layer at its distance with the sharp layer; "
                                        "Cycles' sun angle blurs it")
    layer_distances: StringProperty(name="Layer distances", default="6 16",
                                    description="[[soften.layer]] distances (world units to the receiver), equal shares")
    # Breeze
    breeze_frames: IntProperty(name="Frames", default=48, min=1, max=100000)


def _tones_changed(self, context):
    """Keeps the object's chiaro material's group inputs in step with the colours."""
    ob = self.id_data
    mat = bpy.data.materials.get("chiaro: " + ob.name) if isinstance(ob, bpy.types.Object) else None
    if mat is None or not mat.use_nodes:
        return
    for n in mat.node_tree.nodes:
        if n.type == "GROUP" and n.node_tree is not None and n.node_tree.name.startswith("chiaro interpolative"):
            n.inputs["Dim"].default_value = (*self.dim, 1)
            n.inputs["Moderate"].default_value = (*self.mid, 1)
            n.inputs["Highlight"].default_value = (*self.high, 1)


class ChiaroObjectSettings(bpy.types.PropertyGroup):
    interpolative: BoolProperty(name="Interpolative", default=False,
                                description="chiaro's interpolative material (brightness painting)")
    dim: FloatVectorProperty(update=_tones_changed, name="Dim", subtype="COLOR_GAMMA", size=3, min=0, max=1,
                             default=(0.169, 0.180, 0.380))
    mid: FloatVectorProperty(update=_tones_changed, name="Moderate", subtype="COLOR_GAMMA", size=3, min=0, max=1,
                             default=(0.780, 0.451, 0.314))
    high: FloatVectorProperty(update=_tones_changed, name="Highlight", subtype="COLOR_GAMMA", size=3, min=0, max=1,
                              default=(1.0, 0.929, 0.678))
    curve: EnumProperty(name="Curve", items=[("LINEAR", "Linear", ""), ("SMOOTH", "Smooth", ""), ("CEL", "Cel", ""),
                                            ("CUSTOM", "Custom", "Control points")], default="SMOOTH")
    curve_points: StringProperty(name="Points", default="0,0 0.5,0.5 1,1",
                                 description="x,y pairs separated by spaces")
    cbrt_path: StringProperty(name=".cbrt", subtype="FILE_PATH", default="//brightness.cbrt")


classes = (ChiaroSunSettings, ChiaroObjectSettings)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Light.chiaro = PointerProperty(type=ChiaroSunSettings)
    bpy.types.Object.chiaro = PointerProperty(type=ChiaroObjectSettings)


def unregister():
    del bpy.types.Object.chiaro
    del bpy.types.Light.chiaro
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
