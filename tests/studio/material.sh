#!/usr/bin/env bash
# The material workspace in the app: replays tests/studio/material.json (orbit,
# pan, zoom, a curve edit, each brush, undo, save, export, a rendering) under Xvfb, compares
# its screenshots with the references (screenshots.sh), then checks the files it wrote:
# - `chiaro paint` of the exported strokes (from their base) writes the saved .cbrt's bytes;
# - `chiaro shade` of the project's scene through the saved camera writes the rendering's bytes;
# - the brightness after an undo is the brightness before the undone stroke (bytes);
# - the viewport's shortcuts (level of detail, automatic culling) draw the same picture as
#   full detail drawn two-sided (the viewport of the two screenshots, idiff's thresholds).
#   material.sh STUDIO_BIN CHIARO_BIN LOG REF_DIR WORK
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$1 chiaro=$2 log=$3 ref=$4 work=$5
bash "$here/screenshots.sh" "$bin" "$log" "$ref" "$work" material_edited material_split material_main
rc=$?
[ $rc -eq 77 ] && exit 77
p=$work/project
fail() { echo "FAIL: $*"; exit 1; }
"$chiaro" paint "$p/scene.toml" --strokes "$p/out/strokes.json" --brightness "$p/out/strokes_base.cbrt" \
  -o "$work/paint.cbrt" -q || fail "chiaro paint of the exported strokes failed"
cmp "$work/paint.cbrt" "$p/brightness/figure.cbrt" || fail "chiaro paint of the exported strokes differs from the saved brightness"
echo "ok: chiaro paint of out/strokes.json = brightness/figure.cbrt"
"$chiaro" shade "$p/scene.toml" --camera studio_main --size 240x136 -o "$work/shade.png" -q || fail "chiaro shade failed"
cmp "$work/shade.png" "$p/out/studio_main.png" || fail "chiaro shade differs from the saved rendering"
echo "ok: chiaro shade --camera studio_main = out/studio_main.png"
cmp "$p/out/before_undo.cbrt" "$p/out/after_undo.cbrt" || fail "undo did not restore the exact brightness"
echo "ok: undo restores the exact brightness"
for n in material_edited material_edited_full; do
  oiiotool "$p/shots/$n.png" --cut 860x750+0+20 -o "$work/$n.viewport.png" || fail "oiiotool could not crop $n"
done
idiff -fail 0.02 -failpercent 0.1 -hardfail 0.25 "$work/material_edited_full.viewport.png" "$work/material_edited.viewport.png" \
  > "$work/shortcuts.idiff.txt" 2>&1
[ $? -le 1 ] || { cat "$work/shortcuts.idiff.txt"; fail "the level of detail or automatic culling changed the picture"; }
echo "ok: level of detail and automatic culling draw the picture of full detail, two-sided"
exit $rc
