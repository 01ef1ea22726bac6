# The add-on's settings, stored in the .blend: per Sun lamp (Light.chiaro) the frame, the
# guide and the pattern's, soften's and the breeze's parameters; per object (Object.chiaro)
# the interpolative material's colours and curve. The [pattern], [soften] and [motion] keys
# of the panel are made from the library's parameter registry (chiaro.parameters: names,
# ranges, units, docs and defaults), except for this host's own defaults, all listed in
# HOST_OVERRIDES, and the keys the host takes from the scene (HOST_KEYS).
import math

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty,
                       PointerProperty, StringProperty)

from .bridge import chiaro

# The [pattern] keys the panel shows, in its order.
PANEL_PATTERN_KEYS = ("seed", "max_iterations", "time_limit", "candidates", "cell_size", "shape_size", "scale_min",
                      "scale_max", "tilt_max", "objective")

# Keys the add-on sets from the scene, never from a field: soften's plane width is the frame's,
# its sun diameter the lamp's angle; [[soften.layer]] is the Layer distances text.
HOST_KEYS = {"soften": ("plane_width", "sun_diameter")}

# Where this host departs from the library (the CLI's defaults): a panel label, a default or
# a limit, per section. Nothing else about a key is written here.
HOST_OVERRIDES = {
    "pattern": {
        # 0 (no limit) would leave Blender optimising until Esc; 300 iterations take seconds.
        "max_iterations": {"label": "Iterations", "default": 300, "min": 1},
    },
    "soften": {
        "filter": {"subtype": "FILE_PATH"},
    },
    "motion": {
        "frames": {"label": "Excitation frames"},
        "length": {"label": "Shot length"},
    },
}

# The [soften] and [motion] keys shown as fields (the scalar keys but HOST_KEYS), as
# Light.chiaro.soften_KEY and Light.chiaro.motion_KEY; the breeze's first few keys are the
# ones a lighter tunes first, the rest go in a closed "More" panel.
MOTION_MAIN_KEYS = ("wind_direction", "fps", "group_along", "group_across", "instance_rotate", "instance_tilt")

_INT32_MAX = 2**31 - 1


def _registry_property(p):
    """A Blender property for the registry's chiaro.Parameter `p` (with HOST_OVERRIDES)."""
    over = HOST_OVERRIDES.get(p.section, {}).get(p.name, {})
    label = over.get("label", p.name.replace("_", " ").capitalize())
    doc = p.doc[0].upper() + p.doc[1:] if p.doc else ""
    description = doc + (" (%s)" % p.unit if p.unit else "") + ". [%s] %s" % (p.section, p.name) + \
        (", %s" % p.range if p.range else "")
    default = over.get("default", p.default)
    if p.type in ("int", "seed"):
        lo = over.get("min", 0 if p.min is None else int(p.min))
        hi = over.get("max", _INT32_MAX if p.max is None else int(min(p.max, _INT32_MAX)))
        return IntProperty(name=label, description=description, default=default, min=lo, max=hi)
    if p.type == "float":
        # Enough digits to show the default (0.0015, not 0.00).
        kw = {"precision": max(2, min(6, math.ceil(-math.log10(abs(default))) + 1))} if 0 < abs(default) < 0.1 else {}
        if p.min is not None:
            kw["min"] = over.get("min", p.min)
        if p.max is not None:
            kw["max"] = over.get("max", p.max)
        return FloatProperty(name=label, description=description, default=default, **kw)
    if p.type == "bool":
        return BoolProperty(name=label, description=description, default=default)
    if p.type == "choice":
        return EnumProperty(name=label, description=description, default=default,
                            items=[(c, c.capitalize(), "") for c in p.choices])
    if p.type == "text":
        return StringProperty(name=label, description=description, default=default,
                              subtype=over.get("subtype", "NONE"))
    raise TypeError("no Blender property for [%s] %s of type %s" % (p.section, p.name, p.type))


PATTERN_PARAMETERS = {p.name: p for p in chiaro.parameters("pattern")}
SOFTEN_PARAMETERS = {p.name: p for p in chiaro.parameters("soften")}
MOTION_PARAMETERS = {p.name: p for p in chiaro.parameters("motion")}
_SCALAR = ("int", "seed", "float", "bool", "choice", "text")
SOFTEN_KEYS = tuple(k for k, p in SOFTEN_PARAMETERS.items() if p.type in _SCALAR and k not in HOST_KEYS["soften"])
MOTION_KEYS = tuple(k for k, p in MOTION_PARAMETERS.items() if p.type in _SCALAR)
MOTION_MORE_KEYS = tuple(k for k in MOTION_KEYS if k not in MOTION_MAIN_KEYS)
# The light view's and the pattern's size: up to this, refused (with what was asked) above it.
SIZE_MAX = int(PATTERN_PARAMETERS["width"].max)


