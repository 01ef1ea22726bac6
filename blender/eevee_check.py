"""EEVEE status for docs/blender.md (not part of check-blender): the gobo scene of
tests/blender/test_gobo.py rendered by EEVEE (alpha-hashed shadows) against chiaro.

    BLENDER_USER_SCRIPTS=$(mktemp -d) xvfb-run -a blender -b --factory-startup -P blender/eevee_check.py -- build OUT
"""
import sys, os

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "blender"))
from common import *
sc = empty_scene()
import chiaro_blender.bridge as bridge
from chiaro_blender.bridge import chiaro
bpy.ops.mesh.primitive_plane_add(size=6)
ground = bpy.context.object
bpy.ops.mesh.primitive_cube_add(size=0.6, location=(0.4, 0.2, 0.9))
box = bpy.context.object
sun = add_sun((0.35, -0.25, 1.0), energy=3.0, angle_deg=0.0)
add_top_camera(sc, 4.0)
st = sun.data.chiaro
st.resolution_x = st.resolution_y = 64
st.max_iterations = 60
st.seed = 3
activate(sun, [ground, box])
bpy.ops.chiaro.light_view()
st.guide = bridge.array_to_image("guide", chiaro.builtin_guide(64, 64))
bpy.ops.chiaro.optimise()
bpy.ops.chiaro.soften_apply()
sc.render.engine = "BLENDER_EEVEE"
sc.eevee.taa_render_samples = 16
sc.eevee.shadow_cascade_size = "4096"
sc.eevee.use_soft_shadows = False
sun.data.shadow_cascade_max_distance = 20
sun.data.shadow_buffer_bias = 0.01
sc.render.resolution_x = sc.render.resolution_y = 96
sc.view_settings.view_transform = "Standard"
sc.render.image_settings.file_format = "OPEN_EXR"
sc.render.filepath = os.path.join(OUT, "eevee.exr")
bpy.ops.render.render(write_still=True)
ev = chiaro.read_image(sc.render.filepath)
h = bridge.build_scene(bpy.context, sun, mask_path=bpy.path.abspath(st.mask.filepath))
ch = chiaro.Renderer(h.scene).render(spp=4, aovs=["beauty", "sun"])
chi = np.dstack([ch["sun.R"], ch["sun.G"], ch["sun.B"]])
lum = lambda i: 0.2126*i[:,:,0]+0.7152*i[:,:,1]+0.0722*i[:,:,2]
a, b = lum(ev).ravel(), lum(chi).ravel()
print("EEVEE corr %.4f area %.4f vs %.4f" % (np.corrcoef(a, b)[0,1], np.mean(a > 0.5*a.max()), np.mean(b > 0.5*b.max())))
chiaro.write_image(os.path.join(OUT, "eevee_vs_chiaro.png"), np.clip(np.concatenate([ev[:,:,:3], chi], 1), 0, 1))
