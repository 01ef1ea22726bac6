#!/usr/bin/env bash
# make check-farm: `chiaro farm` on a real one-node Slurm cluster started here.
# Starts munged, slurmctld and slurmd as root with every file in a temp folder (settings of
# PLATFORM.md: proctrack/linuxproc, no cgroups, one node with 2 CPUs), waits for the node
# to be idle, runs the cases, and stops the three daemons at the end, also on failure.
#   usage: tests/farm/run_farm_tests.sh [BUILD_DIR]     (KEEP=1 keeps the temp folder)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=$(cd "${1:-$ROOT/build}" && pwd)
CHIARO=$BUILD/bin/chiaro
[ -x "$CHIARO" ] || { echo "check-farm: $CHIARO not built" >&2; exit 1; }
[ "$(id -u)" = 0 ] || { echo "check-farm: must run as root (the daemons run as root)" >&2; exit 1; }
START=$SECONDS
T=$(mktemp -d /tmp/chiaro-farm.XXXXXX)
HOST=$(hostname -s)
HOST_TAG=$(printf '%s' "$HOST" | tr -c 'A-Za-z0-9' '_')  # as chiaro's temporary names write it

stop_daemon() {  # pid file
  [ -s "$1" ] || return 0
  local pid; pid=$(cat "$1")
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null || true
}
cleanup() {
  local rc=$?
  stop_daemon "$T/slurmd.pid"
  stop_daemon "$T/slurmctld.pid"
  stop_daemon "$T/munge/munged.pid"
  if [ "$rc" -ne 0 ]; then
    echo "check-farm: FAILED after $((SECONDS - START)) s; daemon logs:" >&2
    tail -n 20 "$T"/slurmctld.log "$T"/slurmd.log >&2 2>/dev/null || true
  fi
  if [ "${KEEP:-0}" = 1 ]; then echo "check-farm: kept $T" >&2; else rm -rf "$T"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok   $* ($((SECONDS - START)) s)"; }

# cred_expire: a requeued job waits this long before it may start again (default 120 s).
# --- the cluster -----------------------------------------------------------------------
mkdir -p "$T/munge" "$T/state" "$T/spool"
chmod 755 "$T" "$T/munge"  # munged wants its socket folder searchable by all
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
munged --socket="$T/munge/munge.socket" --key-file="$T/munge/munge.key" --pid-file="$T/munge/munged.pid" \
  --log-file="$T/munge/munged.log" --seed-file="$T/munge/munged.seed"
PORT=$((20000 + RANDOM % 20000))
cat > "$T/slurm.conf" <<CONF
ClusterName=chiarofarm
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.socket,cred_expire=10
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerParameters=sched_interval=2
KillWait=5
MinJobAge=600
NodeName=$HOST CPUs=2 State=UNKNOWN
PartitionName=farm Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$T/slurm.conf
slurmctld -c
slurmd
for _ in $(seq 150); do
  [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break
  sleep 0.2
done
[ "$(sinfo -h -o %T)" = idle ] || fail "the node is not idle: $(sinfo -h -o %T 2>&1)"
ok "cluster: munged, slurmctld, slurmd up; node $HOST idle"

# --- helpers -----------------------------------------------------------------------------
# The job id of "submitted frames job ID" / "submitted video job ID" in farm slurm's output.
job_of() { sed -n "s/^submitted $1 job \([0-9]*\).*/\1/p" "$2"; }
# Waits until no job named $1* is queued (at most $2 s).
wait_gone() {
  for _ in $(seq $(( $2 * 5 ))); do
    [ -z "$(squeue -h -o %j | grep "^$1" || true)" ] && return 0
    sleep 0.2
  done
  squeue >&2
  fail "jobs '$1' still queued after $2 s"
}
job_state() { scontrol show job "$1" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1; }
same_frames() {  # dir_a dir_b count
  local n; n=$(find "$1" -maxdepth 1 -name '*.png' ! -name '.*' | wc -l)
  [ "$n" = "$3" ] || fail "$1 has $n frames, not $3"
  for f in "$2"/*.png; do cmp -s "$f" "$1/$(basename "$f")" || fail "$1/$(basename "$f") differs from $f"; done
}
no_temporaries() { [ -z "$(find "$1" -name '.*.tmp-*')" ] || fail "temporary files left in $1: $(find "$1" -name '.*.tmp-*')"; }

# --- the shot: a 240-frame breeze at 256x256 --------------------------------------------
S=$T/breeze
mkdir -p "$S"
"$CHIARO" pattern --size 256x256 --max-iterations 40 --no-timing -o "$S/pattern.json" -q
cp "$ROOT/examples/breeze.toml" "$S/breeze.toml"
t0=$(date +%s.%N)
"$CHIARO" animate "$S/pattern.json" --config "$S/breeze.toml" --frames 1-240 --threads 2 -o "$T/local/mask.####.png" -q
t1=$(date +%s.%N)
LOCAL_S=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
cat > "$S/shot.toml" <<SHOT
[shot]
name = "breeze"
command = "animate"
frames = "1-240"
chunk = 40
chiaro = "$CHIARO"

[animate]
pattern = "pattern.json"
config = "breeze.toml"
output = "frames/mask.####.png"

[video]
output = "breeze.mp4"
fps = 30

[resources]
cpus = 1
retry_delay = 1
SHOT

# Case 1: 6 array tasks + the video job; every frame the bytes of the local run, 240 video frames.
t0=$(date +%s.%N)
"$CHIARO" farm slurm "$S/shot.toml" --submit > "$T/submit1.txt"
cat "$T/submit1.txt"
JOB=$(job_of frames "$T/submit1.txt"); VJOB=$(job_of video "$T/submit1.txt")
[ -n "$JOB" ] && [ -n "$VJOB" ] || fail "no job ids in: $(cat "$T/submit1.txt")"
grep -q -- '--array=0-5$' "$S/slurm/breeze-frames.sbatch" || fail "not 6 array tasks"
wait_gone breeze-frames 120
t1=$(date +%s.%N)
wait_gone breeze- 60
t2=$(date +%s.%N)
FARM_S=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
VIDEO_S=$(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%.2f", b - a }')
for i in 0 1 2 3 4 5; do [ "$(job_state "${JOB}_$i")" = COMPLETED ] || fail "task $i: $(job_state "${JOB}_$i")"; done
[ "$(job_state "$VJOB")" = COMPLETED ] || fail "video job: $(job_state "$VJOB")"
same_frames "$S/frames" "$T/local" 240
no_temporaries "$S"
N=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$S/breeze.mp4")
[ "$N" = 240 ] || fail "the MP4 has $N frames, not 240"
"$CHIARO" farm status "$S/shot.toml" > "$T/status1.txt"
grep -q "^shot breeze: 240 of 240 frames exist$" "$T/status1.txt" || fail "status: $(cat "$T/status1.txt")"
grep -q "^task 5 (frames 201-240): done, 40/40 frames$" "$T/status1.txt" || fail "status: $(cat "$T/status1.txt")"
grep -q "^video breeze.mp4: done$" "$T/status1.txt" || fail "status: $(cat "$T/status1.txt")"
ok "breeze: 6 tasks + video, 240 frames equal to the local run, MP4 of 240 frames (frames: farm ${FARM_S} s, local ${LOCAL_S} s)"
echo "bench: 240 frames 256x256: local (1 run, --threads 2) $LOCAL_S s; farm (submit to the 6th task's end, 6 tasks x 1 CPU) $FARM_S s; then the video job $VIDEO_S s"

# Case 2: scancel of a task mid-chunk, then scontrol requeue of it.
S2=$T/cancel
mkdir -p "$S2"
cp "$S/pattern.json" "$S/breeze.toml" "$S2/"
sed -e 's/^name = .*/name = "cancel"/' -e 's/^chunk = .*/chunk = 240/' -e '/^\[video\]/,/^fps/d' "$S/shot.toml" > "$S2/shot.toml"
"$CHIARO" farm slurm "$S2/shot.toml" --submit > "$T/submit2.txt"
JOB=$(job_of frames "$T/submit2.txt")
for _ in $(seq 300); do
  [ "$(find "$S2/frames" -name 'mask.*.png' 2>/dev/null | wc -l)" -ge 30 ] && break
  sleep 0.1
done
scancel "${JOB}_0"
for _ in $(seq 100); do [ "$(job_state "${JOB}_0")" = CANCELLED ] && break; sleep 0.2; done
[ "$(job_state "${JOB}_0")" = CANCELLED ] || fail "task not cancelled: $(job_state "${JOB}_0")"
sleep 1  # KillWait: the task has had SIGTERM; its processes are gone
pgrep -f "$S2/" > /dev/null && sleep 5
no_temporaries "$S2"
BEFORE=$(find "$S2/frames" -name 'mask.*.png' | wc -l)
[ "$BEFORE" -ge 30 ] && [ "$BEFORE" -lt 240 ] || fail "cancelled with $BEFORE of 240 frames (not mid-chunk)"
find "$S2/frames" -name 'mask.*.png' -printf '%f %T@\n' | sort > "$T/mtimes_before.txt"
# What a SIGKILL between writing a frame and renaming it leaves: a temporary of a dead process.
sh -c 'exit 0' & DEAD=$!; wait $DEAD
STALE="$S2/frames/.mask.0239.tmp-$HOST_TAG-$DEAD-0.png"
echo partial > "$STALE"
"$CHIARO" farm status "$S2/shot.toml" > "$T/status2.txt"
grep -q "^task 0 (frames 1-240): stopped, $BEFORE/240 frames$" "$T/status2.txt" || fail "status: $(cat "$T/status2.txt")"
scontrol requeue "${JOB}_0"
sleep 1
wait_gone cancel- 120
[ "$(job_state "${JOB}_0")" = COMPLETED ] || fail "requeued task: $(job_state "${JOB}_0")"
[ ! -e "$STALE" ] || fail "the killed task's temporary $STALE is left"
no_temporaries "$S2"
same_frames "$S2/frames" "$T/local" 240
find "$S2/frames" -name 'mask.*.png' -printf '%f %T@\n' | sort | join - "$T/mtimes_before.txt" | \
  awk '$2 != $3 { print; bad = 1 } END { exit bad }' || fail "frames of the cancelled run were rewritten"
[ "$(join "$T/mtimes_before.txt" <(find "$S2/frames" -name 'mask.*.png' -printf '%f %T@\n' | sort) | wc -l)" = "$BEFORE" ] || fail "mtimes"
ok "scancel at $BEFORE frames + scontrol requeue: no partial or temporary file, the missing frames appear, the $BEFORE existing are not rewritten"

# Case 3: bad input: the task fails once (exit 2, not retried) and the video job is cancelled.
S3=$T/bad
mkdir -p "$S3"
cp "$S/breeze.toml" "$S3/"
echo '{"format": "not a pattern"' > "$S3/pattern.json"
sed -e 's/^name = .*/name = "bad"/' -e 's/^frames = .*/frames = "1-20"/' -e 's/^chunk = .*/chunk = 20/' "$S/shot.toml" > "$S3/shot.toml"
"$CHIARO" farm slurm "$S3/shot.toml" --submit > "$T/submit3.txt"
JOB=$(job_of frames "$T/submit3.txt"); VJOB=$(job_of video "$T/submit3.txt")
wait_gone bad- 60
[ "$(job_state "${JOB}_0")" = FAILED ] || fail "bad task: $(job_state "${JOB}_0")"
[ "$(job_state "$VJOB")" = CANCELLED ] || fail "video job behind a failed task: $(job_state "$VJOB")"
LOG=$S3/logs/bad-frames_${JOB}_0.log
[ "$(grep -c '^chiaro-farm: exit ' "$LOG")" = 1 ] && grep -q '^chiaro-farm: exit 2$' "$LOG" || fail "log: $(cat "$LOG")"
"$CHIARO" farm status "$S3/shot.toml" > "$T/status3.txt"
grep -q "^task 0 (frames 1-20): failed (exit 2), 0/20 frames$" "$T/status3.txt" || fail "status: $(cat "$T/status3.txt")"
ok "bad input: the task exits 2 once, not retried; the video job is cancelled (DependencyNeverSatisfied)"

# Case 4: an I/O error (exit 3) is retried resources.retries times from the script, then fails.
S4=$T/io
mkdir -p "$S4"
cp "$S/pattern.json" "$S/breeze.toml" "$S4/"
printf '#!/bin/sh\necho "error: cannot write (simulated)" >&2\nexit 3\n' > "$S4/fake-chiaro"
chmod +x "$S4/fake-chiaro"
sed -e 's/^name = .*/name = "io"/' -e "s|^chiaro = .*|chiaro = \"$S4/fake-chiaro\"|" -e 's/^frames = .*/frames = "1-10"/' \
  -e 's/^chunk = .*/chunk = 10/' -e '/^\[video\]/,/^fps/d' "$S/shot.toml" > "$S4/shot.toml"
"$CHIARO" farm slurm "$S4/shot.toml" --submit > "$T/submit4.txt"
JOB=$(job_of frames "$T/submit4.txt")
wait_gone io- 60
LOG=$S4/logs/io-frames_${JOB}_0.log
[ "$(grep -c '^chiaro-farm: exit 3$' "$LOG")" = 3 ] || fail "exit 3 not tried 1 + 2 times: $(cat "$LOG")"
[ "$(job_state "${JOB}_0")" = FAILED ] || fail "io task: $(job_state "${JOB}_0")"
ok "I/O error: tried 3 times (resources.retries = 2), then the task fails with exit 3"

# Case 5: two jobs over overlapping ranges (1-60 and 31-90, --overwrite) at once: no frame corrupt.
S5=$T/overlap
mkdir -p "$S5"
cp "$S/pattern.json" "$S/breeze.toml" "$S5/"
for r in a:1-60 b:31-90; do
  sed -e "s/^name = .*/name = \"overlap-${r%%:*}\"/" -e "s/^frames = .*/frames = \"${r#*:}\"/" -e 's/^chunk = .*/chunk = 60/' \
    -e '/^\[video\]/,/^fps/d' -e 's/^output = "frames/args = ["--overwrite"]\noutput = "frames/' "$S/shot.toml" > "$S5/${r%%:*}.toml"
  "$CHIARO" farm slurm "$S5/${r%%:*}.toml" --submit > /dev/null
done
wait_gone overlap- 60
mkdir -p "$T/local90"; for f in $(seq -f '%04g' 1 90); do cp "$T/local/mask.$f.png" "$T/local90/"; done
same_frames "$S5/frames" "$T/local90" 90
no_temporaries "$S5"
ok "overlapping ranges 1-60 and 31-90 at once: all 90 frames equal to the local run"

# Case 6: a 24-frame scene render at 128x128 lit by the mask sequence, frames equal to a local run.
S6=$T/render
mkdir -p "$S6"
sed -e 's/^size = .*/size = [128, 128]/' -e 's/^spp = .*/spp = 1/' -e '/^mask = /d' "$ROOT/examples/scene.toml" > "$S6/scene.toml"
"$CHIARO" render "$S6/scene.toml" --mask "$S/frames/mask.####.png" --frames 1-24 --threads 2 -o "$T/local_render/beauty.####.png" -q
cat > "$S6/shot.toml" <<SHOT
[shot]
name = "render"
command = "render"
frames = "1-24"
chunk = 8
chiaro = "$CHIARO"

[render]
scene = "scene.toml"
mask = "$S/frames/mask.####.png"
output = "frames/beauty.####.png"

[resources]
cpus = 1
SHOT
"$CHIARO" farm slurm "$S6/shot.toml" --submit > /dev/null
wait_gone render- 90
same_frames "$S6/frames" "$T/local_render" 24
ok "render: 24 frames at 128x128 lit by the mask sequence, 3 tasks, equal to the local run"

ELAPSED=$((SECONDS - START))
[ "$ELAPSED" -lt 300 ] || fail "check-farm took $ELAPSED s (limit 300 s)"
echo "check-farm: all cases passed in $ELAPSED s"
