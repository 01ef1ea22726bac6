#!/usr/bin/env bash
# The material viewport's textures and HSV step: a texture on two tones, a swap and
# the HSV step, replayed under Xvfb; the screenshots match the references (screenshots.sh) and
# the saved rendering equals `chiaro shade --hsv-adjust` of the same files (bytes).
#   material_textured.sh STUDIO_BIN CHIARO_BIN REF_DIR WORK
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$1 chiaro=$2 ref=$3 work=$4
if ! command -v oiiotool > /dev/null; then
  echo "SKIP: oiiotool not found (make setup installs openimageio-tools)"
  exit 77
fi
fail() { echo "FAIL: $*"; exit 1; }
inputs=$(mktemp -d)
trap 'rm -rf "$inputs"' EXIT
tex=$inputs/checker.png
oiiotool --pattern checker:width=8:height=8:color1=1,0.85,0.6:color2=0.45,0.6,1 64x64 3 -d uint8 -o "$tex" || fail "oiiotool could not write the texture"
cat > "$inputs/log.json" << EOF2
[
  {"do": "mat_open", "scene": "builtin:figure"},
  {"do": "view", "tab": "material"},
  {"do": "mat_orbit", "yaw": 25.0, "pitch": 8.0},
  {"do": "mat_brush", "mode": "increase", "radius": 0.3, "amount": 0.5, "alpha": 0.9},
  {"do": "mat_stroke", "size": [860, 770], "path": [[400, 300], [420, 330], [440, 360]]},
  {"do": "mat_texture", "tone": "high", "path": "$tex"},
  {"do": "mat_texture", "tone": "mid", "path": "$tex"},
  {"do": "mat_swap", "a": "dim", "b": "high"},
  {"do": "mat_hsv", "enabled": true, "threshold": 0.1, "percent": 60},
  {"do": "screenshot", "path": "shots/material_textured.png"},
  {"do": "mat_view", "view": "split"},
  {"do": "screenshot", "path": "shots/material_textured_split.png"},
  {"do": "mat_view", "view": "edited"},
  {"do": "mat_look", "camera": "main"},
  {"do": "mat_save_brightness"},
  {"do": "mat_render", "name": "studio_tex", "size": [240, 136]}
]
EOF2
bash "$here/screenshots.sh" "$bin" "$inputs/log.json" "$ref" "$work" material_textured material_textured_split
rc=$?
[ $rc -eq 77 ] && exit 77
p=$work/project
grep -q "dim_texture" "$p/scene.toml" || fail "scene.toml names no dim_texture after the swap"
grep -q "high_texture" "$p/scene.toml" && fail "scene.toml still names a high_texture after the swap"
"$chiaro" shade "$p/scene.toml" --camera studio_tex --size 240x136 --hsv-adjust 0.1,60 -o "$work/shade.png" -q ||
  fail "chiaro shade failed"
cmp "$work/shade.png" "$p/out/studio_tex.png" || fail "chiaro shade --hsv-adjust 0.1,60 differs from the saved rendering"
echo "ok: chiaro shade --camera studio_tex --hsv-adjust 0.1,60 = out/studio_tex.png"
exit $rc
