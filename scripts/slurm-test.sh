#!/usr/bin/env bash
# The Slurm examples on a real one-node Slurm cluster, brought up on this machine:
#
#   scripts/slurm-test.sh [WSAN_BINARY]
#
# 1. Installs Debian's munge, slurmctld, slurmd and slurm-client if they are missing.
# 2. Starts munged with a generated key, then slurmctld and slurmd with a minimal
#    slurm.conf for localhost (proctrack/linuxproc, task/none, select/cons_tres), every
#    state, spool, log and socket file under one temporary folder.
# 3. Submits examples/slurm/sweep.sbatch over configs/sweeps/fire-vs-actor.toml as an
#    array of 8 shards and examples/slurm/merge.sbatch after it (afterok), waits for both,
#    and compares the merged runs.csv, summary.json and summary.csv byte for byte with a
#    local `wsan batch` of the same sweep.
# 4. Cancels one array task mid-way with scancel, resubmits that index alone, and checks
#    that it resumed its shard (kept the runs it had finished) and that the merge is again
#    byte-identical.
# 5. Stops exactly the daemons it started (by their process ids), whatever happened.
#
# A daemon that does not come up fails the script with its log. Times out after
# $SLURM_TEST_TIMEOUT seconds per wait (default 300).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
wsan=$(realpath "${1:-$repo/target/debug/wsan}")
timeout=${SLURM_TEST_TIMEOUT:-300}
[ -x "$wsan" ] || { echo "slurm-test: no wsan binary at $wsan (build it first)" >&2; exit 1; }

say() { printf 'slurm-test: %s\n' "$*"; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
  ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
  say "installing munge and Slurm from Debian's packages"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq munge slurmctld slurmd slurm-client >/dev/null
fi

tmp=$(mktemp -d /tmp/wsan-slurm.XXXXXX)
chmod 755 "$tmp"
pids=()
stop_daemons() {
  local code=$?
  for pid in "${pids[@]}"; do
    kill "$pid" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ "$code" -ne 0 ]; then
    for log in "$tmp"/*.log; do
      [ -f "$log" ] && { echo "---- $log"; tail -n 40 "$log"; }
    done
  fi
  rm -rf "$tmp"
  exit "$code"
}
trap stop_daemons EXIT

fail() {
  echo "slurm-test: FAIL: $*" >&2
  exit 1
}

# A free TCP port, from the kernel.
free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# ---- munge
mkdir -p "$tmp/munge"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket"
munged --force --foreground --key-file="$tmp/munge/munge.key" --socket="$socket" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munged.seed" \
  --log-file="$tmp/munged.log" 2>"$tmp/munged.stderr.log" &
pids+=($!)
for _ in $(seq 100); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || fail "munged did not open its socket"
say "munged is up ($socket)"

# ---- slurm.conf
node=wsan-node
cpus=$(nproc)
memory=$(awk '/MemTotal/ { print int($2 / 1024 / 2) }' /proc/meminfo)
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/jobs"
cat > "$tmp/slurm.conf" <<EOF
ClusterName=wsan-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=600
KillWait=5
NodeName=$node NodeHostname=$(hostname) NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$tmp/slurm.conf"

slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.stderr.log" 2>&1 &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" >"$tmp/slurmd.stderr.log" 2>&1 &
pids+=($!)
up=
for _ in $(seq "$((timeout * 2))"); do
  for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null || fail "a daemon (process $pid) exited"; done
  state=$(sinfo -h -n "$node" -o %t 2>/dev/null || true)
  case "$state" in idle*|mix*|alloc*) up=1; break ;; esac
  sleep 0.5
done
[ -n "$up" ] || fail "the node did not become idle (sinfo says '${state:-nothing}')"
say "slurmctld and slurmd are up: node $node, $cpus CPUs"

# Waits until job $1 has left the queue, then requires the state $2 of each of its tasks.
wait_job() {
  local job=$1 want=$2
  for _ in $(seq "$((timeout * 2))"); do
    [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
    sleep 0.5
  done
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] || fail "job $job still queued after ${timeout} s"
  local states
  states=$(scontrol -o show job "$job" | grep -o 'JobState=[A-Z_]*' | sort -u | tr '\n' ' ')
  [ "$states" = "JobState=$want " ] || {
    cat "$tmp/jobs"/*.out 2>/dev/null | tail -n 20
    fail "job $job ended $states(expected $want)"
  }
}

sweep="$repo/configs/sweeps/fire-vs-actor.toml"
export WSAN="$wsan"

# ---- the array and its merge, against one local batch
say "local batch of $(basename "$sweep")"
"$wsan" batch "$sweep" --out "$tmp/local" --jobs 2 >/dev/null 2>&1

array=$(sbatch --parsable --chdir="$tmp/jobs" --array=1-8 \
  "$repo/examples/slurm/sweep.sbatch" "$sweep" "$tmp/slurm" 8)
merge=$(sbatch --parsable --chdir="$tmp/jobs" --dependency=afterok:"$array" \
  "$repo/examples/slurm/merge.sbatch" "$tmp/slurm" 8)
say "submitted array job $array (8 shards) and merge job $merge (afterok)"
wait_job "$array" COMPLETED
wait_job "$merge" COMPLETED
for f in runs.csv summary.json summary.csv; do
  cmp "$tmp/local/$f" "$tmp/slurm/all/$f" || fail "$f of the Slurm merge differs from the local batch"
done
say "the merged runs.csv, summary.json and summary.csv are the local batch's, byte for byte"

# ---- a task cancelled mid-way and resubmitted resumes its shard
array=$(sbatch --parsable --chdir="$tmp/jobs" --array=1-8 \
  "$repo/examples/slurm/sweep.sbatch" "$sweep" "$tmp/again" 8)
journal="$tmp/again/shard-3/runs.jsonl"
cancelled=
for _ in $(seq "$((timeout * 20))"); do
  # The header and at least two runs are in the journal: the task is mid-way.
  if [ -f "$journal" ] && [ "$(wc -l < "$journal")" -ge 3 ]; then
    scancel --signal=KILL "${array}_3"
    cancelled=1
    break
  fi
  sleep 0.05
done
[ -n "$cancelled" ] || fail "task 3 never got going"
wait_job "${array}_3" CANCELLED
kept=$(($(wc -l < "$journal") - 1))
[ ! -f "$tmp/again/shard-3/runs.csv" ] || fail "task 3 finished before it was cancelled; nothing was tested"
say "task ${array}_3 cancelled after $kept runs of its shard"
wait_job "$array" "CANCELLED JobState=COMPLETED"
again=$(sbatch --parsable --chdir="$tmp/jobs" --array=3 \
  "$repo/examples/slurm/sweep.sbatch" "$sweep" "$tmp/again" 8)
wait_job "$again" COMPLETED
grep -q "$kept already done" "$tmp/jobs/wsan-sweep-${again}_3.out" ||
  fail "the resubmitted task did not resume: $(cat "$tmp/jobs/wsan-sweep-${again}_3.out")"
merge=$(sbatch --parsable --chdir="$tmp/jobs" "$repo/examples/slurm/merge.sbatch" "$tmp/again" 8)
wait_job "$merge" COMPLETED
for f in runs.csv summary.json summary.csv; do
  cmp "$tmp/local/$f" "$tmp/again/all/$f" || fail "$f after the resubmitted task differs from the local batch"
done
say "the resubmitted task resumed its shard ($kept runs kept) and the merge is again the local batch's"
say "ok"
