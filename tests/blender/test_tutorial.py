"""docs/tutorial-blender.md's script (its ```python blender-run blocks) runs as a reader would
run it in headless Blender, and makes what the page says: a gobo plane, a Cycles render, the
breeze frames on the plane and the ball's exported brightness."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import *  # noqa: E402,F403

PAGE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "tutorial-blender.md")
bpy.ops.wm.read_factory_settings(use_empty=True)
install_addon()
code, inside, start = [], None, 0
with open(PAGE, encoding="utf-8") as f:
    for n, line in enumerate(f, 1):
        if inside is None and line.startswith("```python blender-run"):
            inside, start = [], n
        elif inside is not None and line.startswith("```"):
            code.append((start, "".join(inside)))
            inside = None
        elif inside is not None:
            inside.append(line)
assert code, "docs/tutorial-blender.md has a ```python blender-run block"
os.chdir(OUT)
for start, text in code:
    exec(compile(text, "docs/tutorial-blender.md:%d" % start, "exec"), {"__name__": "__main__"})
sun = bpy.data.objects["Sun"]
st = sun.data.chiaro
assert st.gobo is not None and st.gobo.name in bpy.context.scene.objects, "the gobo plane is in the scene"
assert os.path.getsize(os.path.join(OUT, "cycles.png")) > 0, "the Cycles render was written"
assert os.path.getsize(os.path.join(OUT, "ball.cbrt")) > 0, "the ball's brightness was exported"
img = st.gobo.active_material.node_tree.nodes
assert any(getattr(nd, "image", None) is not None and nd.image.source == "SEQUENCE" for nd in img), \
    "the breeze's frames are an image sequence on the gobo plane"
print("test_tutorial: ok")
