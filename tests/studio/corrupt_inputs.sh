#!/usr/bin/env bash
# A corrupt guide or pattern opened in the studio shows an error and changes nothing:
#  1. `load_guide` of a truncated PNG (headless replay, then under Xvfb when there is one):
#     the message names the file and guide.png, pattern.json, chiaro.toml keep their bytes;
#  2. a project whose pattern.json is truncated: chiaro-studio exits non-zero naming
#     pattern.json, and writes nothing into the project.
#   corrupt_inputs.sh STUDIO_BIN WORK
set -uo pipefail
bin=$1 work=$2
rm -rf "$work"
mkdir -p "$work"
project=$work/project
fail() { echo "FAIL: $*"; exit 1; }
sums() { (cd "$project" && md5sum chiaro.toml guide.png pattern.json 2>&1); }

cat > "$work/make.json" << 'LOG'
[{"do": "new", "width": 64, "height": 64, "value": 0.5},
 {"do": "stroke", "points": [[10, 10], [50, 40]], "size": 12, "softness": 0.3, "value": 1},
 {"do": "set", "key": "pattern.max_iterations", "value": 5},
 {"do": "start", "fresh": true},
 {"do": "wait"},
 {"do": "save"}]
LOG
"$bin" "$project" --headless --replay "$work/make.json" --threads 2 || fail "could not make the project"
sums > "$work/before.txt"
grep -q "No such file" "$work/before.txt" && fail "the project lacks a file: $(cat "$work/before.txt")"

# 1. a truncated PNG as the guide
head -c 200 "$project/guide.png" > "$project/broken.png"
cat > "$work/load.json" << 'LOG'
[{"do": "load_guide", "path": "broken.png"},
 {"do": "save"}]
LOG
"$bin" "$project" --headless --replay "$work/load.json" --quit --threads 2 > "$work/load.txt" 2>&1
rc=$?
echo "headless load_guide of a truncated PNG: exit $rc"
cat "$work/load.txt"
[ $rc -ne 0 ] || fail "a replay whose load_guide failed exited 0"
grep -q "broken.png" "$work/load.txt" || fail "no message naming broken.png"
sums | diff "$work/before.txt" - || fail "a failed load_guide changed the project's files"
if command -v xvfb-run > /dev/null; then
  LP_NUM_THREADS=1 xvfb-run -a -s "-screen 0 1280x800x24" "$bin" "$project" --replay "$work/load.json" --quit \
    --threads 2 > "$work/load_window.txt" 2>&1
  rc=$?
  echo "windowed load_guide of a truncated PNG: exit $rc"
  cat "$work/load_window.txt"
  [ $rc -ne 0 ] || fail "a replay whose load_guide failed exited 0 (window)"
  grep -q "broken.png" "$work/load_window.txt" || fail "no message naming broken.png (window)"
  sums | diff "$work/before.txt" - || fail "a failed load_guide changed the project's files (window)"
fi

# 2. a truncated pattern.json
head -c 100 "$project/pattern.json" > "$work/pattern.json.cut"
cp "$work/pattern.json.cut" "$project/pattern.json"
sums > "$work/before2.txt"
ls -l --time-style=+%s.%N "$project" > "$work/ls_before.txt"
echo '[{"do": "fill", "value": 1}, {"do": "save"}]' > "$work/edit.json"
"$bin" "$project" --headless --replay "$work/edit.json" --quit --threads 2 > "$work/pattern.txt" 2>&1
rc=$?
echo "a project with a truncated pattern.json: exit $rc"
cat "$work/pattern.txt"
[ $rc -ne 0 ] || fail "chiaro-studio accepted a truncated pattern.json"
grep -q "pattern.json" "$work/pattern.txt" || fail "the message does not name pattern.json"
sums | diff "$work/before2.txt" - || fail "opening a corrupt project changed its files"
ls -l --time-style=+%s.%N "$project" | diff "$work/ls_before.txt" - || fail "opening a corrupt project wrote into it"
echo "ok"
