# Panels: "chiaro" in a Sun lamp's Object Data properties (the gobo), "chiaro" in a mesh's
# Object properties (the interpolative material), and a "chiaro" tab in the 3D view's sidebar.
import bpy

from . import props
from .ops_gobo import active_sun


def draw_gobo(layout, sun_ob, columns=2):
    st = sun_ob.data.chiaro
    col = layout.column()
    box = col.box()
    box.label(text="1. Light view", icon="LIGHT_SUN")
    row = box.row(align=True) if columns > 1 else box.column(align=True)
    row.prop(st, "resolution_x")
    row.prop(st, "resolution_y")
    box.prop(st, "light_view_spp")
    box.operator("chiaro.light_view", icon="RENDER_STILL")
    if st.frame_valid:
        box.label(text="Frame %.3g x %.3g" % (st.frame_width, st.frame_height))
    box.template_ID(st, "guide", new="image.new", open="image.open")
    box = col.box()
    box.label(text="2. Pattern", icon="OUTLINER_OB_POINTCLOUD")
    box.prop(st, "shapes")
    grid = box.grid_flow(columns=columns, align=True)
    for p in [k for k in props.PANEL_PATTERN_KEYS if k != "objective"] + ["threads"]:
        grid.prop(st, p)
    box.row().prop(st, "objective", expand=True)
    box.operator("chiaro.optimise", icon="PLAY")
    if st.pattern is not None:
        box.label(text="Pattern: " + st.pattern.name, icon="TEXT")
    box = col.box()
    box.label(text="3. Soften and apply", icon="MOD_SMOOTH")
    box.prop(st, "layer_distances")
    box.prop(st, "per_layer")
    box.operator("chiaro.soften_apply", icon="MESH_PLANE")
    if st.gobo is not None:
        box.label(text="Gobo: " + st.gobo.name, icon="OBJECT_DATA")
    box = col.box()
    box.label(text="4. Breeze", icon="FORCE_WIND")
    box.prop(st, "breeze_frames")
    box.operator("chiaro.breeze", icon="RENDER_ANIMATION")


def draw_material(layout, ob):
    st = ob.chiaro
    col = layout.column()
    col.prop(st, "dim")
    col.prop(st, "mid")
    col.prop(st, "high")
    col.prop(st, "curve")
    if st.curve == "CUSTOM":
        col.prop(st, "curve_points")
    col.operator("chiaro.setup_material", icon="MATERIAL")
    col.operator("chiaro.initialise_brightness", icon="SHADING_RENDERED")
    row = col.row(align=True)
    row.operator("chiaro.restore_brightness", text="Restore Selected").where = "SELECTED"
    row.operator("chiaro.restore_brightness", text="Restore at Cursor").where = "CURSOR"
    col.prop(st, "cbrt_path")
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
        draw_gobo(self.layout, context.object)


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
            draw_gobo(self.layout, ob, columns=1)
        elif ob is not None and ob.type == "MESH":
            draw_material(self.layout, ob)
        else:
            self.layout.label(text="Select a Sun lamp (gobo) or a mesh (material)")


classes = (CHIARO_PT_sun, CHIARO_PT_object, CHIARO_PT_view3d)
