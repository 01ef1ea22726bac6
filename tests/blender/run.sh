#!/usr/bin/env bash
# make check-blender: each tests/blender/test_*.py in its own headless Blender, the add-on
# installed from BUILD/chiaro_blender.zip into a temporary user scripts folder (the user's
# own Blender configuration is not touched). Figures go to OUT/figures.txt.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "${1:-build}" && pwd)"
out="${CHIARO_BLENDER_OUT:-$(mktemp -d /tmp/chiaro-blender.XXXXXX)}"
mkdir -p "$out"
grep -q '^CMAKE_BUILD_TYPE:STRING=Release$' "$build/CMakeCache.txt" || { echo "check-blender: $build is not a Release build" >&2; exit 2; }
[ -f "$build/chiaro_blender.zip" ] || { echo "check-blender: no $build/chiaro_blender.zip (make blender-addon)" >&2; exit 2; }
export BLENDER_USER_SCRIPTS="$out/user_scripts"
export CHIARO_CLI="$build/bin/chiaro"
rm -f "$out/figures.txt"
fail=0
for t in "$here"/test_*.py; do
  name="$(basename "$t" .py)"
  SECONDS=0
  rm -f "$out/$name/figures.txt"
  if timeout 300 blender -b -noaudio --factory-startup --python-exit-code 1 -P "$t" -- "$build" "$out/$name" \
      > "$out/$name.log" 2>&1; then
    printf 'check-blender: %-22s ok   (%d s)\n' "$name" "$SECONDS"
  else
    printf 'check-blender: %-22s FAILED (log: %s)\n' "$name" "$out/$name.log"
    grep -v '^Fra:' "$out/$name.log" | tail -20
    fail=1
  fi
  cat "$out/$name/figures.txt" 2>/dev/null >> "$out/figures.txt" || true
done
# The modal operators with the UI (Xvfb): Light View invoked (done within 5 s), Optimise invoked, its preview in the image editor,
# Esc simulated after a few seconds; the pattern so far must be kept; a second Optimise on the
# same Sun while it runs is refused (second_run.txt); Ctrl-Z after Esc returns the saved
# file's pattern of 150 iterations (undo.txt). Also takes the panels'
# screenshots (docs/img/blender_*.png come from `make blender-screenshots`, the same script).
SECONDS=0
export BLENDER_USER_CONFIG="$out/user_config"
ui="$out/ui"
if blender -b --factory-startup -noaudio --python-exit-code 1 -P "$here/../../blender/screenshots.py" -- setup "$build" "$out/ui.blend" \
     > "$out/ui_setup.log" 2>&1 &&
   timeout 240 xvfb-run -a -s "-screen 0 1500x1500x24" blender "$out/ui.blend" --enable-event-simulate -noaudio \
     -P "$here/../../blender/screenshots.py" -- shoot "$build" "$ui" > "$out/ui.log" 2>&1 &&
   read -r done_it max_it < "$ui/modal_esc.txt" && [ "$done_it" -gt 0 ] && [ "$done_it" -lt "$max_it" ] &&
   grep -qi "^refused: .*already optimising 'sun'" "$ui/second_run.txt" &&
   grep -q "^{'RUNNING_MODAL'} finished" "$ui/light_view.txt" &&
   read -r esc_it undo_it undo_changed < "$ui/undo.txt" && [ "$undo_it" -eq 150 ] && [ "$undo_changed" -eq 1 ] &&
   [ -s "$ui/blender_sun_panel.png" ] && [ -s "$ui/blender_optimise.png" ]; then
  printf 'check-blender: %-22s ok   (%d s; Esc kept a pattern of %d iterations; a second run refused; undone)\n' "modal_ui" "$SECONDS" "$done_it"
  echo "modal_esc_iterations $done_it" >> "$out/figures.txt"
else
  printf 'check-blender: %-22s FAILED (logs: %s, %s)\n' "modal_ui" "$out/ui_setup.log" "$out/ui.log"
  grep -v '^Fra:' "$out/ui.log" 2>/dev/null | tail -20
  fail=1
fi
[ -f "$out/figures.txt" ] && sed 's/^/check-blender: figure /' "$out/figures.txt"
exit $fail
