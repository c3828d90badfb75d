#!/usr/bin/env bash
# Reliability of spa-cli train: signals, SIGKILL + resume, hostile input. Usage:
#   reliability_test.sh SPA_CLI CASE
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$1"
case_name="$2"

. "$here/test_lib.sh"
enter_scratch

# a small but real training configuration: checkpoints every few episodes
tiny=(--set learner.warmup_transitions=100 --set train.save_every=4 --set train.eval_every=10
      --set train.eval_episodes=5 --set learner.buffer_capacity=20000)

# the disk-fault cases: a real run with its default buffer (its checkpoints grow with the
# buffer, episode by episode), on a tmpfs made here; skipped (77) where this machine cannot mount one
disk=(--algo spa-marl --seed 0 --set train.eval_every=50 --set train.eval_episodes=20
      --set train.save_every=100)
mnt=""
mount_tmpfs() {  # SIZE: a tmpfs at $work/mnt, unmounted on exit
  mkdir -p "$work/mnt"
  mount -t tmpfs -o "size=$1" spa-test "$work/mnt" 2>/dev/null ||
    { echo "SKIPPED: cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN)"; exit 77; }
  mnt="$work/mnt"
  trap 'umount "$mnt" 2>/dev/null; rm -rf "$work"' EXIT
}
# the reference: the same run on the ordinary disk, uninterrupted
reference() { expect 0 "done" "$cli" train "${disk[@]}" --episodes 300 --name ref --runs-dir runs; }
# same_as_reference DIR: every fixed-seed output of DIR equals the reference's
same_as_reference() {
  for f in metrics/train.csv metrics/eval.csv checkpoints/latest.ckpt checkpoints/episode_000000300.ckpt results.json; do
    cmp "runs/ref/$f" "$1/$f" || fail "$f differs from the uninterrupted run"
  done
}

# waits until FILE exists (at most ~60 s)
wait_for() { for _ in $(seq 600); do [ -e "$1" ] && return 0; sleep 0.1; done; fail "timed out waiting for $1"; }

# kill_and_resume PID DELAYS RESUME_DIR...: SIGKILLs the training PID after each delay (also
# during checkpoint writes) and resumes it, from the resume directories in turn; waits for the
# last resume, which must succeed, and requires at least 3 kills to have landed
kill_and_resume() {
  local pid="$1" delays="$2"
  shift 2
  local dirs=("$@") kills=0 rc
  for delay in $delays; do
    sleep "$delay"
    kill -9 "$pid" 2>/dev/null && kills=$((kills + 1))
    wait "$pid" 2>/dev/null
    rc=$?
    # killed (137) or already finished (0); anything else is a failed resume
    [ "$rc" -eq 137 ] || [ "$rc" -eq 0 ] || fail "a run exited $rc: $(tail -5 log)"
    "$cli" train --resume "${dirs[$((kills % ${#dirs[@]}))]}" >> log 2>&1 &
    pid=$!
  done
  wait "$pid"
  rc=$?
  [ "$rc" -eq 0 ] || fail "the last resume exited $rc: $(tail -5 log)"
  echo "killed $kills times"
  [ "$kills" -ge 3 ] || fail "only $kills kills landed; the run finished too fast to test"
}

signal_case() {
  local sig="$1" code="$2"
  "$cli" train --algo spa-marl --episodes 100000 --name r --runs-dir runs "${tiny[@]}" > log 2>&1 &
  local pid=$!
  wait_for runs/r/checkpoints/latest.ckpt
  sleep 0.5
  kill -"$sig" "$pid"
  wait "$pid"
  local rc=$?
  [ "$rc" -eq "$code" ] || fail "exit $rc after SIG$sig, expected $code: $(tail -5 log)"
  grep -q "resume" log || fail "no resume hint in the log"
  grep -q '"status": "interrupted"' runs/r/results.json || fail "results.json does not say interrupted"
  # the resumed run continues from the checkpoint and finishes
  local done_eps
  done_eps=$(sed -n 's/.*"episodes": \([0-9]*\).*/\1/p' runs/r/results.json | head -1)
  expect 0 "done" "$cli" train --resume runs/r --episodes $((done_eps + 10))
}

