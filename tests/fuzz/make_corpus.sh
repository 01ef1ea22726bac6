#!/usr/bin/env bash
# Regenerates the seed corpora in tests/fuzz/corpus/ from a normal build: small, valid
# inputs of every kind, made by chiaro itself, oiiotool and Assimp's exporter.
#   tests/fuzz/make_corpus.sh [BUILD_DIR]      (default: build)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
chiaro=$build/bin/chiaro
c=$root/tests/fuzz/corpus
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rm -rf "$c"
mkdir -p "$c"/{image,mesh,config,scene,pattern,strokes,cbrt,frames,colours}

# Images: fuzz_image's first byte picks the extension (0 png, 1 jpg, 2 tif, 3 exr).
prefixed() {  # prefixed BYTE FILE OUT
  { printf "\\x$(printf %02x "$1")"; cat "$2"; } > "$3"
}
oiiotool --pattern checker:width=2:height=2 8x6 1 -d uint8 -o "$tmp/grey.png"
oiiotool --pattern fill:top=0.1,0.5,0.9:bottom=0.9,0.2,0.1 8x6 3 -d uint8 -o "$tmp/rgb.png"
oiiotool --pattern fill:top=0,0,0,1:bottom=1,1,1,0.5 6x6 4 -d uint16 -o "$tmp/rgba16.png"
oiiotool --pattern checker:width=2:height=2 8x8 3 -d uint8 -o "$tmp/rgb.jpg"
oiiotool --pattern fill:top=0:bottom=1 8x4 1 -d uint8 -o "$tmp/grey.tif"
oiiotool --pattern fill:top=0,0,0:bottom=2,1,0.5 4x4 3 -d half -o "$tmp/half.exr"
oiiotool --pattern fill:top=0:bottom=1 4x4 1 -d float -o "$tmp/float.exr"
prefixed 0 "$tmp/grey.png" "$c/image/grey_png.seed"
prefixed 0 "$tmp/rgb.png" "$c/image/rgb_png.seed"
prefixed 0 "$tmp/rgba16.png" "$c/image/rgba16_png.seed"
prefixed 1 "$tmp/rgb.jpg" "$c/image/rgb_jpg.seed"
prefixed 2 "$tmp/grey.tif" "$c/image/grey_tif.seed"
prefixed 3 "$tmp/half.exr" "$c/image/half_exr.seed"
prefixed 3 "$tmp/float.exr" "$c/image/float_exr.seed"

# Meshes: every format chiaro reads, exported by Assimp.
"$build/tests/fuzz/fuzz_export_meshes" "$c/mesh"

# Parameter files: the examples (all sections and keys).
for f in pattern soften breeze projector seed; do cp "$root/examples/$f.toml" "$c/config/$f.toml"; done

# Scenes: the example without its mask, and one with a mesh, a texture and a mask
# (fuzz_scene puts m.obj, t.png and mask.png next to the scene).
grep -v '^mask = ' "$root/examples/scene.toml" > "$c/scene/example.toml"
cat > "$c/scene/files.toml" <<'TOML'
[render]
size = [64, 48]
spp = 1
[sun]
direction = [0.3, 1, 0.2]
mask = "mask.png"
plane_width = 4
[[object]]
name = "leafy"
mesh = "m.obj"
scale = [1, 2, 1]
material = { albedo = [0.5, 0.5, 0.5], texture = "t.png" }
[[object]]
name = "figure"
primitive = "statue"
[object.material]
type = "interpolative"
curve = [[0, 0], [0.4, 0.1], [1, 1]]
[[camera]]
name = "main"
position = [3, 3, 3]
look_at = [0, 0.5, 0]
fov = 40
[[light]]
type = "point"
position = [1, 3, 1]
intensity = 2
TOML

# Patterns: a short optimisation with few instances (inputs stay under 64 KiB), with and
# without soften layers and colours.
printf '[pattern]\ninitial_instances = 6\n' > "$tmp/small.toml"
"$chiaro" pattern --config "$tmp/small.toml" --size 48x32 --max-iterations 15 --no-timing -q -o "$c/pattern/plain.json"
{ cat "$tmp/small.toml"; grep -v '^\[pattern\]' "$root/examples/projector.toml"; } > "$tmp/colour.toml"
"$chiaro" pattern --config "$tmp/colour.toml" --size 40x40 --max-iterations 10 --no-timing -q \
  --soft-mask "$tmp/soft.png" -o "$c/pattern/colour.json"
# Version 2's "locked": the plain pattern with its first instance locked, continued for 2
# iterations; and the plain pattern as a version-1 file (read too, without "locked").
sed '0,/"rot_x"/s//"locked": true,\n   "rot_x"/' "$c/pattern/plain.json" > "$tmp/locked.json"
"$chiaro" pattern --continue "$tmp/locked.json" --max-iterations 17 --no-timing -q -o "$c/pattern/locked.json"
sed 's/^ "version": 2$/ "version": 1/' "$c/pattern/plain.json" > "$c/pattern/version1.json"

# Strokes, and a brightness file of the built-in box (fuzz_cbrt's mesh), painted coarsely.
cp "$root/examples/strokes.json" "$c/strokes/example.json"
printf '%s' '{"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "main", "size": [8, 8], "mode": "increase", "radius": 0.5, "amount": 1, "alpha": 1, "path": [[4, 4]]}]}' \
  > "$c/strokes/small.json"
cat > "$tmp/box.toml" <<'TOML'
[[object]]
name = "box"
primitive = "box"
material = { type = "interpolative", spacing = 0.3 }
[[camera]]
name = "main"
position = [2, 2, 2]
look_at = [0, 0, 0]
fov = 40
TOML
"$chiaro" paint "$tmp/box.toml" --strokes "$c/strokes/small.json" -q -o "$c/cbrt/box.cbrt"

# Frame specs and colour lists.
printf '1-240' > "$c/frames/range"
printf '1-240x2,300' > "$c/frames/step"
printf '5,3,1-2,7-9x2' > "$c/frames/list"
printf 'out/mask.####.png' > "$c/frames/template"
printf 'beauty.%%04d.exr' > "$c/frames/printf"
printf '#ff0000,#00ff00,#0000ff' > "$c/colours/three"
printf '#FFFFFF, #000000 ,#123abc' > "$c/colours/spaces"
printf '#ff00ff' > "$c/colours/one"
echo "corpus: $(find "$c" -type f | wc -l) files in $c"
