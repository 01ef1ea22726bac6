#!/usr/bin/env bash
# Issue 26: the pattern command's whole process at large sizes, two binaries alternated
# (A B A B ...) on the same machine: for each size S (with its time limit T)
#   chiaro pattern --guide phantom --size SxS --time-limit T --max-iterations 0 --threads 2
#                  -o p.json --mask m.png --log log.csv
# under /usr/bin/time -v. One line per run, tab-separated: binary, size, limit, wall s, CPU s
# (user + sys), max RSS MB, iterations, instances, z, the CLI's split (start-up, set-up,
# guide and shapes, optimiser, run(), writing) and the hand-over: the seconds between the
# last iteration before 80 % of T (the coarse stage's end) and the first after it (the
# full-size set-up and the first full-size iteration), from the log.
#
#   bench/pattern_setup_ab.sh [--a build_a] [--b build_b] [--rounds 2] [--sizes "4096:10 8192:20"]
#                             [--data ../shared/data] [--threads 2] [--work DIR]
set -euo pipefail
a=/work/main/build
b=build
rounds=2
sizes="4096:10 8192:20"
data=../shared/data
threads=2
work=""
while [ $# -gt 0 ]; do
  case "$1" in
    --a) a=$2; shift ;;
    --b) b=$2; shift ;;
    --rounds) rounds=$2; shift ;;
    --sizes) sizes=$2; shift ;;
    --data) data=$2; shift ;;
    --threads) threads=$2; shift ;;
    --work) work=$2; shift ;;
    *) echo "pattern_setup_ab.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
guide=$(realpath "$data/images/skimage_phantom.png")
if [ -z "$work" ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
printf 'bin\tsize\tlimit\twall\tcpu\trss_mb\titerations\tinstances\tz\tstart-up\tset-up\tguide\toptimiser\trun\twriting\thand-over\n'
for st in $sizes; do
  s=${st%%:*} t=${st##*:}
  for r in $(seq 1 "$rounds"); do
    for which in A B; do
      bin=$a
      [ "$which" = B ] && bin=$b
      log="$work/$which$r.$s"
      /usr/bin/time -v "$bin/bin/chiaro" pattern --guide "$guide" --size "${s}x$s" --time-limit "$t" --max-iterations 0 \
        --threads "$threads" -o "$log.json" --mask "$log.png" --log "$log.csv" > "$log.out" 2> "$log.err"
      /usr/bin/python3 - "$log.err" "$log.csv" "$which$r" "$s" "$t" << 'PY'
import csv, re, sys
err, log, name, size, limit = sys.argv[1:]
t = open(err).read()
wall = re.search(r"Elapsed \(wall clock\).*: (\S+)", t).group(1).split(":")
w = 0.0
for part in wall:
    w = w * 60 + float(part)
cpu = sum(float(x) for x in re.findall(r"(?:User|System) time \(seconds\): (\S+)", t))
rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1)) / 1024
done = re.search(r"\((\d+) iterations, z=(\S+), (\d+) instances", t)
split = re.search(r"start-up (\S+)s, set-up (\S+)s \(guide and shapes (\S+)s, optimiser (\S+)s\), run (\S+)s, writing (\S+)s", t)
rows = list(csv.DictReader(open(log)))
handover = "?"
for prev, row in zip(rows, rows[1:]):
    if float(prev["elapsed_s"]) < 0.8 * float(limit) <= float(row["elapsed_s"]):
        handover = "%.2f" % (float(row["elapsed_s"]) - float(prev["elapsed_s"]))
print("\t".join([name, size, limit, "%.2f" % w, "%.2f" % cpu, "%.0f" % rss, done.group(1), done.group(3),
                 done.group(2).rstrip(","), *split.groups(), handover]))
PY
    done
  done
done
