#!/usr/bin/env bash
# spa-cli sweep tests, one ctest entry per case. Usage: sweep_test.sh SPA_CLI CASE
# Each case runs in a fresh temporary directory with tiny budgets (a few episodes, 20 evaluation
# episodes), so that every child process takes well under a second.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$(readlink -f "$1")"
case_name="$2"
work="$(mktemp -d)"
sweep_pid=""
cleanup() {
  # a sweep still running (a failed interrupt case) is stopped by its PID; it forwards the signal
  if [ -n "$sweep_pid" ] && kill -0 "$sweep_pid" 2>/dev/null; then
    kill -TERM "$sweep_pid" 2>/dev/null
    wait "$sweep_pid" 2>/dev/null
  fi
  rm -rf "$work"
}
trap cleanup EXIT
cd "$work"

. "$here/test_lib.sh"
no_files() { [ -z "$(ls -A "$work")" ] || fail "files were written: $(ls -A "$work")"; }

cfg=(--eval-episodes 20 --set train.eval_every=1 --set train.eval_episodes=3
     --set learner.warmup_transitions=50 --threads-per-run 1)
tiny=(--episodes 3 "${cfg[@]}")
runs="spa-marl-s0 spa-marl-s1 maddpg-s0 maddpg-s1"

# check_aggregate DIR: the rows of a finished 2 algos x 2 seeds sweep, and results.json
check_aggregate() {
  local dir="$1"
  [ -s "$dir/aggregate.csv" ] || fail "no $dir/aggregate.csv"
  head -n 1 "$dir/aggregate.csv" | grep -q "^algo,runs,se_over,success_rate,success_rate_se," ||
    fail "bad header: $(head -n 1 "$dir/aggregate.csv")"
  [ "$(wc -l <"$dir/aggregate.csv")" -eq 4 ] || fail "aggregate.csv: expected 3 rows: $(cat "$dir/aggregate.csv")"
  sed -n 2p "$dir/aggregate.csv" | grep -qE "^spa-marl,2,seeds,[0-9.e-]+," || fail "row 1 is not spa-marl over 2 seeds"
  sed -n 3p "$dir/aggregate.csv" | grep -qE "^maddpg,2,seeds,[0-9.e-]+," || fail "row 2 is not maddpg over 2 seeds"
  sed -n 4p "$dir/aggregate.csv" | grep -qE "^apf,1,episodes,[0-9.e-]+," || fail "row 3 is not apf"
  python3 - "$dir/results.json" <<'EOF' || fail "results.json is incomplete"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["algos"] == ["spa-marl", "maddpg", "apf"], r["algos"]
assert r["missing"] == [], r["missing"]
assert sorted(r["runs"]) == ["maddpg-s0", "maddpg-s1", "spa-marl-s0", "spa-marl-s1"], list(r["runs"])
for name, run in r["runs"].items():
    assert run["metrics"]["episodes"] == 20, name
    assert run["curve"]["episodes"] == [1, 2, 3], (name, run["curve"]["episodes"])
    assert len(run["curve"]["success_rate"]) == 3 and len(run["curve"]["reward"]) == 3, name
for algo in ("spa-marl", "maddpg"):
    a = r["algorithms"][algo]
    assert len(a["runs"]) == 2 and a["seeds"] == [0, 1], a
    assert a["metrics"]["episodes"] == 40 and "stderr" in a["metrics"]["success_rate"], a["metrics"]
assert r["algorithms"]["apf"]["metrics"]["episodes"] == 20
EOF
}

