#!/usr/bin/env bash
# Breeze playback in the window (Breeze tab, Play, shown on the canvas; under Xvfb): for 4 s
# the studio shows the animation's frames in order, one after the other from frame 1 (a
# frame-rate figure is a benchmark, bench/studio_frames.sh; this checks that playback goes
# and keeps order), looping at the end of the shot.
#   breeze_playback.sh STUDIO_BIN WORK
set -uo pipefail
bin=$1 work=$2
source "$(dirname "$0")/common.sh"
disc_project "$work/p" 100 '{"do": "set", "key": "motion.length", "value": 40}'
window "$work/p" --threads 2 --bench-tab breeze --bench-view '{"play": true, "breeze_on_canvas": true}' \
  --bench-seconds 4 --frame-stats "$work/stats.json"
/usr/bin/python3 - "$work/stats.json" << 'PY' || fail "playback did not show the breeze's frames in order"
import json, sys
f = json.load(open(sys.argv[1]))["breeze_frames"]
print(f"{len(f)} frames shown: {f[:5]} ... {f[-5:]}")
assert len(f) >= 10, "playback should go on for 4 s"
assert f[0] == 1, "from frame 1"
for a, b in zip(f, f[1:]):
    assert b == a + 1 or (a == 40 and b == 1), f"frame {b} after {a}: the 40-frame shot plays in order, then loops"
print("ok")
PY
