#!/usr/bin/env bash
# The studio's UI frame time while an optimisation runs (Issue 13): chiaro-studio under
# Xvfb and Mesa llvmpipe (LP_NUM_THREADS=1) at 1280x800, a fresh project with the built-in
# ellipse guide (512x512), an unbounded optimisation started at once (--bench-start), the
# frames of SECONDS seconds with the given tab shown; prints the figures of --frame-stats
# (work = events to swap of one frame; interval = swap to swap, the app caps at 60 frames/s).
#   bench/studio_frames.sh [BUILD=build] [SECONDS=20] [TABS="guide optimise leaves"]
set -euo pipefail
build=${1:-build}
seconds=${2:-20}
tabs=${3:-guide optimise leaves}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for tab in $tabs; do
  LP_NUM_THREADS=1 xvfb-run -a -s "-screen 0 1280x800x24" "$build/bin/chiaro-studio" "$work/$tab" --threads 2 \
    --bench-start --bench-tab "$tab" --bench-seconds "$seconds" --frame-stats "$work/$tab.json"
  /usr/bin/python3 - "$tab" "$work/$tab.json" << 'PY'
import json, sys
s = json.load(open(sys.argv[2]))
print(f"tab {sys.argv[1]:9s} frames {s['running_frames']:5d}  work median {s['work_median_ms']:6.2f} ms  p99 {s['work_p99_ms']:6.2f} ms"
      f"  interval median {s['interval_median_ms']:6.2f} ms  p99 {s['interval_p99_ms']:6.2f} ms  max {s['interval_max_ms']:6.1f} ms"
      f"  optimiser {s['iterations_per_s']:.0f} it/s"
      f"  (refresh {s['refresh_median_ms']:.2f} ms, ImGui {s['build_median_ms']:.2f} ms)")
PY
done