# check_marl_eval DIR FILE TASK RUNS_JSON: FILE (marl-eval's layout) holds, for each algorithm of
# RUNS_JSON ({"algo": ["run dir name", ...]}), its runs in that order, each step_j equal to row j
# of the run's metrics/eval.csv and its absolute_metrics equal to its eval/metrics.json; with
# every run present, the mean over runs is aggregate.csv's
check_marl_eval() {
  python3 - "$@" <<'EOF' || fail "$2 does not match the sweep's files"
import csv, json, sys
sweep, path, task, want = sys.argv[1], sys.argv[2], sys.argv[3], json.loads(sys.argv[4])
doc = json.load(open(path))
names = ["success_rate", "collision_rate", "crossing_rate", "reward", "flock_distance", "time_steps", "force"]
marl = {n: ("return" if n == "reward" else n) for n in names}
assert list(doc) == ["spa-flocking"], list(doc)
assert list(doc["spa-flocking"]) == [task], list(doc["spa-flocking"])
algos = doc["spa-flocking"][task]
assert list(algos) == list(want), (list(algos), list(want))
aggregate = {row["algo"]: row for row in csv.DictReader(open(f"{sweep}/aggregate.csv"))}
full = all(len(runs) == int(aggregate[a]["runs"]) for a, runs in want.items())
checked = 0
for algo, run_names in want.items():
    runs = algos[algo]
    assert list(runs) == [f"run_{k}" for k in range(len(run_names))], (algo, list(runs))
    for k, name in enumerate(run_names):
        run = runs[f"run_{k}"]
        rows = list(csv.DictReader(open(f"{sweep}/runs/{name}/metrics/eval.csv")))
        assert len(rows) >= 2, (name, rows)
        assert list(run) == [f"step_{j}" for j in range(len(rows))] + ["absolute_metrics"], (name, list(run))
        for j, row in enumerate(rows):
            step = run[f"step_{j}"]
            assert list(step) == ["step_count"] + [marl[n] for n in names], (name, j, list(step))
            # behaviour cloning counts its fit's iterations, the others env steps
            x = "iteration" if algo == "bc" else "env_steps"
            assert step["step_count"] == int(row[x]) and type(step["step_count"]) is int, (name, j)
            for n in names:
                assert step[marl[n]] == [float(row[n])], (name, j, n, step[marl[n]], row[n])
                checked += 1
        counts = [run[f"step_{j}"]["step_count"] for j in range(len(rows))]
        assert counts == sorted(counts) and counts[-1] > 0, (name, counts)
        final = json.load(open(f"{sweep}/runs/{name}/eval/metrics.json"))["metrics"]
        assert list(run["absolute_metrics"]) == [marl[n] for n in names], list(run["absolute_metrics"])
        for n in names:
            assert run["absolute_metrics"][marl[n]] == [final[n]["mean"]], (name, n)
    if full:
        for n in names:
            mean = sum(runs[r]["absolute_metrics"][marl[n]][0] for r in runs) / len(runs)
            want_mean = float(aggregate[algo][n])
            assert abs(mean - want_mean) <= 1e-9 * max(1.0, abs(want_mean)), (algo, n, mean, want_mean)
            checked += 1
assert checked > 0
print(f"{path}: {checked} numbers checked")
EOF
}

# wait_for_count FILE PATTERN N SECONDS: until N lines of FILE match PATTERN
wait_for_count() {
  local t=0
  until [ "$(grep -cE -- "$2" "$1" 2>/dev/null)" -ge "$3" ]; do
    sleep 0.1
    t=$((t + 1))
    [ "$t" -lt $(($4 * 10)) ] || fail "timed out waiting for $3 lines /$2/ in $1: $(cat "$1" 2>/dev/null)"
  done
}

