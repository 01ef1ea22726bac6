# Panels and menus. The gobo's four steps are sub-panels (each folds away) of "chiaro" in a
# Sun lamp's Object Data properties and of the "chiaro" tab in the 3D view's sidebar; the
# interpolative material is "chiaro interpolative" in a mesh's Object properties (and the
# sidebar tab). Every operator is also in a menu, so F3 (menu search) finds it: Object >
# chiaro in the 3D view, Image > chiaro in the Image Editor, Paint > chiaro in Vertex Paint,
# and File > Import / Export for .cbrt.
import bpy

from . import props
from .ops_gobo import active_sun, busy

GOBO_OPERATORS = ("chiaro.light_view", "chiaro.shot_view", "chiaro.optimise", "chiaro.soften_apply", "chiaro.breeze")
MATERIAL_OPERATORS = ("chiaro.setup_material", "chiaro.initialise_brightness", "chiaro.restore_brightness",
                      "chiaro.import_brightness", "chiaro.export_brightness")


def _text_field(layout, st, attr):
    """A text field with its label on its own line: a narrow sidebar cuts inline labels."""
    col = layout.column(align=True)
    col.label(text=st.bl_rna.properties[attr].name + ":")
    col.prop(st, attr, text="")


def _fields(layout, st, attrs, columns):
    grid = layout.grid_flow(columns=columns, even_columns=True, align=True)
    for a in attrs:
        p = st.bl_rna.properties[a]
        if p.type == "STRING":
            _text_field(layout, st, a)
        elif p.type == "ENUM":
            layout.prop(st, a)
        else:
            grid.prop(st, a)


def draw_light_view(layout, st, columns=2):
    row = layout.row(align=True) if columns > 1 else layout.column(align=True)
    row.prop(st, "resolution_x")
    row.prop(st, "resolution_y")
    layout.prop(st, "light_view_spp")
    row = layout.row(align=True)
    row.label(text="Frame:")
    row.prop(st, "frame_on", expand=True)
    layout.operator("chiaro.light_view", icon="RENDER_STILL")
    if st.frame_valid:
        layout.label(text="Frame %.3g x %.3g" % (st.frame_width, st.frame_height))
    layout.label(text="Guide:")
    layout.template_ID(st, "guide", new="image.new", open="image.open")
    row = layout.row(align=True)
    row.label(text="Fit to:")
    row.prop(st, "fit_to", expand=True)
    layout.operator("chiaro.shot_view", icon="CAMERA_DATA")
    if st.fit_to == "SHOT":
        layout.prop(st, "shot_spp")
        layout.label(text="Shot painting:")
        layout.template_ID(st, "shot", new="image.new", open="image.open")


def draw_pattern(layout, st, columns=2):
    _text_field(layout, st, "shapes")
    grid = layout.grid_flow(columns=columns, even_columns=True, align=True)
    for p in [k for k in props.PANEL_PATTERN_KEYS if k != "objective"] + ["threads"]:
        grid.prop(st, p)
    layout.row().prop(st, "objective", expand=True)
    layout.operator("chiaro.optimise", icon="PLAY")
    if st.pattern is not None:
        layout.label(text="Pattern: " + st.pattern.name, icon="TEXT")


def draw_soften(layout, st, columns=2):
    _text_field(layout, st, "layer_distances")
    _fields(layout, st, ["soften_" + k for k in props.SOFTEN_KEYS], columns)
    layout.prop(st, "per_layer")
    layout.operator("chiaro.soften_apply", icon="MESH_PLANE")
    if st.gobo is not None:
        layout.label(text="Gobo: " + st.gobo.name, icon="OBJECT_DATA")


def draw_breeze(layout, st, columns=2):
    layout.prop(st, "breeze_frames")
    _fields(layout, st, ["motion_" + k for k in props.MOTION_MAIN_KEYS], columns)
    layout.operator("chiaro.breeze", icon="RENDER_ANIMATION")


def draw_breeze_more(layout, st, columns=2):
    _fields(layout, st, ["motion_" + k for k in props.MOTION_MORE_KEYS], columns)


def draw_gobo(layout, sun_ob, columns=2):
    """All four steps in one layout (the screenshots script and other hosts of the panel)."""
    st = sun_ob.data.chiaro
    for label, draw in (("1. Light view", draw_light_view), ("2. Pattern", draw_pattern),
                        ("3. Soften and apply", draw_soften), ("4. Breeze", draw_breeze)):
        box = layout.box()
        box.label(text=label)
        draw(box, st, columns)


def draw_material(layout, ob):
    st = ob.chiaro
    col = layout.column()
    col.prop(st, "dim")
    col.prop(st, "mid")
    col.prop(st, "high")
    col.prop(st, "curve")
    if st.curve == "CUSTOM":
        _text_field(col, st, "curve_points")
    col.operator("chiaro.setup_material", icon="MATERIAL")
    col.operator("chiaro.initialise_brightness", icon="SHADING_RENDERED")
    row = col.row(align=True)
    row.operator("chiaro.restore_brightness", text="Restore Selected").where = "SELECTED"
    row.operator("chiaro.restore_brightness", text="Restore at Cursor").where = "CURSOR"
    _text_field(col, st, "cbrt_path")
    row = col.row(align=True)
    row.operator("chiaro.import_brightness", icon="IMPORT")
    row.operator("chiaro.export_brightness", icon="EXPORT")


class CHIARO_PT_sun(bpy.types.Panel):
    bl_label = "chiaro"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return active_sun(context) is not None

    def draw(self, context):
        why = busy(context.object)
        if why:
            self.layout.label(text=why[0].upper() + why[1:], icon="TIME")


