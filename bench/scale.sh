#!/usr/bin/env bash
# The scaling table of Issue 26 ("Any size"): for each size S, the whole process of
#   pattern   chiaro pattern --guide phantom --size SxS --time-limit T --max-iterations 0 (T = 10 s)
#   soften    chiaro soften  PATTERN -o soft.png                          (the mask at SxS)
#   animate   chiaro animate PATTERN --frames 1-F -o anim/mask.####.png   (F = 24, 8-bit PNG at SxS)
#   render    chiaro render examples/scene.toml (sun.mask = soft.png) --size 1920x1080 / 3840x2160 --spp 1
#   zat       each size's pattern evaluated at ZxZ (--z-size, default 4096): the pattern file
#             with its size set to ZxZ, continued for no iteration (--time-limit 0.001
#             --max-iterations 0: the first iteration is abandoned, the file records the z of
#             its instances on the guide at ZxZ); after the pattern stage of every size and Z
# with wall time, peak RSS (/usr/bin/time -v "Maximum resident set size"), and for pattern
# its iterations, instances, the CLI's own split (start-up, set-up, run(), writing) and the
# library's memory estimate (pattern/memory.h). One line per run, tab-separated, then a
# Markdown table of the same figures on stdout.
#
#   bench/scale.sh [--short] [--sizes "512 1024 2048 4096 8192"] [--build build] [--data ../shared/data]
#                  [--threads 2] [--work DIR] [--stages "pattern soften animate render zat"] [--z-size 4096]
# --short: 2-s pattern runs and 4 animation frames (to try the script quickly).
set -euo pipefail
sizes="512 1024 2048 4096 8192"
build=build
data=../shared/data
threads=2
limit=10
frames=24
stages="pattern soften animate render"
work=""
zsize=4096
while [ $# -gt 0 ]; do
  case "$1" in
    --short) limit=2; frames=4 ;;
    --sizes) sizes=$2; shift ;;
    --build) build=$2; shift ;;
    --data) data=$2; shift ;;
    --threads) threads=$2; shift ;;
    --work) work=$2; shift ;;
    --stages) stages=$2; shift ;;
    --z-size) zsize=$2; shift ;;
    *) echo "scale.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
chiaro=$(realpath "$build/bin/chiaro")
guide=$(realpath "$data/images/skimage_phantom.png")
scene=$(realpath examples/scene.toml)
if [ -z "$work" ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
rows="$work/rows.tsv"
: > "$rows"

# run LABEL SIZE CMD...: runs CMD under /usr/bin/time -v; appends "label size wall cpu rss_mb extra...".
run() {
  local label=$1 size=$2
  shift 2
  local log="$work/$label.$size.log"
  /usr/bin/time -v "$@" > "$log.out" 2> "$log"
  local wall rss cpu
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, t, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + t[i]; print s}' "$log")
  rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.0f", $2 / 1024}' "$log")
  # CPU (user + sys): the steadier figure on a shared machine.
  cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {printf "%.2f", s}' "$log")
  local extra=""
  if [ "$label" = pattern ]; then
    # "pattern: done in 10.01s (123 iterations, z=0.0863, 3595 instances, stopped by time_limit)"
    # "pattern: start-up 0.03s, set-up 0.62s (...), run 10.01s, writing 0.12s; 10.8s in all; memory estimate 22.2 MB"
    extra=$(/usr/bin/python3 - "$log" << 'PY'
import re, sys
t = open(sys.argv[1]).read()
done = re.search(r"pattern: done in \S+ \((\d+) iterations, z=(\S+), (\d+) instances", t)
split = re.search(r"start-up (\S+)s, set-up (\S+)s .*run (\S+)s, writing (\S+)s; .*memory estimate (.+)", t)
print("\t".join([done.group(1), done.group(3), done.group(2).rstrip(","), *split.groups()]) if done and split else "?")
PY
)
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$label" "$size" "$wall" "$cpu" "$rss" "$extra" | tee -a "$rows" >&2
}

