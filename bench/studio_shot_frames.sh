#!/usr/bin/env bash
# The Shot tab's live lit shot while the optimiser runs (issue 27): a project with the
# built-in scene's camera at 960x540 (shot_open, shot_render, a painting; guide 512x512,
# made headless), then chiaro-studio under Xvfb and Mesa llvmpipe (LP_NUM_THREADS=1) at
# 1280x800 on the Shot tab with an unbounded optimisation started at once (--bench-start)
# for SECONDS seconds; prints the --frame-stats figures and the masks re-lit per second
# (work = events to swap of one frame; interval = swap to swap; the app caps at 60 frames/s).
#   bench/studio_shot_frames.sh [BUILD=build] [SECONDS=20]
set -euo pipefail
build=${1:-build}
seconds=${2:-20}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/make.json" << 'JSON'
[
  {"do": "new", "width": 512, "height": 512, "value": 0.5},
  {"do": "shot_open", "scene": "", "camera": "main", "size": [960, 540]},
  {"do": "shot_render"},
  {"do": "shot_fill", "value": 0},
  {"do": "shot_stroke", "points": [[180, 360], [780, 360]], "size": 120, "softness": 0.4, "value": 1},
  {"do": "save"}
]
JSON
t0=$(date +%s.%N)
"$build/bin/chiaro-studio" "$work/p" --headless --replay "$work/make.json" --threads 2
t1=$(date +%s.%N)
echo "made the project (pull-backs and the 960x540 render, built-in scene): $(echo "$t1 - $t0" | bc) s"
LP_NUM_THREADS=1 xvfb-run -a -s "-screen 0 1280x800x24" "$build/bin/chiaro-studio" "$work/p" --threads 2 \
  --bench-start --bench-tab shot --bench-seconds "$seconds" --frame-stats "$work/shot.json"
/usr/bin/python3 - "$work/shot.json" "$seconds" << 'PY'
import json, sys
s = json.load(open(sys.argv[1]))
secs = float(sys.argv[2])
print(f"tab shot (960x540) frames {s['running_frames']:5d}  work median {s['work_median_ms']:6.2f} ms  p99 {s['work_p99_ms']:6.2f} ms"
      f"  interval median {s['interval_median_ms']:6.2f} ms ({1000.0 / max(1e-9, s['interval_median_ms']):.1f} frames/s)"
      f"  p99 {s['interval_p99_ms']:6.2f} ms  max {s['interval_max_ms']:6.1f} ms"
      f"  masks re-lit {s['shot_mask_uploads']} ({s['shot_mask_uploads'] / secs:.1f}/s)"
      f"  optimiser {s['iterations_per_s']:.0f} it/s"
      f"  (refresh {s['refresh_median_ms']:.2f} ms, ImGui {s['build_median_ms']:.2f} ms)")
PY
