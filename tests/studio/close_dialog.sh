#!/usr/bin/env bash
# The unsaved-changes dialog, driven through the window's close button and the dialog's
# buttons (hidden flag --test-drag "close CHOICE", under Xvfb):
#   1. paint a stroke, close, Cancel (the studio stays open: a second stroke is taken),
#      close again, Discard: the
#      project's files keep their bytes, the autosave is gone, the log ends with "discard";
#   2. paint a stroke, close, Save: guide.png is painted along the stroke, no autosave;
#   3. no change, close: no dialog, nothing written.
#   close_dialog.sh STUDIO_BIN WORK
set -uo pipefail
bin=$1 work=$2
source "$(dirname "$0")/common.sh"
studio() {  # studio PROJECT INPUT...: one interactive session with synthetic input
  local p=$1
  shift
  local args=()
  for a in "$@"; do args+=(--test-drag "$a"); done
  window "$p" --threads 2 "${args[@]}"
}
saved_project() {  # a saved project with a mid-grey guide
  echo '[{"do": "save"}]' > "$work/save.json"
  "$bin" "$1" --headless --replay "$work/save.json" --threads 2 || fail "could not make a saved project"
}
names() {  # the actions of the last session (after its "open")
  /usr/bin/python3 -c "
import json, sys
names = [a['do'] for a in json.load(open(sys.argv[1]))]
print(' '.join(names[len(names) - names[::-1].index('open'):]))" "$1"
}
pixel() {  # pixel FILE X Y, in [0, 1]
  oiiotool "$1" --cut "1x1+$2+$3" -o "$work/px.tif" > /dev/null 2>&1 &&
    oiiotool --dumpdata "$work/px.tif" | grep -m1 "Pixel (0, 0)" | sed 's/.*(\([0-9.e+-]*\))$/\1/'
}
stroke="guide 40,40 120,60 200,200"

# 1. Cancel, then Discard
saved_project "$work/a"
cp "$work/a/guide.png" "$work/guide_before.png"
cp "$work/a/chiaro.toml" "$work/toml_before"
studio "$work/a" "$stroke" "close cancel" "guide 300,300 320,330" "close discard"
log=$(names "$work/a/actions.json")
echo "1. logged: $log"
[ "$log" = "stroke stroke discard" ] ||
  fail "1: the session should log both strokes (Cancel keeps the studio open and logs nothing), then discard"
cmp -s "$work/a/guide.png" "$work/guide_before.png" || fail "1: Discard changed guide.png"
cmp -s "$work/a/chiaro.toml" "$work/toml_before" || fail "1: Discard changed chiaro.toml"
[ ! -e "$work/a/.autosave" ] || fail "1: Discard left the autosave"

# 2. Save
saved_project "$work/b"
studio "$work/b" "$stroke" "close save"
log=$(names "$work/b/actions.json")
echo "2. logged: $log"
[ "$log" = "stroke save" ] || fail "2: the session should log the stroke, then save"
white=$(pixel "$work/b/guide.png" 120 60)
echo "2. saved guide at (120,60): $white"
/usr/bin/python3 -c "import sys; sys.exit(0 if float('$white') > 0.99 else 1)" || fail "2: the saved guide lacks the stroke"
[ ! -e "$work/b/.autosave" ] || fail "2: Save left the autosave"

# 3. Nothing changed: the close button closes at once (no dialog to answer)
saved_project "$work/c"
cp "$work/c/guide.png" "$work/guide_c.png"
studio "$work/c" "close cancel"
log=$(names "$work/c/actions.json")
echo "3. logged: $log"
[ -z "$log" ] || fail "3: a close without changes should neither save nor discard"
cmp -s "$work/c/guide.png" "$work/guide_c.png" || fail "3: guide.png changed"
echo "ok"
