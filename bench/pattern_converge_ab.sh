#!/bin/sh
# Issue 17, third pass — convergence of the sharp objective, build A against build B
# (bench/RESULTS.md "Issue 17, third pass"). Usage:
#   bench/pattern_converge_ab.sh CHIARO_A CHIARO_B DATA_DIR OUT_DIR [ROUNDS] [T1 T2 T3]
# For every guide and round, A then B (alternating): one sharp run of T3 s at 512x512,
# K = 12, 2 threads, default [pattern], the built-in leaf; its log gives z at T1, T2, T3
# (the log row with the largest elapsed_s <= t) and the iterations/s. Prints CSV with the
# 1-minute load average as each run starts.
set -eu
A=$1; B=$2; DATA=$3; OUT=$4; ROUNDS=${5:-2}; T1=${6:-1}; T2=${7:-5}; T3=${8:-20}
mkdir -p "$OUT"
at() { awk -F, -v t="$2" 'NR > 1 && $2 <= t { z = $3 } END { print z }' "$1"; }
rate() { awk -F, 'NR > 1 { n = $1; e = $2 } END { printf "%.1f", n / e }' "$1"; }
echo "guide,round,build,z_t1,z_t2,z_t3,iterations_per_s,instances,load1"
for g in "$DATA/images/opencv_pic1.png" builtin:ellipse "$DATA/images/skimage_phantom.png" "$DATA/images/skimage_moon.png"; do
  name=$(basename "$g" .png)
  for r in $(seq 1 "$ROUNDS"); do
    for build in A B; do
      if [ "$build" = A ]; then c=$A; else c=$B; fi
      log="$OUT/$name.$r.$build.csv"
      load=$(cut -d' ' -f1 /proc/loadavg)
      "$c" pattern --guide "$g" --size 512x512 --candidates 12 --threads 2 --time-limit "$T3" --max-iterations 0 -q \
        --log "$log" -o "$OUT/$name.$r.$build.json"
      echo "$name,$r,$build,$(at "$log" "$T1"),$(at "$log" "$T2"),$(at "$log" "$T3"),$(rate "$log"),$(tail -1 "$log" | cut -d, -f7),$load"
    done
  done
done
