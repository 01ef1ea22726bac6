# Blender -> chiaro: the scene from Blender's arrays (no file round trip), the sun's frame,
# images both ways. Everything here runs on Blender's main thread.
#
# Axes: Blender is z up, chiaro y up. A Blender world point (x, y, z) is chiaro's (x, z, -y)
# (B2C below); an object reaches chiaro as its object-space mesh plus B2C @ matrix_world,
# so a .cbrt made here binds to the object's own mesh (see mesh_arrays) wherever it is placed.
import math
import os

import bpy
import numpy as np
from mathutils import Matrix, Vector

try:  # the copy of the module that `make blender-addon` puts into the add-on
    from . import chiaro  # type: ignore
except ImportError:  # a development checkout: PYTHONPATH=build/python
    import chiaro  # type: ignore

B2C = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]], dtype=np.float64)
C2B = B2C.T.copy()  # a rotation: its inverse is its transpose

GOBO_TAG = "chiaro_gobo"      # custom property of the planes the add-on made (never sent to chiaro)
BRIGHTNESS_ATTRIBUTE = "chiaro_s"


def to_chiaro(v):
    return (float(v[0]), float(v[2]), -float(v[1]))


def to_blender(v):
    return Vector((float(v[0]), -float(v[2]), float(v[1])))


def mesh_arrays(ob, depsgraph):
    """The evaluated mesh of `ob` in object space as chiaro takes it, with Blender's split
    normals (flat or smooth shading reaches chiaro as Blender renders it):

    - when every vertex has one normal at all its corners, within 1e-6 (smooth shading, or
      flat faces that are coplanar), the mesh's own vertices (those of no triangle included) and its
      loop triangles;
    - otherwise one vertex per corner of each loop triangle and triangles 0..3T-1 (chiaro
      welds equal positions again for the brightness samples).

    Returns (vertices, triangles (T, 3), normals, handed: the Blender vertex of each vertex
    handed over, used: whether a triangle uses it, Blender's vertex positions (V, 3))."""
    ev = ob.evaluated_get(depsgraph)
    me = ev.to_mesh()
    try:
        me.calc_loop_triangles()
        if hasattr(me, "calc_normals_split"):
            me.calc_normals_split()
        nt = len(me.loop_triangles)
        loops = np.empty(nt * 3, np.int32)
        me.loop_triangles.foreach_get("loops", loops)
        corner_vertex = np.empty(nt * 3, np.int32)
        me.loop_triangles.foreach_get("vertices", corner_vertex)
        co = np.empty(len(me.vertices) * 3, np.float32)
        me.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3)
        ln = np.empty(len(me.loops) * 3, np.float32)
        me.loops.foreach_get("normal", ln)
        ln = ln.reshape(-1, 3)
    finally:
        ev.to_mesh_clear()
    normals = ln[loops]
    # One normal per vertex? Compare every corner's with the vertex's first corner's.
    first = np.full(co.shape[0], corner_vertex.size, np.int64)
    present, at = np.unique(corner_vertex, return_index=True)  # first occurrences (ufunc.at is slow)
    first[present] = at
    # (within 1e-6: Blender's normals of coplanar faces differ in the last bit, 0.99999994 or 1)
    if corner_vertex.size and float(np.abs(normals - normals[first[corner_vertex]]).max()) <= 1e-6:
        vn = np.zeros_like(co)
        vn[:, 2] = 1.0  # vertices of no triangle: any unit normal
        used = first < corner_vertex.size
        vn[used] = normals[first[used]]
        return co, corner_vertex.reshape(-1, 3).astype(np.uint32), vn, np.arange(co.shape[0]), used, co
    vertices = co[corner_vertex]
    triangles = np.arange(nt * 3, dtype=np.uint32).reshape(-1, 3)
    return vertices, triangles, normals, corner_vertex, np.ones(corner_vertex.size, bool), co


