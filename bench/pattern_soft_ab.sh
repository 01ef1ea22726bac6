#!/bin/sh
# Issue 17 (second pass): two chiaro builds A and B alternated (A B A B ...) on the soft
# objective, soft z at T1 and T2 s and iterations/s, with the load average at each run.
# Usage: bench/pattern_soft_ab.sh CHIARO_A CHIARO_B DATA_DIR OUT_DIR [ROUNDS] [T1 T2]
# 512x512, K = 12, 2 threads, examples/soften.toml's two layers.
set -eu
A=$1; B=$2; DATA=$3; OUT=$4; ROUNDS=${5:-2}; T1=${6:-1}; T2=${7:-5}
CFG=$(dirname "$0")/../examples/soften.toml
mkdir -p "$OUT"
at() { awk -F, -v t="$2" 'NR > 1 && $2 <= t { z = $3 } END { print z }' "$1"; }
rate() { awk -F, 'NR > 1 { n = $1; e = $2 } END { printf "%.1f", n / e }' "$1"; }
echo "guide,round,build,z_t1,z_t2,iterations_per_s,load1"
for g in builtin:ellipse "$DATA/images/skimage_phantom.png" "$DATA/images/skimage_moon.png" "$DATA/images/opencv_pic1.png"; do
  name=$(basename "$g" .png)
  for r in $(seq 1 "$ROUNDS"); do
    for build in A B; do
      if [ $build = A ]; then bin=$A; else bin=$B; fi
      load=$(cut -d' ' -f1 /proc/loadavg)
      "$bin" pattern --guide "$g" --objective soft --config "$CFG" --size 512x512 --threads 2 --time-limit "$T2" \
        --max-iterations 0 -q --log "$OUT/$name.$r.$build.csv" -o "$OUT/$name.$r.$build.json"
      echo "$name,$r,$build,$(at "$OUT/$name.$r.$build.csv" "$T1"),$(at "$OUT/$name.$r.$build.csv" "$T2"),$(rate "$OUT/$name.$r.$build.csv"),$load"
    done
  done
done