class CHIARO_PT_object(bpy.types.Panel):
    bl_label = "chiaro interpolative"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "object"

    @classmethod
    def poll(cls, context):
        return context.object is not None and context.object.type == "MESH"

    def draw(self, context):
        draw_material(self.layout, context.object)


class CHIARO_PT_view3d(bpy.types.Panel):
    bl_label = "chiaro"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "chiaro"

    def draw(self, context):
        ob = context.object
        if active_sun(context) is not None:
            why = busy(ob)
            if why:
                self.layout.label(text=why[0].upper() + why[1:], icon="TIME")
        elif ob is not None and ob.type == "MESH":
            draw_material(self.layout, ob)
        else:
            self.layout.label(text="Select a Sun lamp (gobo) or a mesh (material)")


_STEPS = (("light_view", "1. Light View", "LIGHT_SUN", draw_light_view, None),
          ("pattern", "2. Pattern", "OUTLINER_OB_POINTCLOUD", draw_pattern, None),
          ("soften", "3. Soften and Apply", "MOD_SMOOTH", draw_soften, None),
          ("breeze", "4. Breeze", "FORCE_WIND", draw_breeze, None),
          ("breeze_more", "More motion", None, draw_breeze_more, "breeze"))


def _step_panels(parent, columns):
    """The steps as sub-panels of `parent` (Breeze's "More motion" folded)."""
    def drawer(draw):  # Blender wants draw(self, context): no defaults to bind the loop's values
        return lambda self, context: draw(self.layout, context.object.data.chiaro, columns)

    def header(icon):
        return lambda self, context: self.layout.label(icon=icon) if icon else None

    out = []
    for key, label, icon, draw, under in _STEPS:
        _draw, _draw_header = drawer(draw), header(icon)
        attrs = dict(bl_label=label, bl_space_type=parent.bl_space_type, bl_region_type=parent.bl_region_type,
                     bl_parent_id=parent.__name__ + ("_" + under if under else ""),
                     poll=classmethod(lambda cls, context: active_sun(context) is not None),
                     draw=_draw, draw_header=_draw_header)
        if under:
            attrs["bl_options"] = {"DEFAULT_CLOSED"}
        for a in ("bl_context", "bl_category"):
            if hasattr(parent, a):
                attrs[a] = getattr(parent, a)
        out.append(type("%s_%s" % (parent.__name__, key), (bpy.types.Panel,), attrs))
    return out


# Menus.

class CHIARO_MT_object(bpy.types.Menu):
    """3D View > Object > chiaro: the gobo (the active Sun) and the interpolative material."""
    bl_label = "chiaro"
    bl_idname = "CHIARO_MT_object"

    def draw(self, context):
        layout = self.layout
        for op in GOBO_OPERATORS:
            layout.operator(op)
        layout.separator()
        for op in MATERIAL_OPERATORS:
            layout.operator(op)


class CHIARO_MT_image(bpy.types.Menu):
    """Image Editor > Image > chiaro: the guide."""
    bl_label = "chiaro"
    bl_idname = "CHIARO_MT_image"

    def draw(self, context):
        layout = self.layout
        layout.operator("chiaro.use_as_guide")
        layout.operator("chiaro.light_view")
        layout.operator("chiaro.shot_view")
        layout.operator("chiaro.optimise")


class CHIARO_MT_paint_vertex(bpy.types.Menu):
    """Vertex Paint > Paint > chiaro: the brightness."""
    bl_label = "chiaro"
    bl_idname = "CHIARO_MT_paint_vertex"

    def draw(self, context):
        layout = self.layout
        layout.operator("chiaro.initialise_brightness")
        layout.operator("chiaro.restore_brightness", text="Restore Selected").where = "SELECTED"
        layout.operator("chiaro.restore_brightness", text="Restore at Cursor").where = "CURSOR"


def _object_menu(self, context):
    self.layout.separator()
    self.layout.menu(CHIARO_MT_object.bl_idname)


def _image_menu(self, context):
    self.layout.separator()
    self.layout.menu(CHIARO_MT_image.bl_idname)


def _vertex_paint_menu(self, context):
    self.layout.separator()
    self.layout.menu(CHIARO_MT_paint_vertex.bl_idname)


def _import_menu(self, context):
    self.layout.operator("chiaro.import_brightness", text="chiaro brightness (.cbrt)")


def _export_menu(self, context):
    self.layout.operator("chiaro.export_brightness", text="chiaro brightness (.cbrt)")


# (the menu Blender has, the function appended to it)
MENU_HOOKS = (("VIEW3D_MT_object", _object_menu), ("IMAGE_MT_image", _image_menu),
              ("VIEW3D_MT_paint_vertex", _vertex_paint_menu), ("TOPBAR_MT_file_import", _import_menu),
              ("TOPBAR_MT_file_export", _export_menu))

classes = ((CHIARO_PT_sun, CHIARO_PT_object, CHIARO_PT_view3d) + tuple(_step_panels(CHIARO_PT_sun, 2))
           + tuple(_step_panels(CHIARO_PT_view3d, 1)) + (CHIARO_MT_object, CHIARO_MT_image, CHIARO_MT_paint_vertex))


def register_menus():
    for menu, fn in MENU_HOOKS:
        getattr(bpy.types, menu).append(fn)


def unregister_menus():
    for menu, fn in reversed(MENU_HOOKS):
        getattr(bpy.types, menu).remove(fn)
