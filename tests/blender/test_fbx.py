"""FBX units: an object exported with Blender's default FBX settings loads in chiaro at its true
size, the size of the same object exported as .glb (rendered top-down, orthographic)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import *  # noqa: E402,F403

sc = empty_scene()
from chiaro_blender.bridge import chiaro  # noqa: E402

bpy.ops.mesh.primitive_cube_add(size=2.0, location=(0.3, -0.4, 1.0))
cube = bpy.context.object
cube.scale = (1.0, 1.5, 0.5)  # 2 m x 3 m x 1 m, the object's scale not applied
activate(cube)
fbx = os.path.join(OUT, "cube.fbx")
glb = os.path.join(OUT, "cube.glb")
bpy.ops.export_scene.fbx(filepath=fbx, use_selection=True)
bpy.ops.export_scene.gltf(filepath=glb, export_format="GLB", use_selection=True)
assert os.path.getsize(fbx) > 0 and os.path.getsize(glb) > 0, "Blender exported .fbx and .glb"
W, N = 8.0, 200


def footprint(mesh):
    toml = os.path.join(OUT, os.path.basename(mesh) + ".toml")
    with open(toml, "w") as f:
        f.write('[render]\nsize = [%d, %d]\nspp = 4\n\n[[object]]\nmesh = "%s"\n\n'
                '[[camera]]\nname = "top"\ntype = "orthographic"\nposition = [0, 20, 0]\nlook_at = [0, 0, 0]\n'
                'up = [0, 0, -1]\nwidth = %g\n' % (N, N, os.path.basename(mesh), W))
    out = chiaro.Renderer(chiaro.Scene.load(toml)).render(aovs="beauty")
    return float(out["beauty.A"].sum()) * (W / N) ** 2


a_fbx, a_glb = footprint(fbx), footprint(glb)
figure("fbx_footprint_m2", "%.4f" % a_fbx)
figure("glb_footprint_m2", "%.4f" % a_glb)
assert abs(a_fbx - a_glb) / a_glb < 0.01, "the FBX renders at the size of the glb (%.4f vs %.4f m^2)" % (a_fbx, a_glb)
assert abs(a_glb - 6.0) / 6.0 < 0.02, "both at the true size: 2 m x 3 m = 6 m^2 from above (%.4f)" % a_glb
