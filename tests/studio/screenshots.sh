#!/usr/bin/env bash
# Screenshot regression test of chiaro-studio: replays LOG into a fresh project under a
# virtual display (Xvfb, Mesa llvmpipe on one thread), then compares each screenshot the
# log took (PROJECT/shots/NAME.png) with tests/studio/ref/NAME.png using OpenImageIO's
# idiff. On a failure, the actual, reference and difference images are left in
# WORK/failed/ and their paths printed.
#   screenshots.sh STUDIO_BIN LOG REF_DIR WORK NAME...
# Exit 77 (ctest SKIP_RETURN_CODE) when xvfb-run or idiff is missing.
# CHIARO_UPDATE_REFS=1 copies the actual screenshots over the references instead.
set -uo pipefail
bin=$1 log=$2 ref=$3 work=$4
shift 4
for tool in xvfb-run idiff; do
  if ! command -v "$tool" > /dev/null; then
    echo "SKIP: $tool not found (make setup installs xvfb and openimageio-tools)"
    exit 77
  fi
done
# Thresholds (idiff): a pixel fails above 0.02 (of 1), at most 0.1 % may fail, none by more
# than 0.25: llvmpipe draws the same pixels on every machine; the slack is for Mesa updates.
FAIL=0.02 FAILPERCENT=0.1 HARDFAIL=0.25
rm -rf "$work"
mkdir -p "$work"
project=$work/project
export LP_NUM_THREADS=1
xvfb-run -a -s "-screen 0 1280x800x24" "$bin" "$project" --replay "$log" --quit --threads 2 > "$work/out.txt" 2>&1
rc=$?
cat "$work/out.txt"
if [ $rc -ne 0 ]; then
  echo "FAIL: chiaro-studio exited with $rc"
  exit 1
fi
status=0
for name in "$@"; do
  actual=$project/shots/$name.png
  expected=$ref/$name.png
  if [ ! -f "$actual" ]; then
    echo "FAIL: the replay wrote no $actual"
    status=1
    continue
  fi
  if [ "${CHIARO_UPDATE_REFS:-0}" = 1 ]; then
    cp "$actual" "$expected"
    echo "updated $expected"
    continue
  fi
  idiff -fail $FAIL -failpercent $FAILPERCENT -hardfail $HARDFAIL "$expected" "$actual" > "$work/$name.idiff.txt" 2>&1
  irc=$?
  if [ $irc -le 1 ]; then  # 0 = same, 1 = within the thresholds (warning)
    echo "ok: $name ($(grep -m1 -E 'PASS|WARNING' "$work/$name.idiff.txt" || echo same))"
  else
    mkdir -p "$work/failed"
    cp "$actual" "$work/failed/$name.actual.png"
    cp "$expected" "$work/failed/$name.reference.png" 2> /dev/null
    idiff -o "$work/failed/$name.diff.png" -abs -scale 4 "$expected" "$actual" > /dev/null 2>&1
    cat "$work/$name.idiff.txt"
    echo "FAIL: $name differs from $expected (idiff exit $irc); see"
    echo "  actual:     $work/failed/$name.actual.png"
    echo "  reference:  $work/failed/$name.reference.png"
    echo "  difference: $work/failed/$name.diff.png (x4)"
    status=1
  fi
done
exit $status
