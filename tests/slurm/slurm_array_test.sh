#!/usr/bin/env bash
# A sharded dataset on a real Slurm: this script starts its own munged, one slurmctld and one
# slurmd (generated slurm.conf, two CPUs, every state folder in a temporary folder), submits a
# short museum sequence as the plan `synmov slurm --submit` makes (a simulate job writing crowd
# checkpoints, a 4-task job array after it, a merge after that), and checks that the shards
# started from the checkpoints and that the merged manifest equals the one-process run's; then cancels one task of a second array midway
# (scancel), requeues it, and checks that the merge again gives the one-process bytes. Every
# daemon and job it started is stopped on exit (trap).
#
# usage: slurm_array_test.sh SYNMOV_BIN [WORK_DIR]
# Exit 0: passed; 1: failed; 77: skipped (not root, Debian's slurm-wlm / munge missing, or the
# daemons do not start here), with the reason on stderr. scripts/install-deps.sh installs the
# packages. Bounded: about 30 s here, every wait has a limit, 170 s in all.
set -u
synmov=$(readlink -f "${1:?usage: slurm_array_test.sh SYNMOV_BIN [WORK_DIR]}")
skip() {
  echo "SKIPPED: slurm test: $*" >&2
  exit 77
}
fail() {
  echo "FAILED: slurm test: $*" >&2
  exit 1
}
[ "$(id -u)" = 0 ] || skip "needs root (slurmd starts jobs as their users; run as root)"
for p in munged slurmctld slurmd sbatch scontrol scancel squeue; do
  command -v "$p" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin command -v "$p" >/dev/null 2>&1 ||
    skip "'$p' not found (apt-get install slurm-wlm munge; scripts/install-deps.sh)"
done
export PATH=$PATH:/usr/sbin
deadline=$((SECONDS + 170))

work=${2:-}
if [ -z "$work" ]; then work=$(mktemp -d /tmp/synmov-slurm.XXXXXX); else
  rm -rf "$work" && mkdir -p "$work"
fi
passed=0
work=$(readlink -f "$work")
pids=()
jobs_started=()
cleanup() {
  for j in "${jobs_started[@]}"; do scancel "$j" >/dev/null 2>&1; done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null
  done
  # Kept after a failure, for its logs.
  if [ $passed = 1 ]; then rm -rf "$work"; else echo "slurm test: logs kept in $work" >&2; fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# munge: its own key, socket and state, so no system munged is needed or touched.
mkdir -p "$work/munge" "$work/state" "$work/spool" "$work/etc"
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/munge.socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munged.seed" 2>"$work/munge/start.err" ||
  skip "munged does not start: $(cat "$work/munge/start.err")"
for _ in $(seq 50); do [ -s "$work/munge/munged.pid" ] && break; sleep 0.1; done
[ -s "$work/munge/munged.pid" ] || skip "munged wrote no pid file"
pids+=("$(cat "$work/munge/munged.pid")")

# Two free TCP ports for the daemons.
read -r ctld_port d_port < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
mem_mb=$(awk '/MemTotal/ {print int($2 / 1024 / 2)}' /proc/meminfo)
node=synmovnode
cat >"$work/etc/slurm.conf" <<EOF
ClusterName=synmovtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
KillWait=5
NodeName=$node NodeHostname=$(hostname) NodeAddr=127.0.0.1 CPUs=2 RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
printf 'CgroupPlugin=autodetect\nIgnoreSystemd=yes\n' >"$work/etc/cgroup.conf"
export SLURM_CONF=$work/etc/slurm.conf

slurmctld -D -c -f "$SLURM_CONF" >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" >"$work/slurmd.out" 2>&1 &
pids+=($!)
ready=0
for _ in $(seq 150); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null | head -1)
  case "$state" in idle*|mix*|alloc*) ready=1; break ;; esac
  sleep 0.2
done
if [ $ready = 0 ]; then
  echo "--- slurmctld:" >&2; tail -5 "$work/slurmctld.log" "$work/slurmctld.out" >&2 2>/dev/null
  echo "--- slurmd:" >&2; tail -5 "$work/slurmd.log" "$work/slurmd.out" >&2 2>/dev/null
  skip "slurmctld/slurmd did not bring node $node up within 30 s (state '${state:-none}')"
fi
echo "slurm: node $node up (ports $ctld_port, $d_port) in $work"

opts=(--cameras cam_entrance,cam_egypt --size 160x120 --format all --threads 1 --quiet)
export SYNMOV_CACHE_DIR=${SYNMOV_CACHE_DIR:-$work/bake-cache}

# job_state ID: the state slurmctld reports (kept MinJobAge = 600 s after the end).
job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' '; }
# wait_done ID...: until no job of the list is pending or running, within the deadline.
wait_done() {
  while [ $SECONDS -lt $deadline ]; do
    local busy=0
    for j in "$@"; do
      case "$(job_state "$j")" in *PENDING*|*RUNNING*|*CONFIGURING*|*COMPLETING*|*REQUEUE*) busy=1 ;; esac
    done
    [ $busy = 0 ] && return 0
    sleep 0.5
  done
  squeue >&2
  fail "jobs $* still not done at the time limit"
}

