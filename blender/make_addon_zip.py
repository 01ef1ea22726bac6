"""Zips the Blender add-on with the built chiaro module (make blender-addon):

    python3 blender/make_addon_zip.py BUILD/python/chiaro BUILD/lib/libchiaro_imageio.so OUT.zip

The zip holds chiaro_blender/ (the add-on) and chiaro_blender/chiaro/ (the module: its Python
files, the extension _chiaro*.so and the image module beside it, where the extension looks
for it first), so Preferences > Add-ons > Install takes it as it is."""
import os
import sys
import tempfile
import zipfile

here = os.path.dirname(os.path.abspath(__file__))
module_dir, imageio, out = sys.argv[1:4]
addon = os.path.join(here, "chiaro_blender")
exts = [f for f in os.listdir(module_dir) if f.startswith("_chiaro") and f.endswith(".so")]
if len(exts) != 1:
    sys.exit("make_addon_zip: expected one _chiaro*.so in %s, found %s" % (module_dir, exts))
files = []
for root, dirs, names in os.walk(addon):
    dirs[:] = [d for d in dirs if d != "__pycache__" and d != "chiaro"]
    for n in sorted(names):
        if n.endswith(".py"):
            p = os.path.join(root, n)
            files.append((p, os.path.join("chiaro_blender", os.path.relpath(p, addon))))
for n in ("__init__.py", "__init__.pyi", "py.typed", exts[0]):
    files.append((os.path.join(module_dir, n), "chiaro_blender/chiaro/" + n))
files.append((imageio, "chiaro_blender/chiaro/libchiaro_imageio.so"))
fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(out)), suffix=".zip.tmp")
os.close(fd)
try:
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for src, arc in files:
            z.write(src, arc)
    os.replace(tmp, out)  # atomic: a failed run leaves the old zip
except BaseException:
    os.unlink(tmp)
    raise
print("blender-addon: wrote %s (%d files)" % (out, len(files)))
