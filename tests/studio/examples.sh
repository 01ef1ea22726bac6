#!/usr/bin/env bash
# The example logs (examples/studio/*.json) replay through the app as they stand, headless
# and in a window (Xvfb, with a final --screenshot), and both replays write the same files
# (every file of the project but the screenshot: guide, pattern, region, exports, the log).
#   examples.sh STUDIO_BIN EXAMPLES_DIR WORK
set -uo pipefail
bin=$1 examples=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
window=1
command -v xvfb-run > /dev/null || { echo "note: no xvfb-run, headless replays only"; window=0; }
for log in "$examples"/*.json; do
  name=$(basename "$log" .json)
  "$bin" "$work/$name.headless" --headless --replay "$log" --threads 2 > "$work/$name.headless.txt" 2>&1 ||
    { cat "$work/$name.headless.txt"; fail "$name: the headless replay failed"; }
  echo "ok: $name headless"
  [ $window = 1 ] || continue
  LP_NUM_THREADS=1 xvfb-run -a -s "-screen 0 1280x800x24" "$bin" "$work/$name.window" --replay "$log" \
    --screenshot "$work/$name.png" --quit --threads 2 > "$work/$name.window.txt" 2>&1 ||
    { cat "$work/$name.window.txt"; fail "$name: the replay in a window failed"; }
  [ -s "$work/$name.png" ] || fail "$name: no screenshot"
  diff -r "$work/$name.headless" "$work/$name.window" > "$work/$name.diff.txt" ||
    { head -20 "$work/$name.diff.txt"; fail "$name: the windowed replay wrote other files than the headless one"; }
  echo "ok: $name in a window, the same files ($(cd "$work/$name.window" && find . -type f | wc -l) files)"
done