# submit NAME FRAMES: writes the plan's spec and submits it; sets simulate_id, render_id and
# merge_id.
submit() {
  cat >"$work/$1.json" <<EOF
{"out": "$work/$1", "frames": "$2", "cameras": ["cam_entrance", "cam_egypt"], "size": "160x120",
 "format": "all", "shards": 4, "synmov": "$synmov", "job_name": "$1",
 "render": {"cpus": 1, "mem": "500M", "time": "00:05:00"},
 "merge": {"cpus": 1, "mem": "500M", "time": "00:05:00"}}
EOF
  local ids
  ids=$("$synmov" slurm "$work/$1.json" --out "$work/$1-plan" --submit) ||
    fail "synmov slurm --submit failed"
  simulate_id=$(sed -n 's/^simulate: \([0-9]*\)$/\1/p' <<<"$ids")
  render_id=$(sed -n 's/^render array: \([0-9]*\)$/\1/p' <<<"$ids")
  merge_id=$(sed -n 's/^merge: \([0-9]*\)$/\1/p' <<<"$ids")
  [ -n "$simulate_id" ] && [ -n "$render_id" ] && [ -n "$merge_id" ] || fail "no job ids in: $ids"
  jobs_started+=("$simulate_id" "$render_id" "$merge_id")
  grep -q -- "--array=0-3" "$work/$1-plan/render.sbatch" || fail "render.sbatch has no --array=0-3"
  grep -q -- "--checkpoints $work/$1.simulate/checkpoints" "$work/$1-plan/render.sbatch" ||
    fail "render.sbatch does not start from the simulate job's checkpoints"
}

# started_from_checkpoint NAME TASK: task TASK's log says it restored frame 250's checkpoint
# (the simulate job's every 10 s at 25 fps: the latest before frames 300 ..).
started_from_checkpoint() {
  grep -q "starting from $work/$1.simulate/checkpoints/frame_00000250.ckpt" \
    "$work/$1.slurm"/render-*_"$2".log ||
    fail "task $2 did not start from frame 250's checkpoint: $(cat "$work/$1.slurm"/render-*_"$2".log)"
}

# 1. A 4-task array gives the one-process bytes.
"$synmov" dataset --frames 300:306 "${opts[@]}" --out "$work/ref1" || fail "one-process run failed"
submit plain 300:306
wait_done "$simulate_id" "$render_id" "$merge_id"
[ "$(job_state "$merge_id")" = "COMPLETED " ] ||
  fail "merge job $merge_id: $(job_state "$merge_id"); logs: $(cat "$work"/plain.slurm/*.log)"
ls "$work/plain.simulate/checkpoints/frame_00000250.ckpt" >/dev/null ||
  fail "the simulate job wrote no checkpoint of frame 250"
started_from_checkpoint plain 3
cmp "$work/ref1/manifest.sha256" "$work/plain/manifest.sha256" ||
  fail "the merged manifest differs from the one-process run's"
"$synmov" verify --quiet "$work/plain" || fail "synmov verify of the merged dataset failed"
echo "slurm: simulate $simulate_id + 4-task array $render_id + merge $merge_id: the one-process manifest"

# 2. A task cancelled midway and requeued: the same bytes.
"$synmov" dataset --frames 300:340 "${opts[@]}" --out "$work/ref2" || fail "one-process run failed"
submit cancel 300:340
items=$work/cancel/.shards/1-of-4/items
while [ $SECONDS -lt $deadline ] && [ "$(ls "$items" 2>/dev/null | wc -l)" -lt 2 ]; do sleep 0.05; done
[ "$(ls "$items" 2>/dev/null | wc -l)" -ge 2 ] || fail "task 1 never started rendering"
scancel "${render_id}_1" || fail "scancel ${render_id}_1 failed"
for _ in $(seq 100); do
  case "$(job_state "${render_id}_1")" in *CANCELLED*) break ;; esac
  sleep 0.1
done
done_before=$(ls "$items" | wc -l)
[ -f "$work/cancel/.shards/1-of-4/manifest.sha256" ] && fail "task 1 finished before it was cancelled"
echo "slurm: task ${render_id}_1 cancelled with $done_before of its 20 images done"
# The merge job waits on the array; a cancelled task leaves its dependency unsatisfiable, so
# it goes, and the merge is submitted again once the requeued task has finished.
scancel "$merge_id" 2>/dev/null
wait_done "$simulate_id" "$render_id"
scontrol requeue "${render_id}_1" || fail "scontrol requeue ${render_id}_1 failed"
# A requeued job is held for a while (its BeginTime); here it may start at once.
scontrol update JobId="${render_id}_1" StartTime=now || fail "scontrol update StartTime failed"
sleep 1
wait_done "$render_id"
[ "$(job_state "${render_id}_1")" = "COMPLETED " ] ||
  fail "requeued task: $(job_state "${render_id}_1")"
merge2=$(sbatch --parsable "$work/cancel-plan/merge.sbatch") || fail "sbatch merge failed"
merge2=${merge2%%;*}
jobs_started+=("$merge2")
wait_done "$merge2"
[ "$(job_state "$merge2")" = "COMPLETED " ] ||
  fail "merge after requeue: $(job_state "$merge2"); logs: $(cat "$work"/cancel.slurm/merge-*.log)"
cmp "$work/ref2/manifest.sha256" "$work/cancel/manifest.sha256" ||
  fail "after a cancelled and requeued task the merged manifest differs from the one-process run's"
"$synmov" verify --quiet "$work/cancel" || fail "synmov verify after the requeue failed"
grep -h "found finished" "$work"/cancel.slurm/render-*_1.log | tail -1
started_from_checkpoint cancel 1
echo "slurm: cancelled + requeued task: the one-process manifest (in $SECONDS s)"
passed=1
exit 0
