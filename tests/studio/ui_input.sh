#!/usr/bin/env bash
# The studio's input turns into actions: synthetic mouse drags on the canvas (hidden flag
# --test-drag, applied over GLFW's mouse state under Xvfb) must log exactly one "stroke"
# (Guide tab, points in guide pixels within a screen pixel (ImGui floors the mouse), the brush's size/softness/value) and one
# "region_rect" (Leaves tab, region box tool); the interactive log then replays headless
# and paints the guide white along the stroke.
#   ui_input.sh STUDIO_BIN WORK
set -uo pipefail
bin=$1 work=$2
source "$(dirname "$0")/common.sh"
window "$work/p" --threads 2 --test-drag "guide 40,40 80,50 120,60 160,130 200,200" \
  --test-drag "leaves/region_box 20,30 100,80"
/usr/bin/python3 - "$work/p/actions.json" << 'PY' || fail "the log is not what the drags should make"
import json, sys
log = json.load(open(sys.argv[1]))
names = [a["do"] for a in log]
print("logged:", names)
strokes = [a for a in log if a["do"] == "stroke"]
rects = [a for a in log if a["do"] == "region_rect"]
assert len(strokes) == 1, "one stroke per drag"
s = strokes[0]
close = lambda p, q: abs(p[0] - q[0]) < 1 and abs(p[1] - q[1]) < 1
assert close(s["points"][0], [40, 40]) and close(s["points"][-1], [200, 200]), s["points"]
assert len(s["points"]) >= 5, s["points"]
assert s["value"] == 1 and s["size"] == 24 and abs(s["softness"] - 0.5) < 1e-6, s
assert len(rects) == 1, "one region_rect per box drag"
r = rects[0]["rect"]
assert all(abs(a - b) < 1 for a, b in zip(r, [20, 30, 100, 80])), r
print("ok: stroke", len(s["points"]), "points; region_rect", r)
PY
/usr/bin/python3 -c "
import json, sys
log = json.load(open('$work/p/actions.json'))
json.dump(log + [{'do': 'save'}], open('$work/replay.json', 'w'))"
"$bin" "$work/q" --headless --replay "$work/replay.json" --threads 2 || fail "the interactive log does not replay"
# the guide is white where the stroke passed (120,60) and still mid-grey far from it
pixel() {  # pixel X Y of the replayed guide, in [0, 1]
  oiiotool "$work/q/guide.png" --cut "1x1+$1+$2" -o "$work/px.tif" > /dev/null 2>&1 &&
    oiiotool --dumpdata "$work/px.tif" | grep -m1 "Pixel (0, 0)" | sed 's/.*(\([0-9.e+-]*\))$/\1/'
}
white=$(pixel 120 60)
grey=$(pixel 230 20)
echo "guide at (120,60): $white, at (230,20): $grey"
/usr/bin/python3 -c "import sys; w, g = float('$white'), float('$grey'); sys.exit(0 if w > 0.99 and abs(g - 0.5) < 0.01 else 1)" \
  || fail "the replayed guide is not painted along the stroke"
echo "ok"
