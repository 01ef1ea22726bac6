# tests/studio/common.sh: what the studio's window tests share. A test sets `bin` (the
# chiaro-studio binary) and `work` (its scratch folder) and sources this file:
#   bin=$1 work=$2
#   source "$(dirname "$0")/common.sh"
# It exits 77 (ctest's SKIP_RETURN_CODE) when xvfb-run is missing, empties $work, and defines:
#   fail MSG...               prints FAIL: MSG and exits 1
#   window ARGS...            chiaro-studio ARGS in a 1280x800 Xvfb screen (software GL on one
#                             thread, a 120-s timeout), output in $work/out.txt; a failure
#                             prints that output and fails the test
#   disc_project DIR N [ACTION...]
#                             a saved 256x256 project in DIR: a white guide with a dark soft
#                             disc, optimised for N iterations, then the JSON ACTIONs

fail() { echo "FAIL: $*"; exit 1; }

if ! command -v xvfb-run > /dev/null; then
  echo "SKIP: xvfb-run not found (make setup installs xvfb)"
  exit 77
fi
rm -rf "$work"
mkdir -p "$work"

window() {
  LP_NUM_THREADS=1 timeout 120 xvfb-run -a -s "-screen 0 1280x800x24" "$bin" "$@" > "$work/out.txt" 2>&1 ||
    { cat "$work/out.txt"; fail "chiaro-studio failed on: $*"; }
}

disc_project() {
  local dir=$1 iterations=$2
  shift 2
  {
    echo '[{"do": "new", "width": 256, "height": 256, "value": 1.0},'
    echo ' {"do": "stroke", "points": [[128, 128]], "size": 170, "softness": 0.5, "value": 0.0},'
    echo " {\"do\": \"set\", \"key\": \"pattern.max_iterations\", \"value\": $iterations},"
    echo ' {"do": "start"}, {"do": "wait"},'
    for a in "$@"; do echo " $a,"; done
    echo ' {"do": "save"}]'
  } > "$work/make.json"
  "$bin" "$dir" --headless --replay "$work/make.json" --threads 2 || fail "could not make the project $dir"
}
