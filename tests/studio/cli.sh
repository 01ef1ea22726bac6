#!/usr/bin/env bash
# chiaro-studio's command line: --help, flags that need each other, a missing log, a
# "screenshot" action without a window, and a headless replay that paints and saves.
#   cli.sh STUDIO_BIN WORK
set -uo pipefail
bin=$1 work=$2
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
expect() {  # expect RC PATTERN -- command...
  local want=$1 pattern=$2
  shift 3
  "$@" > "$work/out.txt" 2>&1
  local rc=$?
  [ $rc -eq "$want" ] || { cat "$work/out.txt"; fail "$* exited with $rc, not $want"; }
  grep -q -- "$pattern" "$work/out.txt" || { cat "$work/out.txt"; fail "$* did not print '$pattern'"; }
}
expect 0 "--replay" -- "$bin" --help
expect 0 "--headless" -- "$bin" --help
expect 2 "needs --replay" -- "$bin" "$work/p0" --headless
"$bin" "$work/p0" --threads -1 --headless --replay x.json > "$work/out.txt" 2>&1 && fail "--threads -1 was accepted"
grep -q -- "--threads" "$work/out.txt" || { cat "$work/out.txt"; fail "--threads -1: no message naming --threads"; }
[ ! -e "$work/p0" ] || fail "a refused command line made the project folder"
echo '[{"do": "screenshot", "path": "x.png"}]' > "$work/shot.json"
expect 2 "needs a window" -- "$bin" "$work/p1" --headless --replay "$work/shot.json"
expect 2 "missing.json" -- "$bin" "$work/p2" --headless --replay "$work/missing.json"
cat > "$work/paint.json" << 'LOG'
[{"do": "new", "width": 32, "height": 32, "value": 0},
 {"do": "stroke", "points": [[4, 16], [28, 16]], "size": 6, "softness": 0, "value": 1},
 {"do": "save"}]
LOG
"$bin" "$work/p3" --headless --replay "$work/paint.json" || fail "the headless paint replay failed"
[ -f "$work/p3/guide.png" ] || fail "no guide.png after save"
[ -f "$work/p3/actions.json" ] || fail "no action log"
echo "ok"