def vertex_samples(handed, used, co):
    """chiaro's brightness sample of each Blender vertex for a mesh handed over by mesh_arrays
    (handed: the Blender vertex of each vertex handed over; used: referenced by a triangle)
    with spacing so large that every face has resolution 1 (vertex samples only): chiaro
    welds the used vertices by exact position (-0 = +0) in the order of the vertex array.
    -1: a vertex of no triangle."""
    key = np.where(co == 0, np.float32(0), co)  # -0 welds with +0
    _, group = np.unique(np.ascontiguousarray(key).view(np.dtype((np.void, 12))).ravel(), return_inverse=True)
    group = group.ravel()
    ngroups = int(group.max()) + 1 if group.size else 0
    big = np.iinfo(np.int64).max
    first = np.full(ngroups, big, np.int64)
    k = np.flatnonzero(used)
    present, at = np.unique(group[handed[k]], return_index=True)  # each group's first used vertex
    first[present] = k[at]
    seen = first < big
    order = np.argsort(first[seen], kind="stable")
    sample_of_group = np.full(ngroups, -1, np.int64)
    sample_of_group[np.flatnonzero(seen)[order]] = np.arange(order.size)
    return sample_of_group[group]


def material_albedo(ob):
    """The object's first material's colour (Principled base colour or diffuse colour)."""
    mat = ob.active_material
    if mat is None:
        return (0.8, 0.8, 0.8)
    if mat.use_nodes and mat.node_tree:
        for n in mat.node_tree.nodes:
            if n.type in ("BSDF_PRINCIPLED", "BSDF_DIFFUSE"):
                c = n.inputs["Base Color" if n.type == "BSDF_PRINCIPLED" else "Color"].default_value
                return (min(max(c[0], 0.0), 1.0), min(max(c[1], 0.0), 1.0), min(max(c[2], 0.0), 1.0))
    c = mat.diffuse_color
    return (c[0], c[1], c[2])


def scene_meshes(context):
    """The mesh objects chiaro sees: visible in the render, not the add-on's gobo planes."""
    out = []
    for ob in context.scene.objects:
        if ob.type != "MESH" or ob.get(GOBO_TAG) or ob.hide_render:
            continue
        if not ob.visible_get():
            continue
        out.append(ob)
    return out


def sun_axes(sun_ob):
    """(direction towards the sun, up, right) in chiaro's axes: the lamp's +Z, +Y and +X."""
    m = sun_ob.matrix_world.to_3x3().normalized()
    d = m @ Vector((0, 0, 1))
    up = m @ Vector((0, 1, 0))
    return to_chiaro(d.normalized()), to_chiaro(up.normalized())


def plane_axes_blender(sun_ob):
    """The mask plane's right, up' and towards-sun unit vectors in Blender's axes (as
    chiaro builds them: forward = -direction, right = forward x up, up' = right x forward)."""
    m = sun_ob.matrix_world.to_3x3().normalized()
    d = (m @ Vector((0, 0, 1))).normalized()
    up = (m @ Vector((0, 1, 0))).normalized()
    fwd = -d
    right = fwd.cross(up).normalized()
    upp = right.cross(fwd).normalized()
    return right, upp, d


def frame_objects(context, sun_ob, objects, aspect, margin=1.05):
    """The mask frame on `objects` (world-space bounding boxes): (centre (Blender), width,
    height). The centre sits just above the objects towards the sun, so a plane there
    shadows all of them; width / height = aspect (the light view's pixels)."""
    right, upp, d = plane_axes_blender(sun_ob)
    pts = []
    for ob in objects:
        for c in ob.bound_box:
            pts.append(ob.matrix_world @ Vector(c))
    if not pts:
        raise RuntimeError("chiaro: no objects to frame (select the objects the gobo lights)")
    u = [p.dot(right) for p in pts]
    v = [p.dot(upp) for p in pts]
    w = [p.dot(d) for p in pts]
    du, dv, dw = max(u) - min(u), max(v) - min(v), max(w) - min(w)
    width = max(du, dv * aspect, 1e-6) * margin
    height = width / aspect
    lift = max(dw, du, dv) * 0.02 + 1e-4
    centre = right * (0.5 * (max(u) + min(u))) + upp * (0.5 * (max(v) + min(v))) + d * (max(w) + lift)
    return centre, width, height


