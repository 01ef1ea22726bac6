#!/usr/bin/env bash
# The Material tab's input turns into actions: a synthetic left drag on the viewport
# (hidden flag --test-drag, viewport pixels, under Xvfb) logs mat_stroke actions along it
# with the viewport's size, and the interactive log replays headless to a painted brightness.
#   material_input.sh STUDIO_BIN WORK
set -uo pipefail
bin=$1 work=$2
source "$(dirname "$0")/common.sh"
echo '[{"do": "mat_open", "scene": "builtin:figure"}, {"do": "mat_zoom", "factor": 0.7}]' > "$work/open.json"
"$bin" "$work/p" --headless --replay "$work/open.json" --threads 2 || fail "mat_open failed"
window "$work/p" --threads 2 --test-drag "material 400,300 420,330 440,360 460,390"
/usr/bin/python3 - "$work/p/actions.json" << 'PY' || fail "the log is not what the drag should make"
import json, sys
log = json.load(open(sys.argv[1]))
strokes = [a for a in log if a["do"] == "mat_stroke"]
print("logged:", [a["do"] for a in log])
assert strokes, "no mat_stroke"
points = [p for s in strokes for p in s["path"]]
assert abs(points[0][0] - 400) < 1 and abs(points[0][1] - 300) < 1, points[0]
assert abs(points[-1][0] - 460) < 5 and abs(points[-1][1] - 390) < 5, points[-1]
assert all(s["size"] == strokes[0]["size"] for s in strokes) and strokes[0]["size"][0] > 500, strokes[0]["size"]
print("ok:", len(strokes), "mat_stroke actions,", len(points), "positions, view", strokes[0]["size"])
PY
/usr/bin/python3 -c "
import json
log = json.load(open('$work/p/actions.json'))
json.dump(log + [{'do': 'mat_save_brightness'}], open('$work/replay.json', 'w'))"
"$bin" "$work/q" --headless --replay "$work/replay.json" --threads 2 || fail "the interactive log does not replay"
[ -s "$work/q/brightness/figure.cbrt" ] || fail "no brightness saved"
echo "ok: the interactive log replays headless to brightness/figure.cbrt"
