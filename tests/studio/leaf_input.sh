#!/usr/bin/env bash
# Leaves touched up by mouse (hidden flag --test-drag, under Xvfb): a lasso on the Leaves
# tab selects exactly the leaves whose centres it encloses, and a drag with the move tool
# moves exactly those by the drag; the session's log then replays headless to a pattern
# where those leaves moved by that much and every other leaf kept its bytes.
#   leaf_input.sh STUDIO_BIN WORK
set -uo pipefail
bin=$1 work=$2
source "$(dirname "$0")/common.sh"
disc_project "$work/p" 150
cp "$work/p/pattern.json" "$work/before.json"
cp -r "$work/p" "$work/q"  # the same project, for the replay
window "$work/p" --threads 2 --test-drag "leaves/lasso 70,80 190,80 190,170 70,170 70,85" \
  --test-drag "leaves/move 128,128 148,118" --test-drag "close save"
/usr/bin/python3 - "$work/p/actions.json" "$work/before.json" "$work/replay.json" << 'PY' || fail "the lasso or the move is not what the drags should make"
import json, sys
log, before = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
session = log[len(log) - [a["do"] for a in log][::-1].index("open"):]
print("logged:", [a["do"] for a in session])
sel = [a for a in session if a["do"] == "select"]
moves = [a for a in session if a["do"] == "move"]
assert len(sel) == 1 and len(moves) == 1, "one select (the lasso) and one move"
ids = set(sel[0]["ids"])
inst = before["instances"]
# The lasso is the rectangle x 70..190, y 80..170 (guide pixels; the mouse lands within a
# pixel): leaves clearly inside must be selected, leaves clearly outside must not.
for i, s in enumerate(inst):
    x, y = s["x"] * 256, s["y"] * 256
    inside = 71.5 < x < 188.5 and 81.5 < y < 168.5
    outside = x < 68.5 or x > 191.5 or y < 78.5 or y > 171.5
    if inside: assert i in ids, f"leaf {i} at ({x:.1f}, {y:.1f}) is inside the lasso but not selected"
    if outside: assert i not in ids, f"leaf {i} at ({x:.1f}, {y:.1f}) is outside the lasso but selected"
assert len(ids) >= 3, f"the lasso should catch several leaves, got {sorted(ids)}"
m = moves[0]
assert set(m["ids"]) == ids, "the move moves the selection"
assert abs(m["dx"] * 256 - 20) < 1.01 and abs(m["dy"] * 256 + 10) < 1.01, (m["dx"] * 256, m["dy"] * 256)
print(f"ok: lasso selected {len(ids)} of {len(inst)} leaves; move by ({m['dx'] * 256:.2f}, {m['dy'] * 256:.2f}) px")
json.dump([{"do": "open"}] + session, open(sys.argv[3], "w"))
PY
"$bin" "$work/q" --headless --replay "$work/replay.json" --threads 2 || fail "the session's log does not replay"
cmp -s "$work/p/pattern.json" "$work/q/pattern.json" || fail "the replay's pattern.json differs from the session's"
/usr/bin/python3 - "$work/before.json" "$work/p/pattern.json" "$work/p/actions.json" << 'PY' || fail "the saved pattern is not the moved one"
import json, sys
a, b, log = (json.load(open(p)) for p in sys.argv[1:])
m = [x for x in log if x["do"] == "move"][-1]
ids = set(m["ids"])
assert len(a["instances"]) == len(b["instances"])
for i, (s, t) in enumerate(zip(a["instances"], b["instances"])):
    if i in ids:
        assert abs(t["x"] - s["x"] - m["dx"]) < 1e-12 and abs(t["y"] - s["y"] - m["dy"]) < 1e-12, i
        assert {k: v for k, v in s.items() if k not in "xy"} == {k: v for k, v in t.items() if k not in "xy"}, i
    else:
        assert s == t, f"leaf {i} changed but was not moved"
print("ok: the moved leaves moved by (dx, dy), the others kept their values")
PY
echo "ok"
