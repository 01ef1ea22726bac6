#!/bin/sh
# Issue 17 — soft objective vs sharp-then-soften (bench/RESULTS.md "Issue 17 — soft objective").
# Usage: bench/soft_objective.sh CHIARO DATA_DIR OUT_DIR [ROUNDS] [T1 T2 T3]
# For every guide and round, A then B: the soft objective for T3 s (its log gives soft z at
# T1, T2, T3 and the iterations/s), then the sharp objective for T1, T2 and T3 s, each
# softened by the same [soften] (a zero-iteration `--continue --objective soft --target-z 1`
# records the pattern's soft z, the integer-kernel z that equals soften's within 1e-5).
# 512x512, K = 12, 2 threads, examples/soften.toml's two layers.
set -eu
CHIARO=$1; DATA=$2; OUT=$3; ROUNDS=${4:-2}; T1=${5:-1}; T2=${6:-5}; T3=${7:-20}
CFG=$(dirname "$0")/../examples/soften.toml
mkdir -p "$OUT"
z_of() { sed -n 's/.*"z": \([0-9.e-]*\).*/\1/p' "$1" | head -1; }
at() {  # soft z of the log row with the largest elapsed_s <= $2
  awk -F, -v t="$2" 'NR > 1 && $2 <= t { z = $3 } END { print z }' "$1"
}
rate() { awk -F, 'NR > 1 { n = $1; e = $2 } END { printf "%.1f", n / e }' "$1"; }
echo "guide,round,objective,z_t1,z_t2,z_t3,iterations_per_s,instances,load1"
for g in builtin:ellipse "$DATA/images/skimage_phantom.png" "$DATA/images/skimage_moon.png" "$DATA/images/opencv_pic1.png"; do
  name=$(basename "$g" .png)
  for r in $(seq 1 "$ROUNDS"); do
    b="$OUT/$name.$r"
    load=$(cut -d' ' -f1 /proc/loadavg)  # the 1-minute load average as each objective starts
    "$CHIARO" pattern --guide "$g" --objective soft --config "$CFG" --size 512x512 --threads 2 --time-limit "$T3" \
      --max-iterations 0 -q --log "$b.soft.csv" -o "$b.soft.json"
    echo "$name,$r,soft,$(at "$b.soft.csv" "$T1"),$(at "$b.soft.csv" "$T2"),$(at "$b.soft.csv" "$T3"),$(rate "$b.soft.csv"),$(tail -1 "$b.soft.csv" | cut -d, -f7),$load"
    load=$(cut -d' ' -f1 /proc/loadavg)
    zs=""
    for t in "$T1" "$T2" "$T3"; do
      "$CHIARO" pattern --guide "$g" --config "$CFG" --size 512x512 --threads 2 --time-limit "$t" --max-iterations 0 -q \
        --log "$b.sharp$t.csv" -o "$b.sharp$t.json"
      "$CHIARO" pattern --guide "$g" --continue "$b.sharp$t.json" --objective soft --config "$CFG" --threads 2 \
        --max-iterations 0 --target-z 1 -q -o "$b.sharp$t.soft.json"
      zs="$zs,$(z_of "$b.sharp$t.soft.json")"
    done
    echo "$name,$r,sharp+soften$zs,$(rate "$b.sharp$T3.csv"),$(tail -1 "$b.sharp$T3.csv" | cut -d, -f7),$load"
  done
done