# zat SIZE: z of $work/SIZE/p.json on the guide at zsize x zsize (see the header).
zat() {
  local s=$1 dir="$work/$1"
  /usr/bin/python3 - "$dir/p.json" "$dir/at$zsize.json" "$zsize" << 'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["parameters"]["width"] = p["parameters"]["height"] = int(sys.argv[3])
p["size"] = {"width": int(sys.argv[3]), "height": int(sys.argv[3])}
json.dump(p, open(sys.argv[2], "w"))
PY
  "$chiaro" pattern --continue "$dir/at$zsize.json" --max-iterations 0 --time-limit 0.001 --threads "$threads" -q \
    --no-timing -o "$dir/z$zsize.json"
  local z own
  z=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["result"]["z"])' "$dir/z$zsize.json")
  own=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["result"]["z"])' "$dir/p.json")
  printf 'z at %s\t%s\t%s\t(z at its own size %s)\n' "$zsize" "$s" "$z" "$own" | tee -a "$work/zat.tsv" >&2
}

for s in $sizes; do
  dir="$work/$s"
  mkdir -p "$dir/anim"
  for stage in $stages; do
    case "$stage" in
      pattern)
        run pattern "$s" "$chiaro" pattern --guide "$guide" --size "${s}x$s" --time-limit "$limit" --max-iterations 0 \
          --threads "$threads" -o "$dir/p.json" --mask "$dir/m.png" ;;
      soften)
        run soften "$s" "$chiaro" soften "$dir/p.json" --threads "$threads" -o "$dir/soft.png" ;;
      animate)
        run animate "$s" "$chiaro" animate "$dir/p.json" --frames "1-$frames" --threads "$threads" --overwrite -q \
          -o "$dir/anim/mask.####.png" ;;
      render)
        # examples/scene.toml lit through this size's soft mask.
        sed "s|^mask = .*|mask = \"$dir/soft.png\"|" "$scene" > "$dir/scene.toml"
        for r in 1920x1080 3840x2160; do
          run "render-$r" "$s" "$chiaro" render "$dir/scene.toml" --size "$r" --spp 1 --threads "$threads" \
            -q -o "$dir/r_$r.png"
        done ;;
      zat) ;;  # after every size's pattern
    esac
  done
done

case " $stages " in
  *" zat "*)
    : > "$work/zat.tsv"
    for s in $sizes; do zat "$s"; done
    [ -f "$work/$zsize/p.json" ] || echo "scale.sh: zat needs a pattern at $zsize (put $zsize in --sizes)" >&2 ;;
esac

/usr/bin/python3 - "$rows" "$frames" << 'PY'
import sys
rows = [line.rstrip("\n").split("\t") for line in open(sys.argv[1]) if line.strip()]
frames = int(sys.argv[2])
rows = [r for r in rows if r[0] != "z at"]
print("| stage | size | wall s | CPU s | max RSS MB | iterations | instances | z | start-up s | set-up s | run() s | writing s | estimate | wall per pixel µs | CPU per pixel µs | frames/s |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    label, size, wall, cpu, rss = r[:5]
    extra = [x for x in r[5:] if x not in ("", "?")]
    px = int(size) ** 2
    if label.startswith("render-"):
        w, h = label[len("render-"):].split("x")
        px = int(w) * int(h)
    cols = extra + [""] * (8 - len(extra))
    n = frames if label == "animate" else 1
    per_px = float(wall) / px * 1e6 / n
    cpu_px = float(cpu) / px * 1e6 / n
    fps = f"{frames / float(wall):.2f}" if label == "animate" else ""
    print(f"| {label} | {size}² | {float(wall):.2f} | {float(cpu):.2f} | {rss} | " + " | ".join(cols[:8]) +
          f" | {per_px:.4f} | {cpu_px:.4f} | {fps} |")
PY
