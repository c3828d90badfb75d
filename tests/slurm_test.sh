#!/usr/bin/env bash
# `spa-cli sweep --emit slurm` against a real Slurm: a single-node cluster on 127.0.0.1 started
# from Debian's packages (installed here if missing), a tiny sweep submitted through submit.sh,
# its aggregate checked. Usage: slurm_test.sh SPA_CLI
# Needs root (slurmd launches jobs as their user). Exits 77 (ctest: skipped) when the cluster
# cannot be set up here; every daemon it starts is stopped by its PID on exit.
set -uo pipefail
cli="$(readlink -f "$1")"
work="$(mktemp -d /tmp/spa-slurm-test.XXXXXX)"
pids=()

skip() { echo "SKIPPED: $*"; exit 77; }
fail() {
  echo "FAIL [slurm]: $*" >&2
  for f in "$work"/*.log "$work"/sweep/logs/*; do
    [ -f "$f" ] && { echo "--- $f" >&2; tail -n 30 "$f" >&2; }
  done
  exit 1
}
cleanup() {
  local i
  # reverse start order: slurmd, slurmctld, munged; by PID only, never by name
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[$i]}" 2>/dev/null; done
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    for _ in $(seq 50); do kill -0 "${pids[$i]}" 2>/dev/null || break; sleep 0.1; done
    kill -9 "${pids[$i]}" 2>/dev/null
    wait "${pids[$i]}" 2>/dev/null
  done
  rm -rf "$work"
}
trap cleanup EXIT

[ "$(id -u)" -eq 0 ] || skip "not root: slurmd must run as root to launch jobs"
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null ||
   ! command -v munged >/dev/null; then
  command -v apt-get >/dev/null || skip "Slurm is not installed and there is no apt-get"
  echo "installing slurmctld slurmd slurm-client munge"
  DEBIAN_FRONTEND=noninteractive apt-get install -y slurmctld slurmd slurm-client munge \
    >"$work/apt.log" 2>&1 || skip "apt-get install of Slurm failed (see the output above: $(tail -n 3 "$work/apt.log"))"
fi

# --- munge, on its own socket ---------------------------------------------------------------
chmod 700 "$work"
mkdir -p "$work/munge" && chmod 700 "$work/munge"
key="$work/munge/munge.key"
if command -v mungekey >/dev/null; then
  mungekey --create --keyfile="$key" >/dev/null 2>&1 || skip "mungekey could not create a key"
else
  dd if=/dev/urandom of="$key" bs=1024 count=1 2>/dev/null
fi
chmod 600 "$key"
sock="$work/munge/munge.socket"
munged --foreground --force --socket="$sock" --key-file="$key" --pid-file="$work/munge/munged.pid" \
  --log-file="$work/munged.log" --seed-file="$work/munge/munged.seed" >"$work/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || skip "munged did not start: $(tail -n 3 "$work/munged.log" "$work/munged.out" 2>/dev/null | tr '\n' ' ')"

# --- slurm.conf for one node on 127.0.0.1 ----------------------------------------------------
free_port() {
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 20000))
    if ! ss -Htan 2>/dev/null | awk '{print $4}' | grep -qE ":$p\$"; then echo "$p"; return; fi
  done
  echo 0
}
ctld_port="$(free_port)"
slurmd_port="$(free_port)"
[ "$slurmd_port" != "$ctld_port" ] || slurmd_port=$((ctld_port + 1))
host="$(hostname -s)"
cpus="$(nproc)"
mkdir -p "$work/state" "$work/spool"
conf="$work/slurm.conf"
cat >"$conf" <<EOF
ClusterName=spatest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SlurmdParameters=config_overrides
ReturnToService=2
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus RealMemory=256 State=UNKNOWN
PartitionName=spatest Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$conf"

slurmctld -D -i -f "$conf" >"$work/slurmctld.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.2; done
scontrol ping 2>/dev/null | grep -q UP ||
  skip "slurmctld did not start: $(tail -n 3 "$work/slurmctld.log" "$work/slurmctld.out" 2>/dev/null | tr '\n' ' ')"
slurmd -D -f "$conf" -N "$host" >"$work/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 150); do
  state="$(sinfo -h -n "$host" -o %T 2>/dev/null | head -n 1)"
  [ "$state" = "idle" ] && break
  kill -0 "${pids[2]}" 2>/dev/null || break
  sleep 0.2
done
[ "$state" = "idle" ] ||
  skip "the node did not become idle (state '$state'): $(tail -n 3 "$work/slurmd.log" "$work/slurmd.out" 2>/dev/null | tr '\n' ' ')"
echo "cluster up: node $host ($cpus CPUs), slurmctld port $ctld_port, slurmd port $slurmd_port"

# --- the sweep -------------------------------------------------------------------------------
# wait_for_aggregation JOB SECONDS: until the aggregation job completed (fails otherwise)
wait_for_aggregation() {
  local deadline=$((SECONDS + $2)) agg_state reason
  while :; do
    agg_state="$(scontrol show job "$1" 2>/dev/null | grep -oE 'JobState=[A-Z_]+' | head -n 1 | cut -d= -f2)"
    reason="$(squeue -h -j "$1" -o %r 2>/dev/null)"
    case "$agg_state" in
      COMPLETED) return 0 ;;
      FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) fail "the aggregation job ended $agg_state" ;;
    esac
    [ "$reason" = "DependencyNeverSatisfied" ] && fail "an array task failed: the aggregation will never run"
    [ $SECONDS -lt $deadline ] || fail "timed out waiting for the jobs (aggregation: ${agg_state:-?} ${reason:-})"
    sleep 1
  done
}
# submit DIR OUT: submits DIR's sweep from another directory; sets array_id and agg_id
submit() {
  # submitted from another directory: the scripts must not depend on the caller's
  (cd / && bash "$1/submit.sh") >"$2" 2>&1 || fail "submit.sh failed: $(cat "$2")"
  read -r array_id agg_id < <(grep -oE "job array [0-9]+|aggregation [0-9]+" "$2" | grep -oE "[0-9]+" | tr '\n' ' ')
  [ -n "${agg_id:-}" ] || fail "could not read the job ids from: $(cat "$2")"
  echo "submitted array $array_id, aggregation $agg_id"
}
out="$work/sweep"
"$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --episodes 3 --eval-episodes 20 \
  --set train.eval_every=1 --set train.eval_episodes=3 --set learner.warmup_transitions=50 \
  --out "$out" --emit slurm >"$work/emit.out" 2>&1 || fail "--emit slurm failed: $(cat "$work/emit.out")"
grep -q "submit with: bash $out/submit.sh" "$work/emit.out" || fail "no submit command printed: $(cat "$work/emit.out")"
# packs by default: one array task per algorithm, both seeds in it
[ "$(wc -l <"$out/runs.txt")" -eq 2 ] || fail "runs.txt should list 2 packs: $(cat "$out/runs.txt")"
submit "$out" "$work/submit.out"


wait_for_aggregation "$agg_id" 150

# --- what the cluster produced ---------------------------------------------------------------
[ -s "$out/aggregate.csv" ] || fail "no aggregate.csv"
[ "$(wc -l <"$out/aggregate.csv")" -eq 4 ] || fail "aggregate.csv should have a header and 3 rows: $(cat "$out/aggregate.csv")"
for algo in spa-marl maddpg; do
  grep -qE "^$algo,2,seeds," "$out/aggregate.csv" || fail "no row '$algo' pooling 2 seeds: $(cat "$out/aggregate.csv")"
done
grep -qE "^apf,1,episodes," "$out/aggregate.csv" || fail "no apf row"
python3 - "$out/results.json" <<'EOF' || fail "results.json is incomplete"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["missing"] == [], r["missing"]
assert sorted(r["runs"]) == ["maddpg-s0", "maddpg-s1", "spa-marl-s0", "spa-marl-s1"], list(r["runs"])
for name, run in r["runs"].items():
    assert run["metrics"]["episodes"] == 20, name
    assert len(run["curve"]["episodes"]) == 3, (name, run["curve"])
for algo in ("spa-marl", "maddpg"):
    assert len(r["algorithms"][algo]["runs"]) == 2
    assert r["algorithms"][algo]["metrics"]["episodes"] == 40
EOF
for name in spa-marl-s0+1 maddpg-s0+1; do
  grep -q "slurm task ${array_id}_" "$out/logs/$name.log" || fail "logs/$name.log does not show a Slurm task"
done
for name in spa-marl-s0 spa-marl-s1 maddpg-s0 maddpg-s1; do
  [ -s "$out/runs/$name/pack.json" ] || fail "$name was not trained in a pack"
done

# --- requeue: a running array task is requeued (Slurm's SIGTERM, then a restart of the task); the
# sweep must end with the results of an uninterrupted one
rq="$work/requeue"
rq_args=(--algos spa-marl --seeds 0,1 --pack 1 --episodes 1500 --eval-episodes 50 --set train.eval_every=250
         --set train.eval_episodes=10 --set train.save_every=50)
"$cli" sweep "${rq_args[@]}" --out "$rq" --emit slurm >"$work/emit-rq.out" 2>&1 || fail "--emit slurm failed: $(cat "$work/emit-rq.out")"
submit "$rq" "$work/submit-rq.out"
task="${array_id}_0"
deadline=$((SECONDS + 60))
until [ -f "$rq/runs/spa-marl-s0/checkpoints/latest.ckpt" ]; do
  [ $SECONDS -lt $deadline ] || fail "task $task wrote no checkpoint within 60 s"
  sleep 0.2
done
[ "$(squeue -h -j "$task" -o %T 2>/dev/null)" = "RUNNING" ] || fail "task $task is not running any more: too fast to requeue"
scontrol requeue "$task" || fail "scontrol requeue $task failed"
echo "requeued $task"
# Slurm holds a requeued job back for a while before it may start again; let it start now
for _ in $(seq 50); do
  [ "$(squeue -h -j "$task" -o %T 2>/dev/null)" = "PENDING" ] && break
  sleep 0.2
done
scontrol update JobId="$task" StartTime=now >/dev/null 2>&1 || true
wait_for_aggregation "$agg_id" 240
log="$rq/logs/spa-marl-s0.log"
grep -q "interrupted" "$log" || fail "the requeued task's training was not interrupted by SIGTERM: $(tail -n 20 "$log")"
grep -q "(restart 1)" "$log" || fail "task $task did not run again after the requeue: $(tail -n 20 "$log")"
grep -q "resuming from" "$log" || fail "the requeued task did not resume its run: $(tail -n 20 "$log")"
# the reference: the same sweep, here, never interrupted
"$cli" sweep "${rq_args[@]}" --out "$work/requeue-ref" --jobs 2 >"$work/ref.out" 2>&1 || fail "the reference sweep failed: $(tail -n 5 "$work/ref.out")"
for name in spa-marl-s0 spa-marl-s1; do
  for f in metrics/train.csv metrics/eval.csv checkpoints/latest.ckpt eval/episodes.csv; do
    cmp "$work/requeue-ref/runs/$name/$f" "$rq/runs/$name/$f" || fail "$name/$f differs from the uninterrupted sweep's"
  done
done
cmp "$work/requeue-ref/aggregate.csv" "$rq/aggregate.csv" || fail "aggregate.csv differs from the uninterrupted sweep's"
echo "PASS [slurm]"