case "$case_name" in
  sigint) signal_case INT 130 ;;
  sigterm) signal_case TERM 143 ;;
  sigkill_resume)
    # the reference: 100 episodes straight through
    expect 0 "done" "$cli" train --algo spa-marl --episodes 100 --name ref --runs-dir runs "${tiny[@]}"
    # the same run, killed with SIGKILL at random moments (also during checkpoint writes), then
    # resumed each time; it must end byte-identical to the reference
    "$cli" train --algo spa-marl --episodes 100 --name k --runs-dir runs "${tiny[@]}" > log 2>&1 &
    pid=$!
    wait_for runs/k/config.json
    kill_and_resume "$pid" "0.01 0.3 0.05 0.7 0.15 0.4 0.25 0.6" runs/k
    cmp runs/ref/metrics/train.csv runs/k/metrics/train.csv || fail "train.csv differs from the uninterrupted run"
    cmp runs/ref/metrics/eval.csv runs/k/metrics/eval.csv || fail "eval.csv differs from the uninterrupted run"
    # resumes that change nothing leave config.json and command.txt as the run made them
    cmp runs/ref/config.json runs/k/config.json || fail "a plain resume rewrote config.json"
    [ "$(wc -l < runs/k/command.txt)" -eq 1 ] || fail "a plain resume added to command.txt"
    # no temporary file of a killed writer is left behind once the run has been resumed
    ls runs/k/*.tmp.* runs/k/checkpoints/*.tmp.* runs/k/metrics/*.tmp.* 2>/dev/null && fail "temporary files left"
    "$cli" evaluate --run runs/ref --episodes 20 --out e1 > /dev/null 2>&1 || fail "evaluate ref"
    "$cli" evaluate --run runs/k --episodes 20 --out e2 > /dev/null 2>&1 || fail "evaluate k"
    cmp e1/episodes.csv e2/episodes.csv || fail "the final policies differ"
    ;;
  concurrent_run)
    # a second process on a running run's directory exits 2 naming the holder, and changes
    # nothing; once the holder is gone (here: SIGKILL) its lock is taken over
    "$cli" train --algo spa-marl --episodes 100000 --name c --runs-dir runs "${tiny[@]}" > log 2>&1 &
    pid=$!
    wait_for runs/c/checkpoints/latest.ckpt
    grep -q "^$pid " runs/c/.lock || fail "the lock file does not name the holder"
    expect 2 "in use by pid $pid on host" "$cli" train --resume runs/c --episodes 50
    expect 2 "in use by pid $pid" "$cli" train --algo spa-marl --episodes 10 --name c --runs-dir runs --force
    [ -s runs/c/config.json ] || fail "the second process damaged the running run"
    grep -q '"episodes": 100000' runs/c/config.json || fail "the second process rewrote config.json"
    kill -9 "$pid"
    wait "$pid" 2>/dev/null || true
    expect 0 "done" "$cli" train --resume runs/c --episodes 60
    grep -q "^[0-9]* " runs/c/.lock || fail "no lock file after the takeover"
    ;;
  sigkill_resume_pack)
    # a pack of two seeds killed at random moments and resumed from one member each time:
    # both seeds end byte-identical to their own uninterrupted runs
    for s in 0 3; do
      expect 0 "done" "$cli" train --algo spa-marl --episodes 80 --seed $s --name ref$s --runs-dir runs "${tiny[@]}"
    done
    "$cli" train --algo spa-marl --episodes 80 --seeds 0,3 --name k --runs-dir runs "${tiny[@]}" > log 2>&1 &
    pid=$!
    wait_for runs/k-s3/config.json
    # resumed from one member, then the other: either resumes the whole pack
    kill_and_resume "$pid" "0.05 0.4 0.2 0.6 0.3 0.5" runs/k-s0 runs/k-s3
    for s in 0 3; do
      for f in metrics/train.csv metrics/eval.csv checkpoints/latest.ckpt; do
        cmp "runs/ref$s/$f" "runs/k-s$s/$f" || fail "seed $s: $f differs from the uninterrupted run"
      done
    done
    ;;
  existing_run_dir)
    expect 0 "done" "$cli" train --algo maddpg --episodes 3 --name r --runs-dir runs "${tiny[@]}"
    before=$(md5sum runs/r/config.json runs/r/metrics/train.csv)
    expect 2 "already exists" "$cli" train --algo maddpg --episodes 3 --name r --runs-dir runs
    [ "$(md5sum runs/r/config.json runs/r/metrics/train.csv)" = "$before" ] || fail "the run was touched"
    expect 0 "done" "$cli" train --algo maddpg --episodes 3 --name r --runs-dir runs --force "${tiny[@]}"
    ;;
  corrupted_checkpoint)
    expect 0 "done" "$cli" train --algo spa-marl --episodes 8 --name r --runs-dir runs "${tiny[@]}"
    ckpt=runs/r/checkpoints/latest.ckpt
    cp "$ckpt" good.ckpt
    head -c $(( $(stat -c %s good.ckpt) / 2 )) good.ckpt > "$ckpt"
    before=$(md5sum runs/r/metrics/train.csv) log_before=$(md5sum < runs/r/log.txt)
    expect 2 "latest.ckpt" "$cli" train --resume runs/r --episodes 20
    expect 2 "latest.ckpt" "$cli" evaluate --run runs/r --episodes 5 --out e
    [ ! -e e ] || fail "evaluate wrote output"
    [ "$(md5sum runs/r/metrics/train.csv)" = "$before" ] || fail "a failed resume touched the metrics"
    [ "$(md5sum < runs/r/log.txt)" = "$log_before" ] || fail "a refused resume wrote to log.txt"
    # one flipped byte in the middle
    cp good.ckpt "$ckpt"
    printf '\xff' | dd of="$ckpt" bs=1 seek=$(( $(stat -c %s good.ckpt) / 3 )) conv=notrunc 2>/dev/null
    expect 2 "latest.ckpt" "$cli" train --resume runs/r --episodes 20
    ;;
  mismatched_checkpoint)
    expect 0 "done" "$cli" train --algo spa-marl --episodes 3 --name a --runs-dir runs "${tiny[@]}"
    expect 0 "done" "$cli" train --algo spa-marl --episodes 3 --name b --runs-dir runs "${tiny[@]}" \
      --set 'learner.actor_hidden=[32,32]' --set env.num_agents=2
    cp runs/b/checkpoints/latest.ckpt runs/a/checkpoints/latest.ckpt
    before=$(cat runs/a/log.txt runs/a/config.json runs/a/command.txt | md5sum)
    expect 2 "another configuration|holds actors" "$cli" train --resume runs/a --episodes 10
    # a usage error writes nothing: not "resuming run directory" in log.txt, not the new budget
    [ "$(cat runs/a/log.txt runs/a/config.json runs/a/command.txt | md5sum)" = "$before" ] ||
      fail "a refused resume wrote to the run: $(tail -3 runs/a/log.txt)"
    expect 2 "another configuration|holds actors" "$cli" evaluate --run runs/a --episodes 5 --out e
    [ ! -e e ] || fail "evaluate wrote output"
    ;;
  stale_temporaries)
    # a writer killed mid-write leaves <file>.tmp.<pid>; the resume removes those whose writer is
    # gone, keeps a live process's, and says so in log.txt; and a resume that raises the budget
    # or moves the backend records it in config.json and command.txt
    expect 0 "done" "$cli" train --algo spa-marl --episodes 8 --name r --runs-dir runs "${tiny[@]}"
    sh -c 'exit 0' & gone=$!
    wait "$gone"
    sleep 60 & live=$!
    for f in checkpoints/latest.ckpt results.json metrics/train.csv; do
      head -c 1000 /dev/urandom > "runs/r/$f.tmp.$gone"
    done
    echo x > "runs/r/checkpoints/latest.ckpt.tmp.$live"
    expect 0 "done" "$cli" train --resume runs/r --episodes 12 --set learner.backend=native
    kill "$live"
    ls runs/r/*.tmp.$gone runs/r/checkpoints/*.tmp.$gone runs/r/metrics/*.tmp.$gone 2>/dev/null &&
      fail "a gone writer's temporary files are left"
    [ -e "runs/r/checkpoints/latest.ckpt.tmp.$live" ] || fail "a live process's temporary file was removed"
    [ "$(grep -c "removed .*tmp.$gone, left by a writer that is gone" runs/r/log.txt)" -eq 3 ] || fail "log.txt does not name the removals"
    grep -q '"episodes": 12' runs/r/config.json || fail "config.json does not record the resumed budget"
    grep -q "config.json rewritten for the resume: train.episodes = 8 before, 12 now" runs/r/log.txt ||
      fail "log.txt does not say what the resume changed"
    [ "$(tail -1 runs/r/command.txt)" = "$(readlink -f "$cli") train --resume runs/r --episodes 12 --set learner.backend=native" ] ||
      [ "$(tail -1 runs/r/command.txt)" = "$cli train --resume runs/r --episodes 12 --set learner.backend=native" ] ||
      fail "command.txt lacks the resume: $(cat runs/r/command.txt)"
    grep -q "learner.backend native, learner.network mlp" runs/r/log.txt || fail "log.txt does not name the backend"
    ;;
  hostile_input)
    expect 2 "algo" "$cli" train --algo dqn --episodes 3 --runs-dir runs
    expect 2 "learner.gama" "$cli" train --algo maddpg --set learner.gama=0.9 --runs-dir runs
    expect 2 "learner.gamma" "$cli" train --algo maddpg --set learner.gamma=abc --runs-dir runs
    expect 2 "buffer_capacity|batch_size" "$cli" train --algo maddpg --set learner.buffer_capacity=8 --runs-dir runs
    expect 2 "env.num_agents" "$cli" train --algo maddpg --set env.num_agents=0 --runs-dir runs
    expect 2 "env.agent_radius" "$cli" train --algo maddpg --set env.agent_radius=-0.2 --runs-dir runs
    expect 2 "episodes" "$cli" train --algo maddpg --episodes 0 --runs-dir runs
    echo '{"learner": {"lr": 0.1}}' > typo.json
    expect 2 "learner.lr" "$cli" train --algo maddpg --config typo.json --runs-dir runs
    echo '{"train": {"seed": -1}}' > neg.json
    expect 2 "train.seed" "$cli" train --algo maddpg --config neg.json --runs-dir runs
    expect 2 "no config.json|not a run" "$cli" train --resume nowhere
    [ ! -e runs ] || fail "a run directory was created: $(ls runs)"
    ;;
  disk_full_checkpoint)
    # a tmpfs that holds the run and its checkpoint at episode 100, but not that one and the next
    # beside it: sized from the same run's checkpoints on the ordinary disk
    reference
    expect 0 "done" "$cli" train "${disk[@]}" --episodes 100 --name ref100 --runs-dir runs
    at100=$(stat -c %s runs/ref100/checkpoints/latest.ckpt)
    at300=$(stat -c %s runs/ref/checkpoints/latest.ckpt)
    mount_tmpfs "$(( (at100 + at300 / 2) / 1024 ))k"
    expect 1 "cannot write checkpoint '$mnt/r/checkpoints/latest.ckpt'.*No space left on device" \
      "$cli" train "${disk[@]}" --episodes 300 --name r --runs-dir "$mnt"
    ls "$mnt/r/checkpoints" | grep -q tmp && fail "a temporary checkpoint was left behind"
    # the previous complete checkpoint survives: it is the reference's at episode 100
    grep -q '"status"' "$mnt/r/results.json" 2>/dev/null && fail "results.json claims an end"
    grep -aq '"episode":100,' "$mnt/r/checkpoints/latest.ckpt" || fail "latest.ckpt is not the one of episode 100"
    expect 0 "success" "$cli" evaluate --run "$mnt/r" --episodes 5 --out e
    mount -o remount,size=20m "$mnt" || fail "cannot grow the tmpfs"
    expect 0 "done" "$cli" train --resume "$mnt/r"
    same_as_reference "$mnt/r"
    ;;
  disk_full_csv)
    # the disk fills while only metrics rows are written: the run stops at the failed row
    mount_tmpfs 20m
    reference
    expect 0 "done" "$cli" train "${disk[@]}" --episodes 100 --name r --runs-dir "$mnt"
    cp "$mnt/r/checkpoints/latest.ckpt" at100.ckpt
    avail=$(df -k --output=avail "$mnt" | tail -1)
    dd if=/dev/zero of="$mnt/filler" bs=1k count=$((avail - 8)) 2>/dev/null
    expect 1 "cannot write '$mnt/r/metrics/(train|eval).csv': No space left on device" \
      "$cli" train --resume "$mnt/r" --episodes 300
    cmp at100.ckpt "$mnt/r/checkpoints/latest.ckpt" || fail "the checkpoint at episode 100 changed"
    rm "$mnt/filler"
    expect 0 "done" "$cli" train --resume "$mnt/r" --episodes 300
    same_as_reference "$mnt/r"
    ;;
  read_only)
    # the run's filesystem turns read-only between a run and its resumption
    mount_tmpfs 20m
    reference
    expect 0 "done" "$cli" train "${disk[@]}" --episodes 100 --name r --runs-dir "$mnt"
    mount -o remount,ro "$mnt" || fail "cannot remount read-only"
    expect 1 "'$mnt/r/.lock': Read-only file system" "$cli" train --resume "$mnt/r" --episodes 300
    mount -o remount,rw "$mnt" || fail "cannot remount read-write"
    expect 0 "done" "$cli" train --resume "$mnt/r" --episodes 300
    same_as_reference "$mnt/r"
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case_name]"