def camera_settings(scene, cam_ob):
    """chiaro add_camera keywords for a Blender camera (position, direction, up, fov/width).
    An orthographic camera's lens shift is a move of the camera across its view (Blender's
    shift is in units of the view's fitted extent, ortho_scale, on both axes), so it is passed
    exactly; a perspective camera's shift is an off-axis frustum chiaro's camera does not
    have: it is left out here, and the shot's operators refuse it (camera_shift_refusal)."""
    cam = cam_ob.data
    m = cam_ob.matrix_world
    r = m.to_3x3().normalized()
    shifted = m.translation
    if cam.type == "ORTHO" and (cam.shift_x or cam.shift_y):
        shifted = m.translation + r @ Vector((cam.shift_x * cam.ortho_scale, cam.shift_y * cam.ortho_scale, 0.0))
    pos = to_chiaro(shifted)
    direction = to_chiaro(r @ Vector((0, 0, -1)))
    up = to_chiaro(r @ Vector((0, 1, 0)))
    rx = scene.render.resolution_x * scene.render.pixel_aspect_x
    ry = scene.render.resolution_y * scene.render.pixel_aspect_y
    fit = cam.sensor_fit
    if fit == "AUTO":
        fit = "HORIZONTAL" if rx >= ry else "VERTICAL"
    kw = dict(position=pos, direction=direction, up=up)
    if cam.type == "ORTHO":
        w = cam.ortho_scale if fit == "HORIZONTAL" else cam.ortho_scale * rx / ry
        kw.update(orthographic=True, width=w)
    else:
        if fit == "VERTICAL":
            size = cam.sensor_height if cam.sensor_fit == "VERTICAL" else cam.sensor_width
            fov = 2 * math.atan(size / 2 / cam.lens)
        else:
            h = 2 * math.atan(cam.sensor_width / 2 / cam.lens)
            fov = 2 * math.atan(math.tan(h / 2) * ry / rx)
        kw.update(fov=math.degrees(fov))
    return kw


def camera_shift_refusal(cam_ob):
    """Why a shot through `cam_ob` cannot be traced as Blender renders it, or None: a
    perspective camera with a lens shift (chiaro's perspective camera is centred)."""
    cam = cam_ob.data
    if cam.type not in ("ORTHO", "PERSP"):
        return "the camera '%s' is %s; chiaro's camera is perspective or orthographic" % (cam_ob.name, cam.type.title())
    if cam.type == "PERSP" and (cam.shift_x or cam.shift_y):
        return ("the camera '%s' has a lens shift (Shift X %.3g, Y %.3g), which chiaro's perspective camera does not "
                "have; set Shift to 0 (Camera properties > Lens), or use an orthographic camera, whose shift is "
                "passed exactly" % (cam_ob.name, cam.shift_x, cam.shift_y))
    return None


def shot_camera(context, what):
    """The active camera for a shot operator (`what`: its name in the message), refused
    without one or when chiaro cannot trace it as Blender does (camera_shift_refusal)."""
    cam_ob = context.scene.camera
    if cam_ob is None or cam_ob.type != "CAMERA":
        raise RuntimeError("chiaro: %s needs the scene's active camera; set one (Scene properties > Camera)" % what)
    why = camera_shift_refusal(cam_ob)
    if why:
        raise RuntimeError("chiaro: %s: %s" % (what, why))
    return cam_ob


def shot_size(scene):
    """The camera image's size in pixels: the render resolution at its percentage (as
    build_scene hands it to chiaro)."""
    pct = scene.render.resolution_percentage / 100.0
    return max(1, int(scene.render.resolution_x * pct)), max(1, int(scene.render.resolution_y * pct))


def world_ambient(scene):
    w = scene.world
    if w is None:
        return (0.0, 0.0, 0.0)
    if w.use_nodes and w.node_tree:
        for n in w.node_tree.nodes:
            if n.type == "BACKGROUND":
                c, s = n.inputs["Color"].default_value, n.inputs["Strength"].default_value
                return (c[0] * s, c[1] * s, c[2] * s)
    return tuple(w.color)


