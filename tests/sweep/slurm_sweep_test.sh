#!/usr/bin/env bash
# A sweep through a real one-node Slurm cluster: brings up
# munged + slurmctld + slurmd on localhost in a temporary folder (own key,
# socket, ports, state), submits a small sweep with hil-sweep --slurm (a job
# array and an afterok merge job), and checks:
#   1. the merged table is byte for byte the in-process one (--workers 2);
#   2. a shard lost after the array ran: --merge refuses (exit 5), names the
#      array index, and the command it prints resubmits only that task and
#      the merge, which then give the same table again;
#   3. an array task cancelled with scancel before it ran: the merge job never
#      runs (afterok), --merge by hand names that index.
# The daemons are stopped on every exit (trap). Skips (exit 77, CTest's
# SKIP_RETURN_CODE) only where Slurm cannot run here: not root, or the
# packages missing (tools/setup installs them); says which.
#
#   tests/sweep/slurm_sweep_test.sh BUILD/bin/hil-sweep SPEC.toml
set -euo pipefail

sweep_bin=$(realpath "$1")
spec=$(realpath "$2")
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; dump_logs; exit 1; }

[[ $(id -u) -eq 0 ]] || skip "slurmd must run as root to start jobs; run as root (CI does)"
for b in munged slurmctld slurmd sbatch squeue scancel sinfo scontrol; do
  command -v "$b" >/dev/null || skip "$b missing: tools/setup installs slurm-wlm and munge"
done