case "$case_name" in
  local)
    # by default each algorithm's seeds train together: one train child per algorithm
    expect 0 "9/9 done" "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --jobs 2 --out sw "${tiny[@]}"
    check_aggregate sw
    # it ends with the aggregate as a table, not only file names
    grep -qE "^spa-marl +2 +[0-9.]+ \([0-9.]+\)" <<< "$last_out" && grep -qE "^apf +1 " <<< "$last_out" &&
      grep -q "standard error: over seeds for a learner, over episodes for apf" <<< "$last_out" ||
      fail "the sweep does not print its aggregate table: $last_out"
    [ -s sw/sweep.json ] && [ -s sw/apf/metrics.json ] || fail "no manifest or APF evaluation"
    grep -q '"pack": 2' sw/sweep.json || fail "the manifest does not record packs of 2"
    for a in spa-marl maddpg; do
      grep -q -- "--seeds 0,1 --runs-dir sw/runs --name $a" "sw/logs/$a-s0+1.log" ||
        fail "logs/$a-s0+1.log lacks the pack's train command"
    done
    for r in $runs; do
      grep -q '"status": "completed"' "sw/runs/$r/results.json" || fail "$r did not complete"
      [ -s "sw/runs/$r/pack.json" ] || fail "$r has no pack.json"
      [ -s "sw/runs/$r/eval/metrics.json" ] || fail "$r was not evaluated"
      grep -q "evaluating $r over 20 episodes" "sw/logs/$r.log" || fail "logs/$r.log lacks the evaluation"
    done
    # one start and one finish line per child, with counts: 2 packs, 4 evaluations, apf
    [ "$(grep -c "started" <<<"$last_out")" -eq 7 ] || fail "expected 7 start lines: $last_out"
    grep -qE "\[[0-9]/9 done\] finished train maddpg-s0\+1" <<<"$last_out" || fail "no counted finish line"
    # the aggregation alone gives the same files
    cp sw/aggregate.csv agg.before
    expect 0 "wrote" "$cli" sweep --out sw --aggregate-only
    cmp -s sw/aggregate.csv agg.before || fail "--aggregate-only wrote another aggregate.csv"
    expect 2 "drop --seeds" "$cli" sweep --out sw --aggregate-only --seeds 0
    # a packed run is the run trained alone: the same sweep with --pack 1 gives the same files
    expect 0 "9/9 done" "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --jobs 2 --pack 1 --out alone "${tiny[@]}"
    for r in $runs; do
      [ ! -e "alone/runs/$r/pack.json" ] || fail "--pack 1 trained $r in a pack"
      for f in metrics/train.csv metrics/eval.csv checkpoints/latest.ckpt eval/episodes.csv; do
        cmp -s "sw/runs/$r/$f" "alone/runs/$r/$f" || fail "$r/$f differs between --pack 2 and --pack 1"
      done
    done
    cmp -s sw/aggregate.csv alone/aggregate.csv || fail "the aggregates differ between --pack 2 and --pack 1"
    # and a restart with another pack size is another sweep
    expect 2 "another sweep \(pack = 2 there, 1 now\)" \
      "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --pack 1 --out sw "${tiny[@]}"
    expect 2 "invalid --pack = -1" "$cli" sweep --algos spa-marl --seeds 0 --pack -1 --out bad
    # a progress line per running training on the console (every SPA_SWEEP_PROGRESS_S seconds)
    expect 0 "done" env SPA_SWEEP_PROGRESS_S=0.2 "$cli" sweep --algos maddpg --seeds 7 --jobs 1 --out sw-progress \
      --episodes 1500 --eval-episodes 5 --set train.eval_every=500 --threads-per-run 1
    grep -qE "\[0/[0-9]+ done\] maddpg-s7: train [0-9]+/1500 ep" <<< "$last_out" ||
      fail "no progress line of the running training: $last_out"
    ;;
  curriculum)
    # one stage of a curriculum over n: each run of a set-network sweep at n = 5 starts from its
    # own seed's run of the sweep at n = 3 (--init-from), in a pack and alone
    set=(--set env.neighbours=2 --set learner.network=set)
    expect 0 "5/5 done" "$cli" sweep --algos spa-marl --seeds 0,1 --out n3 "${tiny[@]}" "${set[@]}"
    expect 0 "5/5 done" "$cli" sweep --algos spa-marl --seeds 0,1 --out n5 --init-from n3 "${tiny[@]}" \
      "${set[@]}" --set env.num_agents=5
    for s in 0 1; do
      grep -q "networks from $work/n3/runs/spa-marl-s$s/checkpoints/latest.ckpt" n5/runs/spa-marl-s$s/log.txt ||
        fail "spa-marl-s$s did not start from its own seed's run"
    done
    grep -q "\"init_from\": \"$work/n3\"" n5/sweep.json || fail "the manifest does not record --init-from"
    expect 0 "5/5 done" "$cli" sweep --algos spa-marl --seeds 0,1 --pack 1 --out alone --init-from n3 \
      "${tiny[@]}" "${set[@]}" --set env.num_agents=5
    for s in 0 1; do
      cmp -s n5/runs/spa-marl-s$s/metrics/train.csv alone/runs/spa-marl-s$s/metrics/train.csv ||
        fail "spa-marl-s$s trained alone differs from its pack's"
    done
    # a restart from another source is another sweep; a source without every run is refused
    expect 2 "init_from" "$cli" sweep --algos spa-marl --seeds 0,1 --out n5 --init-from alone "${tiny[@]}" \
      "${set[@]}" --set env.num_agents=5
    expect 2 "no run maddpg-s0" "$cli" sweep --algos maddpg --seeds 0 --out bad --init-from n3 "${tiny[@]}" "${set[@]}"
    [ ! -e bad ] || fail "a refused sweep wrote its directory"
    ;;
  restart)
    # every run alone (--pack 1), so that each has its own train log to count starts in
    tiny+=(--pack 1)
    cfg+=(--pack 1)
    expect 0 "9/9 done" "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --jobs 2 --out sw "${tiny[@]}"
    touch -d '2001-01-01 00:00:00' sw/runs/*/results.json sw/runs/*/eval/metrics.json sw/apf/metrics.json
    for r in $runs; do grep -c "^=== " "sw/logs/$r.log" >"starts.$r"; done
    # the same command again: nothing runs, every run is skipped
    expect 0 "spa-marl-s0: skipped: finished" "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --jobs 2 --out sw "${tiny[@]}"
    grep -q "started" <<<"$last_out" && fail "a child was started: $last_out"
    grep -q "apf: skipped" <<<"$last_out" || fail "the APF evaluation was not skipped"
    for r in $runs; do
      [ "$(stat -c %Y "sw/runs/$r/results.json")" = "$(date -d '2001-01-01 00:00:00' +%s)" ] ||
        fail "$r/results.json was rewritten"
      [ "$(stat -c %Y "sw/runs/$r/eval/metrics.json")" = "$(date -d '2001-01-01 00:00:00' +%s)" ] ||
        fail "$r/eval/metrics.json was rewritten"
      [ "$(grep -c "^=== " "sw/logs/$r.log")" = "$(cat "starts.$r")" ] || fail "a child of $r was started"
    done
    grep -q "skipped: finished" sw/logs/sweep.log || fail "logs/sweep.log does not say skipped"
    check_aggregate sw
    # a missing evaluation is redone, nothing else
    rm -r sw/runs/maddpg-s1/eval
    expect 0 "started evaluate maddpg-s1" "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --jobs 2 --out sw "${tiny[@]}"
    [ "$(grep -c "started" <<<"$last_out")" -eq 1 ] || fail "more than the evaluation ran: $last_out"
    check_aggregate sw
    # other arguments are refused, and change nothing
    cp sw/sweep.json manifest.before
    expect 2 "another sweep \(seeds = \[0,1\] there, \[0,1,2\] now\).*--force" \
      "$cli" sweep --algos spa-marl,maddpg --seeds 0,1,2 --out sw "${tiny[@]}"
    expect 2 "another sweep \(episodes = 3 there, 4 now\)" \
      "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --out sw "${cfg[@]}" --episodes 4
    cmp -s sw/sweep.json manifest.before || fail "a refused restart rewrote the manifest"
    # --force retrains the runs whose configuration changed
    expect 0 "retraining \(config changed: train.episodes = 3 there, 4 now\)" \
      "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --jobs 2 --out sw "${cfg[@]}" --episodes 4 --force
    grep -q '"episodes": 4' sw/sweep.json || fail "--force did not replace the manifest"
    grep -q '"episodes": 4,' sw/runs/maddpg-s0/results.json || fail "maddpg-s0 was not retrained"
    ;;
  interrupt)
    args=(--algos spa-marl,maddpg --seeds 0,1 --jobs 2 --out sw --episodes 600 --eval-episodes 20
          --set train.eval_every=200 --set train.eval_episodes=3 --set learner.warmup_transitions=50)
    started=0
    for sig in TERM INT; do
      "$cli" sweep "${args[@]}" >"out.$sig" 2>&1 &
      sweep_pid=$!
      # interrupt while two trainings are mid-run
      wait_for_count "out.$sig" "started (train|resume) " 2 30
      # a child signalled while it still loads (before main installs its handlers) dies without
      # a checkpoint: wait until both have logged their run directory, whatever the load
      started=$((started + 2))
      for _ in $(seq 600); do
        [ "$(cat sw/logs/*-s*.log 2>/dev/null | grep -c 'run directory: ')" -ge "$started" ] && break
        sleep 0.1
      done
      sleep 0.3
      kill -"$sig" "$sweep_pid"
      wait "$sweep_pid"
      rc=$?
      sweep_pid=""
      want=$([ "$sig" = TERM ] && echo 143 || echo 130)
      [ "$rc" -eq "$want" ] || fail "SIG$sig: exit $rc, expected $want: $(cat "out.$sig")"
      grep -q "interrupted train\|interrupted resume" "out.$sig" || fail "SIG$sig: no interrupted child: $(cat "out.$sig")"
      grep -q "run the same command again" "out.$sig" || fail "SIG$sig: no hint to restart"
      [ ! -e sw/aggregate.csv ] || fail "SIG$sig: an interrupted sweep aggregated"
    done
    ls sw/runs/*/checkpoints/latest.ckpt >/dev/null 2>&1 || fail "no checkpoint was written"
    grep -l '"status": "interrupted"' sw/runs/*/results.json >/dev/null || fail "no run says interrupted"
    expect 0 "resuming from" "$cli" sweep "${args[@]}"
    grep -q "9/9 done\] finished" <<<"$last_out" || fail "the restarted sweep did not finish: $last_out"
    for r in $runs; do
      grep -q '"status": "completed"' "sw/runs/$r/results.json" || fail "$r did not complete"
      grep -q '"episodes": 600,' "sw/runs/$r/results.json" || fail "$r did not train 600 episodes"
    done
    grep -qE "^spa-marl,2,seeds," sw/aggregate.csv && grep -qE "^maddpg,2,seeds," sw/aggregate.csv ||
      fail "bad aggregate: $(cat sw/aggregate.csv)"
    ;;
  failure)
    tiny+=(--pack 1)
    expect 0 "5/5 done" "$cli" sweep --algos maddpg --seeds 0,1 --jobs 1 --out sw "${tiny[@]}"
    # a corrupt checkpoint (resume fails) and a run gone (trained again after the failure)
    rm -r sw/runs/maddpg-s0/results.json sw/runs/maddpg-s0/eval sw/runs/maddpg-s1
    echo garbage >sw/runs/maddpg-s0/checkpoints/latest.ckpt
    expect 1 "FAILED resume maddpg-s0 \(exit [0-9]+\).*see sw/logs/maddpg-s0.log" \
      "$cli" sweep --algos maddpg --seeds 0,1 --jobs 1 --out sw "${tiny[@]}"
    grep -q "finished evaluate maddpg-s1" <<<"$last_out" || fail "the sweep did not continue: $last_out"
    grep -qE "resume maddpg-s0 \(exit [0-9]+; log sw/logs/maddpg-s0.log\)" <<<"$last_out" || fail "no summary: $last_out"
    grep -qE "^maddpg,1,seeds," sw/aggregate.csv || fail "the aggregate should pool the one seed left"
    grep -q '"missing": \[' sw/results.json && grep -q '"maddpg-s0"' sw/results.json || fail "maddpg-s0 not missing"
    ;;
  bad_input)
    expect 2 "invalid --algos entry 'dqn'" "$cli" sweep --algos spa-marl,dqn --seeds 0 --out sw
    expect 2 "--seeds is empty" "$cli" sweep --algos spa-marl --out sw
    expect 2 "invalid --seeds entry ''" "$cli" sweep --algos spa-marl --seeds "" --out sw
    expect 2 "invalid --seeds entry 'x'" "$cli" sweep --algos spa-marl --seeds 0,x --out sw
    expect 2 "names 1 twice" "$cli" sweep --algos spa-marl --seeds 1,1 --out sw
    expect 2 "invalid --jobs = 0" "$cli" sweep --algos spa-marl --seeds 0 --jobs 0 --out sw
    expect 2 "invalid --threads-per-run = 0" "$cli" sweep --algos spa-marl --seeds 0 --threads-per-run 0 --out sw
    expect 2 "invalid --eval-episodes = 0" "$cli" sweep --algos spa-marl --seeds 0 --eval-episodes 0 --out sw
    expect 2 "env.nope" "$cli" sweep --algos spa-marl --seeds 0 --set env.nope=1 --out sw
    expect 2 "use --algos / --seeds" "$cli" sweep --algos spa-marl --seeds 0 --set train.seed=4 --out sw
    expect 2 "nope.json" "$cli" sweep --algos spa-marl --seeds 0 --config nope.json --out sw
    expect 2 "invalid --emit = pbs" "$cli" sweep --algos spa-marl --seeds 0 --emit pbs --out sw
    expect 2 "no sweep manifest" "$cli" sweep --out sw --aggregate-only
    expect 2 "frobnicate" "$cli" sweep --algos spa-marl --seeds 0 --frobnicate
    no_files ;;
  emit_slurm)
    expect 0 "submit with: bash $work/sw/submit.sh" \
      "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --jobs 2 --out sw --emit slurm "${tiny[@]}" --set "env.num_obstacles=4"
    for f in sweep.sbatch aggregate.sbatch submit.sh; do
      [ -x "sw/$f" ] || fail "no executable sw/$f"
      bash -n "sw/$f" || fail "sw/$f has a syntax error"
    done
    # one array task per pack (by default all seeds of an algorithm)
    [ "$(cat sw/runs.txt)" = "$(printf 'spa-marl-s0+1 spa-marl 0,1\nmaddpg-s0+1 maddpg 0,1')" ] ||
      fail "bad runs.txt: $(cat sw/runs.txt)"
    grep -q "^#SBATCH --array=0-1%2$" sw/sweep.sbatch || fail "no throttled array of 2 tasks"
    grep -q "^#SBATCH --output=$work/sw/logs/" sw/sweep.sbatch || fail "the output path is not absolute"
    grep -q "^spa_cli=$cli$" sw/sweep.sbatch && grep -q "^spa_cli=$cli$" sw/aggregate.sbatch ||
      fail "the scripts do not name $cli"
    grep -q "^sweep=$work/sw$" sw/sweep.sbatch || fail "the sweep directory is not absolute"
    grep -q "sbatch --parsable .*--dependency=afterok" sw/submit.sh || fail "no dependent aggregation"
    [ ! -e sw/runs/spa-marl-s0 ] || fail "--emit slurm trained something"
    # the aggregation of a sweep that has not run says what it lacks
    expect 1 "lacks 5 evaluation" "$cli" sweep --out sw --aggregate-only
    # without Slurm, the tasks are plain bash: run each as the array would, from elsewhere
    for i in 0 1; do
      (cd / && SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_JOB_ID=7 bash "$work/sw/sweep.sbatch") || fail "task $i failed"
    done
    (cd / && bash "$work/sw/aggregate.sbatch") >agg.out 2>&1 || fail "aggregate.sbatch failed: $(cat agg.out)"
    check_aggregate sw
    [ -s sw/runs/maddpg-s1/pack.json ] || fail "maddpg-s1 was not trained in a pack"
    grep -q '"num_obstacles": 4' sw/runs/maddpg-s1/config.json || fail "the --set did not reach the run"
    grep -q '"num_obstacles": 4' sw/apf/metrics.json || fail "the --set did not reach the APF evaluation"
    # a task of a finished pack does nothing
    (SLURM_ARRAY_TASK_ID=0 bash sw/sweep.sbatch) || fail "re-running task 0 failed"
    tail -n 8 "sw/logs/spa-marl-s0+1.log" | grep -q "spa-marl-s1: skipped: finished" ||
      fail "task 0 did not skip its finished runs"
    # a task runs `spa-cli sweep --member`: the skip/resume rule is the local sweep's, not bash's
    grep -q 'exec "$spa_cli" sweep --out "$sweep" --member "$label"' sw/sweep.sbatch ||
      fail "the array task does not call spa-cli sweep --member"
    grep -q "^#SBATCH --requeue$" sw/sweep.sbatch || fail "the array is not requeueable"
    grep -q -- '--member "$label" --threads-per-run 1$' sw/sweep.sbatch || fail "the tasks retrain without --force"
    # emitted with --force, the tasks retrain runs of another configuration, as a local --force would
    expect 0 "submit with" "$cli" sweep --algos spa-marl --seeds 0 --out fz --emit slurm --force "${tiny[@]}"
    grep -q -- '--member "$label" --threads-per-run 1 --force$' fz/sweep.sbatch || fail "--force does not reach the tasks"
    # and --member checks its input like the rest
    expect 2 "invalid --member 'nope'.*spa-marl-s0\+1, maddpg-s0\+1" "$cli" sweep --out sw --member nope
    expect 2 "--member reads the sweep from DIR/sweep.json; drop --seeds" "$cli" sweep --out sw --member maddpg-s0+1 --seeds 3
    expect 2 "no sweep manifest" "$cli" sweep --out nowhere --member maddpg-s0+1
    # a task whose pack was cut short resumes it from one of its runs
    rm sw/runs/maddpg-s1/results.json sw/runs/maddpg-s1/eval/metrics.json
    (SLURM_ARRAY_TASK_ID=1 bash sw/sweep.sbatch) || fail "re-running task 1 failed"
    grep -q "resuming run directory" "sw/logs/maddpg-s0+1.log" || fail "task 1 did not resume its pack"
    [ -s sw/runs/maddpg-s1/eval/metrics.json ] || fail "task 1 did not evaluate maddpg-s1 again"
    # --pack 1: a task per run, as before packs
    expect 0 "submit with" "$cli" sweep --algos spa-marl --seeds 0,1 --pack 1 --out one --emit slurm "${tiny[@]}"
    [ "$(cat one/runs.txt)" = "$(printf 'spa-marl-s0 spa-marl 0\nspa-marl-s1 spa-marl 1')" ] ||
      fail "bad runs.txt for --pack 1: $(cat one/runs.txt)"
    # a preset travels to every child, and is part of what the sweep is
    expect 0 "submit with" "$cli" sweep --algos spa-marl --seeds 0 --preset literal --out lit --emit slurm "${tiny[@]}"
    # (array tasks read it from sweep.json through --member; the APF evaluation is given it)
    grep -q -- "--preset literal" lit/aggregate.sbatch || fail "aggregate.sbatch does not pass --preset"
    grep -q '"preset": "literal"' lit/sweep.json || fail "the manifest does not record the preset"
    ;;
  marl_eval)
    # the sweep writes marl_eval.json itself; the task is named from the runs' env (4 obstacles)
    expect 0 "marl_eval.json" "$cli" sweep --algos spa-marl,maddpg,bc --seeds 0,1 --jobs 2 --out sw "${tiny[@]}" \
      --set env.num_obstacles=4 --set train.bc_episodes=4 --set train.bc_iterations=300 --set train.bc_eval_every=100
    all='{"spa-marl": ["spa-marl-s0", "spa-marl-s1"], "maddpg": ["maddpg-s0", "maddpg-s1"], "bc": ["bc-s0", "bc-s1"]}'
    check_marl_eval sw sw/marl_eval.json n3-m4 "$all"
    python3 -c 'import json, sys; json.load(open(sys.argv[1]))["spa-flocking"]["n3-m4"]["apf"]' sw/marl_eval.json \
      2>/dev/null && fail "the APF controller is in marl_eval.json"
    # --aggregate-only writes the same file again; export writes it elsewhere, alike
    cp sw/marl_eval.json marl.before
    expect 0 "marl_eval.json" "$cli" sweep --out sw --aggregate-only
    cmp -s sw/marl_eval.json marl.before || fail "--aggregate-only wrote another marl_eval.json"
    expect 0 "wrote copy.json: 6 run" "$cli" export --marl-eval sw --out copy.json
    cmp -s copy.json sw/marl_eval.json || fail "export --marl-eval wrote another file than the sweep"
    # without --out beside the sweep's own file, not over it; then an existing file is refused
    # without --force, and left alone
    expect 0 "wrote sw/marl_eval_export.json: 6 run" "$cli" export --marl-eval sw
    cmp -s sw/marl_eval_export.json marl.before || fail "export --marl-eval wrote another file than the sweep"
    expect 2 "sw/marl_eval_export.json' already exists" "$cli" export --marl-eval sw
    expect 2 "already exists" "$cli" export --marl-eval sw --out copy.json
    cmp -s sw/marl_eval.json marl.before || fail "a refused export changed marl_eval.json"
    expect 0 "wrote sw/marl_eval_export.json" "$cli" export --marl-eval sw --force
    cmp -s sw/marl_eval_export.json marl.before || fail "export --force wrote another file"
    # a run without its evaluation is left out, with a warning; its algorithm keeps the other
    rm -r sw/runs/maddpg-s0/eval
    expect 0 "leaving out maddpg-s0: no usable evaluation" "$cli" export --marl-eval sw --out part.json
    grep -q "1 left out" <<<"$last_out" || fail "the summary does not count the run left out: $last_out"
    check_marl_eval sw part.json n3-m4 \
      '{"spa-marl": ["spa-marl-s0", "spa-marl-s1"], "maddpg": ["maddpg-s1"], "bc": ["bc-s0", "bc-s1"]}'
    # and an algorithm without any is left out entirely
    rm -r sw/runs/maddpg-s1/eval
    expect 0 "leaving out maddpg: none of its runs" "$cli" export --marl-eval sw --out part2.json
    check_marl_eval sw part2.json n3-m4 '{"spa-marl": ["spa-marl-s0", "spa-marl-s1"], "bc": ["bc-s0", "bc-s1"]}'
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case_name]"