def interpolative_settings(ob):
    """add_object keywords of an object that has the interpolative material, or {}."""
    st = getattr(ob, "chiaro", None)
    if st is None or not st.interpolative:
        return {}
    return dict(material="interpolative", dim=tuple(st.dim), mid=tuple(st.mid), high=tuple(st.high),
                curve=curve_of(st), spacing=1.0e6)


def curve_of(st):
    if st.curve == "CUSTOM":
        pts = []
        for tok in st.curve_points.replace(";", " ").split():
            try:
                x, y = (float(v) for v in tok.split(","))
            except ValueError:
                x = y = float("nan")
            if not (math.isfinite(x) and math.isfinite(y)):
                raise RuntimeError("chiaro: Points: '%s' is not an x,y pair of numbers (pairs separated by spaces, "
                                   "e.g. '0,0 0.5,0.5 1,1')" % tok)
            pts.append((x, y))
        return pts
    return st.curve.lower()


class Handed:
    """What build_scene handed to chiaro: the scene, and per object its name and arrays."""

    def __init__(self):
        self.scene = chiaro.Scene()
        self.objects = {}  # chiaro name -> (Blender object, handed, used, co): see mesh_arrays


def build_scene(context, sun_ob=None, *, mask_path=None, objects=None, camera=True, frame=True):
    """A chiaro.Scene of the Blender scene's render-visible meshes (objects: only these),
    its sun (with the add-on's frame when it has one and `frame`), camera, world colour and
    render size."""
    scene = context.scene
    dg = context.evaluated_depsgraph_get()
    h = Handed()
    for ob in (objects if objects is not None else scene_meshes(context)):
        v, t, n, handed, used, co = mesh_arrays(ob, dg)
        if t.shape[0] == 0:
            continue
        mw = B2C @ np.array(ob.matrix_world, dtype=np.float64)
        kw = dict(normals=n, transform=mw, albedo=material_albedo(ob))
        kw.update(interpolative_settings(ob))
        h.scene.add_object(ob.name, v, t, **kw)
        h.objects[ob.name] = (ob, handed, used, co)
    if sun_ob is not None:
        sun = sun_ob.data
        d, up = sun_axes(sun_ob)
        kw = dict(direction=d, up=up, intensity=float(sun.energy), colour=tuple(sun.color),
                  angular_diameter=min(chiaro.SUN_ANGULAR_DIAMETER_MAX, math.degrees(sun.angle)))
        st = sun.chiaro
        if st.frame_valid and frame:
            kw.update(centre=to_chiaro(st.frame_centre), plane_width=st.frame_width, plane_height=st.frame_height)
        if mask_path:
            kw["mask"] = mask_path
        h.scene.set_sun(**kw)
    h.scene.set_ambient(colour=world_ambient(scene))
    if camera and scene.camera is not None and scene.camera.type == "CAMERA":
        h.scene.add_camera("camera", **camera_settings(scene, scene.camera))
        w, ht = shot_size(scene)
        h.scene.set_render(width=w, height=ht, camera="camera")
    return h