tmp=$(mktemp -d /tmp/hil-slurm.XXXXXX)
chmod 700 "$tmp"
pids=()
dump_logs() {
  for f in "$tmp"/log/*.log; do
    [[ -f $f ]] && { echo "--- $f (tail)"; tail -n 15 "$f"; }
  done
  for f in "$tmp"/*/logs/*.out; do
    [[ -f $f ]] && { echo "--- $f"; cat "$f"; }
  done
  return 0
}
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  rm -rf "$tmp"
}
trap cleanup EXIT

mkdir -p "$tmp"/{munge,log,state,spool,run}
# Two free TCP ports for slurmctld and slurmd (another cluster may hold 6817/6818).
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')

# munge: its own key and socket (the system's munged, if any, is left alone).
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$tmp/munge/munge.key"
munged -F --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/munge.socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" \
  --seed-file="$tmp/munge/munge.seed" >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 50); do [[ -S $tmp/munge/munge.socket ]] && break; sleep 0.1; done
[[ -S $tmp/munge/munge.socket ]] || fail "munged did not start"
munge -S "$tmp/munge/munge.socket" -n | unmunge -S "$tmp/munge/munge.socket" >/dev/null ||
  fail "munge -n | unmunge failed"

host=$(hostname -s)
cpus=$(nproc)
mem_mb=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
export SLURM_CONF=$tmp/slurm.conf
cat > "$SLURM_CONF" <<EOF
ClusterName=hiltest
SlurmctldHost=$host
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
SchedulerType=sched/backfill
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=hiltest Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -f "$SLURM_CONF" >/dev/null 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >/dev/null 2>&1 &
pids+=($!)
up=0
for _ in $(seq 150); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then up=1; break; fi
  sleep 0.2
done
[[ $up -eq 1 ]] || fail "the node did not come up idle within 30 s: $(sinfo 2>&1 | tr '\n' ' ')"
echo "slurm: one node ($host, $cpus CPUs) up, ports $ctld_port/$slurmd_port"

# Jobs of `ids` (comma list) still pending or running.
active() { squeue -h -j "$1" -o '%i %T %r' 2>/dev/null || true; }
wait_jobs() {  # wait_jobs IDS SECONDS
  local t0=$SECONDS
  while [[ -n $(active "$1") ]]; do
    ((SECONDS - t0 < $2)) || fail "jobs $1 still queued after $2 s: $(active "$1" | tr '\n' ' ')"
    sleep 0.5
  done
}

# The in-process table, the reference.
"$sweep_bin" "$spec" --out "$tmp/inproc" --workers 2 --quiet
chunks=6

# 1. The sweep through Slurm.
t0=$SECONDS
out=$("$sweep_bin" "$spec" --out "$tmp/slurm" --slurm --array-chunks $chunks --time 00:05:00)
echo "$out"
array_job=$(sed -n 's/^array_job=//p' <<<"$out")
merge_job=$(sed -n 's/^merge_job=//p' <<<"$out")
[[ -n $array_job && -n $merge_job ]] || fail "hil-sweep --slurm printed no job ids"
wait_jobs "$array_job,$merge_job" 180
[[ -f $tmp/slurm/sweep.csv ]] || fail "the merge job wrote no sweep.csv"
cmp "$tmp/inproc/sweep.csv" "$tmp/slurm/sweep.csv" ||
  fail "the merged table differs from the in-process one"
echo "PASS 1: $(($(wc -l <"$tmp/slurm/sweep.csv") - 1)) runs in $chunks array tasks + merge" \
  "in $((SECONDS - t0)) s, merged table identical to the in-process one"

# 2. A lost shard: the merge names its index; its resubmission alone repairs it.
rm "$tmp/slurm/shard-3.csv" "$tmp/slurm/sweep.csv"
set +e
"$sweep_bin" "$spec" --merge "$tmp/slurm" --chunks $chunks >"$tmp/merge.out" 2>&1
rc=$?
set -e
cat "$tmp/merge.out"
[[ $rc -eq 5 ]] || fail "merge with a shard missing exited $rc, expected 5"
grep -q 'shard-3.csv: missing' "$tmp/merge.out" || fail "the merge did not name shard 3"
[[ ! -f $tmp/slurm/sweep.csv ]] || fail "a failed merge left a sweep.csv"
resubmit=$(grep -E '^ +j=\$\(sbatch --parsable --array=3 ' "$tmp/merge.out") ||
  fail "the merge printed no resubmission of array index 3 alone"
eval "$resubmit" >"$tmp/resubmit.out"
rejob=$j
remerge=$(head -n1 "$tmp/resubmit.out" | sed 's/^Submitted batch job //')
wait_jobs "$rejob,$remerge" 120
cmp "$tmp/inproc/sweep.csv" "$tmp/slurm/sweep.csv" ||
  fail "after resubmitting index 3 the table differs from the in-process one"
echo "PASS 2: lost shard 3 named (exit 5), resubmitted alone (job $rejob), table identical again"

# 3. A cancelled array task (one at a time, the last cancelled before it runs).
out=$("$sweep_bin" "$spec" --out "$tmp/cancel" --slurm --array-chunks $chunks --array-limit 1)
array_job=$(sed -n 's/^array_job=//p' <<<"$out")
merge_job=$(sed -n 's/^merge_job=//p' <<<"$out")
last=$((chunks - 1))
scancel "${array_job}_$last"
t0=$SECONDS
while squeue -h -j "$array_job" -o '%i' 2>/dev/null | grep -q .; do
  ((SECONDS - t0 < 180)) || fail "array $array_job still running after 180 s"
  sleep 0.5
done
[[ -n $(active "$merge_job") ]] || fail "the merge job ran although an array task was cancelled"
[[ ! -f $tmp/cancel/sweep.csv ]] || fail "a sweep.csv appeared although task $last was cancelled"
set +e
"$sweep_bin" "$spec" --merge "$tmp/cancel" --chunks $chunks >"$tmp/merge2.out" 2>&1
rc=$?
set -e
cat "$tmp/merge2.out"
scancel "$merge_job"
[[ $rc -eq 5 ]] || fail "merge after a cancelled task exited $rc, expected 5"
grep -q "shard-$last.csv: missing" "$tmp/merge2.out" || fail "the merge did not name task $last"
grep -qE -- "--array=$last " "$tmp/merge2.out" || fail "no resubmission of index $last alone"
for c in $(seq 0 $((last - 1))); do
  [[ -f $tmp/cancel/shard-$c.csv ]] || fail "shard $c missing although only $last was cancelled"
done
echo "PASS 3: cancelled task $last named by the merge; the merge job held (afterok)"