class ChiaroSunSettings(bpy.types.PropertyGroup):
    # The frame (the mask plane), set by Light view; Blender world coordinates.
    frame_valid: BoolProperty(name="Framed", default=False)
    frame_centre: FloatVectorProperty(name="Frame centre", size=3, subtype="TRANSLATION")
    frame_width: FloatProperty(name="Frame width", default=8.0, min=1e-6, unit="LENGTH")
    frame_height: FloatProperty(name="Frame height", default=8.0, min=1e-6, unit="LENGTH")
    # The slider stops at chiaro's maximum; a larger typed value is kept and refused by the
    # operators with what was asked (a property's max would clamp it without a word).
    resolution_x: IntProperty(name="Width", description="Light view and pattern width, pixels (at most %d)" % SIZE_MAX,
                              default=256, min=8, soft_max=SIZE_MAX, max=_INT32_MAX)
    resolution_y: IntProperty(name="Height", description="Light view and pattern height, pixels (at most %d)" % SIZE_MAX,
                              default=256, min=8, soft_max=SIZE_MAX, max=_INT32_MAX)
    frame_on: EnumProperty(name="Frame", default="SELECTED",
                           description="What Light View frames (the mask plane covers it)",
                           items=[("ALL", "All", "Every render-visible mesh"),
                                  ("SELECTED", "Selected", "The selected meshes (select them, then the Sun)"),
                                  ("CAMERA", "Camera", "What the active camera sees in the sun (the shot's framing)")])
    light_view_spp: IntProperty(name="Light view samples", default=1, min=1, max=64)
    light_view: PointerProperty(name="Light view", type=bpy.types.Image)
    guide: PointerProperty(name="Guide", type=bpy.types.Image,
                           description="The sketch the pattern follows (its HSV value: white = light)")
    # The shot (docs/shot.md): what Optimise fits, the painting over the camera's view.
    fit_to: EnumProperty(name="Fit to", default="LIGHT_VIEW",
                         description="What Optimise fits the pattern to",
                         items=[("LIGHT_VIEW", "Light View", "The guide, painted in the sun's view"),
                                ("SHOT", "Shot", "The painting over the active camera's view (Shot View), pulled back "
                                                 "onto the mask plane: a guide and a weight per mask pixel")])
    shot: PointerProperty(name="Shot painting", type=bpy.types.Image,
                          description="The painting over the camera's view that Fit to Shot follows (its HSV value: "
                                      "white = sun, black = shade, 0.5 = half the sun), of the camera's aspect")
    shot_spp: IntProperty(name="Shot samples", default=4, min=1, max=64,
                          description="Samples per pixel of Shot View's render and of the shot's pull-back")
    # [pattern]
    shapes: StringProperty(name="Shapes", default="builtin:leaf",
                           description="Elemental shapes: 'builtin:leaf' or mesh paths, separated by ';'")
    # ... and PANEL_PATTERN_KEYS, added from the registry below.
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
                                    description="[[soften.layer]] distances (world units to the receiver, "
                                                "numbers separated by spaces), equal shares")
    # ... and soften_KEY for SOFTEN_KEYS, added from the registry below.
    # Breeze
    breeze_frames: IntProperty(name="Frames", default=48, min=1, max=_INT32_MAX,
                               description="Frames 1..N of the shot rendered as the gobo's image sequence "
                                           "(at most the shot's length)")
    # ... and motion_KEY for MOTION_KEYS.


for _key in PANEL_PATTERN_KEYS:
    ChiaroSunSettings.__annotations__[_key] = _registry_property(PATTERN_PARAMETERS[_key])
for _key in SOFTEN_KEYS:
    ChiaroSunSettings.__annotations__["soften_" + _key] = _registry_property(SOFTEN_PARAMETERS[_key])
for _key in MOTION_KEYS:
    ChiaroSunSettings.__annotations__["motion_" + _key] = _registry_property(MOTION_PARAMETERS[_key])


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


def migrate_cell(settings):
    """A .blend saved before [pattern] cell_size holds the former `cell` (pixels) as an ID
    property: it becomes cell_size = cell / resolution_x (the cells it meant), as the
    library converts the key. Returns whether it converted."""
    cell = settings.get("cell")
    if cell is None:
        return False
    settings.cell_size = min(1.0, float(cell) / max(1, settings.resolution_x))
    del settings["cell"]
    return True


@bpy.app.handlers.persistent
def _migrate_on_load(_dummy=None):
    for light in bpy.data.lights:
        if migrate_cell(light.chiaro):
            print("chiaro: %s: the saved pattern cell (pixels) was converted to cell_size = %g"
                  % (light.name, light.chiaro.cell_size))


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Light.chiaro = PointerProperty(type=ChiaroSunSettings)
    bpy.types.Object.chiaro = PointerProperty(type=ChiaroObjectSettings)
    if _migrate_on_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(_migrate_on_load)


def unregister():
    if _migrate_on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(_migrate_on_load)
    del bpy.types.Object.chiaro
    del bpy.types.Light.chiaro
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
