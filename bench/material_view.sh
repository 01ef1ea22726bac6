#!/usr/bin/env bash
# The material workspace's figures (Issue 14): bench/material_view_bench.cpp under Xvfb and
# Mesa llvmpipe, the context on 2 threads, one 1280x800 view. llvmpipe's rasteriser threads:
# LP_NUM_THREADS from the environment, else llvmpipe's default (one per core, what a user of
# the studio gets); LP_NUM_THREADS=1 gives the figures of the first runs (bench/RESULTS.md).
#  - the lion scene: two copies of ../shared/data/meshes/odedstein_lionstatue.obj (126,676
#    triangles) on a ground plane, lion0 with the interpolative material (bench/lions.toml's
#    layout);
#  - a 1M-triangle mesh: the lion subdivided twice (bench/subdivide_obj.py, 1,013,408
#    triangles), interpolative, alone on the ground.
#   bench/material_view.sh [BUILD=build] [DATA=../shared/data]
set -euo pipefail
build=${1:-build}
data=$(cd "${2:-../shared/data}" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
lion=$data/meshes/odedstein_lionstatue.obj
common='[render]
size = [1280, 800]
spp = 1
[sun]
direction = [-0.45, 1.0, 0.35]
[ambient]
colour = [0.05, 0.05, 0.05]
[[object]]
name = "ground"
primitive = "plane"
scale = [40, 1, 40]
material = { albedo = "#9e968a" }
[[camera]]
name = "main"
position = [0.0, 1.6, 4.2]
look_at = [0.0, 0.8, -0.2]
fov = 40'
cat > "$work/lions.toml" << EOF2
$common
[[object]]
name = "lion0"
mesh = "$lion"
translate = [-0.6, 0, 0]
material = { type = "interpolative", curve = "smooth" }
[[object]]
name = "lion1"
mesh = "$lion"
translate = [0.6, 0, 0]
material = { albedo = [0.6, 0.55, 0.5] }
EOF2
[[ "${SCENES:-lion_1m}" == *lion_1m* ]] && /usr/bin/python3 "$(dirname "$0")/subdivide_obj.py" "$lion" "$work/lion_1m.obj" 2
cat > "$work/lion_1m.toml" << EOF2
$common
[[object]]
name = "lion"
mesh = "$work/lion_1m.obj"
material = { type = "interpolative", curve = "smooth" }
EOF2
for s in ${SCENES:-lions:lion0 lion_1m:lion}; do
  echo "== ${s%%:*}"
  xvfb-run -a -s "-screen 0 1280x800x24" "$build/bin/material_view_bench" "$work/${s%%:*}.toml" "${s##*:}" 1280 800 60
done