def frame_camera(context, sun_ob, width, height, *, samples=320):
    """The mask frame on what the active camera sees (Frame: Camera): chiaro's shot framing
    (docs/shot.md: the extent on the mask plane of the camera samples the sun lights, 1%
    trimmed each side, grown to width : height), traced at `samples` pixels across the
    camera's aspect; its centre lifted above the scene's meshes towards the sun, as
    frame_objects places it (where along the sun the plane lies changes no look-up, but
    Cycles' gobo plane must shadow them). (centre (Blender), width, height)."""
    scene = context.scene
    if scene.camera is None or scene.camera.type != "CAMERA":
        raise RuntimeError("chiaro: Frame is 'Camera' but the scene has no active camera; set one (Scene "
                           "properties) or set Frame to All")
    why = camera_shift_refusal(scene.camera)
    if why:
        raise RuntimeError("chiaro: Frame is 'Camera' but " + why)
    meshes = scene_meshes(context)
    h = build_scene(context, sun_ob, objects=meshes, frame=False)
    rx = scene.render.resolution_x * scene.render.pixel_aspect_x
    ry = scene.render.resolution_y * scene.render.pixel_aspect_y
    cw = max(1, samples if rx >= ry else int(round(samples * rx / ry)))
    ch = max(1, int(round(cw * ry / rx)))
    h.scene.set_render(width=cw, height=ch, spp=1, camera="camera")
    try:
        shot = chiaro.shot_guide(h.scene, "camera", np.ones((ch, cw), np.float32), (width, height))
    except chiaro.Error as e:
        raise RuntimeError("chiaro: Frame is 'Camera' but %s" % e) from None
    view = shot.view
    _, _, d = plane_axes_blender(sun_ob)
    centre = to_blender(view["centre"])
    top = max((ob.matrix_world @ Vector(c)).dot(d) for ob in meshes for c in ob.bound_box)
    lift = max(view["width"], view["height"]) * 0.02 + 1e-4
    centre = centre + d * (top + lift - centre.dot(d))
    return centre, float(view["width"]), float(view["height"])


def frame_targets(context, mode):
    """The meshes Light View frames: 'ALL' every render-visible mesh, 'SELECTED' the selected
    ones (refused when none is: the frame would silently cover everything). 'CAMERA' frames
    on the camera's view instead (frame_camera)."""
    if mode == "ALL":
        return scene_meshes(context)
    visible = set(scene_meshes(context))
    sel = [ob for ob in context.selected_objects if ob in visible]
    if not sel:
        raise RuntimeError("chiaro: Frame is 'Selected' but no render-visible mesh is selected; select the objects "
                           "to light (then the Sun, to make it active) or set Frame to All")
    return sel


# Images. chiaro's arrays have their origin top-left, Blender's pixels bottom-left.

def array_to_image(name, arr, *, float_buffer=True, existing=None, colorspace="Non-Color", pack=True):
    """A Blender image (RGBA float) holding `arr` ((H, W) or (H, W, C)), packed into the .blend
    (pack=True; a generated image's pixels are not saved otherwise) with a fake user. The
    colour space is set before the pixels: changing it afterwards regenerates a generated
    image (blank)."""
    a = np.asarray(arr, np.float32)
    if a.ndim == 2:
        a = a[:, :, None]
    h, w, c = a.shape
    rgba = np.ones((h, w, 4), np.float32)
    if c == 1:
        rgba[:, :, :3] = a
    else:
        rgba[:, :, :min(c, 4)] = a[:, :, :4]
    img = existing if existing is not None else bpy.data.images.get(name)
    if img is not None and (img.size[0] != w or img.size[1] != h or img.source not in ("GENERATED", "FILE")
                            or (img.source == "FILE" and img.packed_file is None)):
        bpy.data.images.remove(img)
        img = None
    if img is None:
        img = bpy.data.images.new(name, w, h, alpha=True, float_buffer=float_buffer)
    if img.colorspace_settings.name != colorspace:
        img.colorspace_settings.name = colorspace
    img.pixels.foreach_set(np.ascontiguousarray(rgba[::-1]).ravel())
    img.update()
    if pack:
        img.pack()  # as OpenEXR (float): exact
    img.use_fake_user = True
    return img


def image_to_array(img):
    """A Blender image as (H, W, 4) float32, top-left origin."""
    w, h = img.size
    if w == 0 or h == 0:
        raise RuntimeError("chiaro: image '%s' has no pixels" % img.name)
    px = np.empty(w * h * 4, np.float32)
    img.pixels.foreach_get(px)
    return px.reshape(h, w, 4)[::-1].copy()


def data_dir(*parts):
    """Where the add-on writes its files: //chiaro/ beside the saved .blend, else a temporary
    folder of this session."""
    base = bpy.path.abspath("//") if bpy.data.filepath else os.path.join(bpy.app.tempdir or "/tmp", "")
    d = os.path.join(base, "chiaro", *parts)
    os.makedirs(d, exist_ok=True)
    return d


def safe_name(s):
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in s) or "x"
