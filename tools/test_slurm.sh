#!/usr/bin/env bash
# tools/slurm/fit_array.sbatch on a real Slurm: installs slurm-wlm and munge from Debian's archive
# when missing, starts a one-node cluster on localhost (munged, slurmctld and slurmd of this
# script only: their own configuration, sockets, ports and state in a temporary folder, stopped
# by their process ids at the end), fits a handful of synthetic inputs once without shards, then
# submits them as a job array of 3 tasks, waits, and compares: qpos.csv, qpos.npy and frames.csv
# byte for byte, fit.json with its timings left out. Needs root and a built build/kinefit.
# Usage: bash tools/test_slurm.sh [KEEP_DIR]   (KEEP_DIR: where to leave the cluster's logs)
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
kinefit="$repo/build/kinefit"
[ -x "$kinefit" ] || { echo "test_slurm: build kinefit first (bash tools/setup.sh)" >&2; exit 2; }

missing=()
for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "test_slurm: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

work=$(mktemp -d /tmp/kinefit_slurm_XXXXXX)
pids=()
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  if [ -n "${1:-}" ]; then cp "$work"/*.log "$1"/ 2>/dev/null || true; fi
  rm -rf "$work"
  exit $status
}
trap 'cleanup "${KEEP:-}"' EXIT
KEEP=${1:-}
[ -z "$KEEP" ] || mkdir -p "$KEEP"
log() { echo "test_slurm: $*" >&2; }

# munge: a key and a socket of this cluster's own.
mkdir -p "$work/munge" "$work/state" "$work/spool"
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --foreground --force --key-file="$work/munge/munge.key" --socket="$work/munge/munge.socket" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" --log-file="$work/munged.log" \
  2>>"$work/munged.log" &
pids+=($!)

node=kinefit-node
port=$((17000 + RANDOM % 2000))
cat > "$work/slurm.conf" <<CONF
ClusterName=kinefit-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/munge.socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
for i in $(seq 50); do [ -S "$work/munge/munge.socket" ] && break; sleep 0.1; done
slurmctld -D -i -f "$SLURM_CONF" 2>>"$work/slurmctld.log" &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" 2>>"$work/slurmd.log" &
pids+=($!)
for i in $(seq 120); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || { log "the node did not come up (state '$state')"; tail -20 "$work"/slurm*.log >&2; exit 1; }
log "one-node cluster up: $(sinfo -h -o '%P %D %T %C')"

# Five inputs of different lengths, listed; fitted once without shards as the reference.
data="$work/data"
mkdir -p "$data"
for i in 0 1 2 3 4; do
  "$kinefit" synth --out "$data/s$i" --frames $((40 + 30 * i)) --seed $((i + 1)) --quiet >/dev/null
  cp "$data/s$i/keypoints.csv" "$data/take$i.csv"
  echo "$data/take$i.csv" >> "$data/list.txt"
done
# From the folder the tasks run in: shipped paths such as mjcf/humanoid.xml resolve from there.
out="$work/out"
(cd "$work" && "$kinefit" fit --inputs "$data/list.txt" --out "$out" --quiet >/dev/null)
mv "$out" "$work/reference"

# The job array: 3 tasks, submitted from the repository (the script's default build/kinefit).
cd "$repo"
job=$(sbatch --parsable --wait --array=0-2 --chdir="$work" --output="$work/task-%a.log" \
  tools/slurm/fit_array.sbatch "$data/list.txt" "$out" --quiet) || { log "the job array failed"; cat "$work"/task-*.log >&2; exit 1; }
# No accounting database here (sacct has nothing): the controller still holds the finished tasks.
log "job array $job finished: $(scontrol -o show job "$job" 2>/dev/null |
  grep -o 'ArrayTaskId=[^ ]*\|JobState=[^ ]*\|ExitCode=[^ ]*' | paste -sd ' ' || echo 'no job record')"
for t in 0 1 2; do log "task $t: $(grep -c '^wrote' "$work/task-$t.log") input(s) written"; done

status=0
for i in 0 1 2 3 4; do
  for file in qpos.csv qpos.npy frames.csv; do
    cmp -s "$out/take$i/$file" "$work/reference/take$i/$file" || { log "take$i/$file differs"; status=1; }
  done
  /usr/bin/python3 - "$out/take$i/fit.json" "$work/reference/take$i/fit.json" <<'PY' || { log "take$i/fit.json differs"; status=1; }
import json, sys
def untimed(value):
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if k not in ("seconds", "frames_per_second")}
    if isinstance(value, list):
        return [untimed(v) for v in value]
    return value
a, b = (untimed(json.load(open(p))) for p in sys.argv[1:3])
for key in sorted(set(a) | set(b)):
    if a.get(key) != b.get(key):
        print("  fit.json differs in", key, file=sys.stderr)
sys.exit(0 if a == b else 1)
PY
done
"$kinefit" summary "$out" --inputs "$data/list.txt" >&2
[ "$(wc -l < "$out/summary.csv")" -eq 6 ] || { log "summary.csv has $(wc -l < "$out/summary.csv") lines, expected 6"; status=1; }
[ $status -eq 0 ] && log "the job array wrote what the unsharded run wrote (5 inputs, 3 tasks)"
exit $status
