#!/usr/bin/env bash
# What hostile names and paths can reach (docs/reliability.md, "Names, paths and --force").
# Usage: run_paths_test.sh SPA_CLI CASE. Each case works in a fresh temporary directory laid out as
#   P/keep.txt  P/data/keep.txt  P/runs/keep.txt  P/runs/important-run/ (a real run, `names` on)
# and after every command checks that each sentinel and the important run are untouched.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$1"
case_name="$2"
work="$(mktemp -d)"
trap 'chmod -R u+w "$work" 2>/dev/null; rm -rf "$work"' EXIT
cd "$work"

. "$here/test_lib.sh"

# a small but real training configuration
tiny=(--set learner.warmup_transitions=100 --set train.save_every=4 --set train.eval_every=4
      --set train.eval_episodes=3)

mkdir -p P/data P/runs
echo parent > P/keep.txt
echo sibling > P/data/keep.txt
echo runs > P/runs/keep.txt

important=""
make_important_run() {
  expect 0 "done" "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name important-run "${tiny[@]}"
  [ -s P/runs/important-run/checkpoints/latest.ckpt ] || fail "the important run has no checkpoint"
  important="$(cd P/runs/important-run && find . -type f ! -name .lock -print0 | sort -z | xargs -0 md5sum)"
}

sentinels_intact() {
  [ "$(cat P/keep.txt 2>/dev/null)" = parent ] || fail "P/keep.txt was lost (after: $*)"
  [ "$(cat P/data/keep.txt 2>/dev/null)" = sibling ] || fail "P/data/keep.txt was lost (after: $*)"
  [ "$(cat P/runs/keep.txt 2>/dev/null)" = runs ] || fail "P/runs/keep.txt was lost (after: $*)"
  if [ -n "$important" ]; then
    [ "$(cd P/runs/important-run 2>/dev/null && find . -type f ! -name .lock -print0 | sort -z | xargs -0 md5sum)" = \
      "$important" ] || fail "P/runs/important-run changed (after: $*)"
  fi
}

# refused CMD...: exit 2 naming PATTERN, nothing lost, nothing new outside the work tree's P
refused() {
  local pattern="$1"
  shift
  expect 2 "$pattern" "$@"
  sentinels_intact "$@"
}

long_name="$(printf 'n%.0s' $(seq 300))"
hostile_names=("." ".." "../../etc/x" "$work/absolute" "/" "a/b" "$long_name" $'new\nline' "héllo" "")

case "$case_name" in
  names)
    make_important_run
    for name in "${hostile_names[@]}"; do
      for force in "" --force; do
        refused "invalid --name" "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name "$name" $force "${tiny[@]}"
        refused "invalid --name" "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name "$name" \
          --seeds 0,1 $force "${tiny[@]}"
      done
    done
    # the messages name the value, control characters written out
    refused "invalid --name = '\.\./\.\./etc/x'" "$cli" train --algo spa-marl --runs-dir P/runs --name ../../etc/x
    refused "invalid --name = 'new\\\\nline'" "$cli" train --algo spa-marl --runs-dir P/runs --name $'new\nline'
    refused "invalid --name = 'h\\\\xC3\\\\xA9llo'" "$cli" train --algo spa-marl --runs-dir P/runs --name héllo
    [ ! -e etc ] && [ ! -e absolute ] && [ ! -e P/etc ] && [ ! -e a ] && [ ! -e P/runs/a ] ||
      fail "a hostile name created a directory"
    [ "$(ls P/runs | sort | tr '\n' ' ')" = "important-run keep.txt " ] || fail "P/runs gained: $(ls P/runs)"
    # a pack.json whose members leave the runs directory is refused, not followed
    expect 0 "done" "$cli" train --algo maddpg --episodes 3 --runs-dir P/runs --name pk --seeds 0,1 "${tiny[@]}"
    sed -i 's/"pk-s1"/"..\/..\/data"/' P/runs/pk-s0/pack.json
    refused "invalid a member of .*pack.json = '\.\./\.\./data'" "$cli" train --resume P/runs/pk-s0 --episodes 6
    # good names still work, in the runs directory the user named
    expect 0 "done" "$cli" train --algo maddpg --episodes 3 --runs-dir P/runs --name "ok.name_1-x" "${tiny[@]}"
    [ -s P/runs/ok.name_1-x/config.json ] || fail "a good name did not train"
    sentinels_intact good name
    ;;
  force)
    make_important_run
    # --force on what is not a run: the user's notes, a config.json of somebody else's, a run with
    # a file of the user's inside, a file, a link to a run
    mkdir -p P/runs/mine && echo notes > P/runs/mine/notes.txt
    refused "is not a run directory spa-cli made: it holds notes.txt" \
      "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name mine --force "${tiny[@]}"
    [ "$(cat P/runs/mine/notes.txt)" = notes ] || fail "the notes were touched"
    mkdir -p P/runs/other && echo '{"mine": true}' > P/runs/other/config.json
    refused "config.json is not a run's" \
      "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name other --force "${tiny[@]}"
    [ "$(cat P/runs/other/config.json)" = '{"mine": true}' ] || fail "the other config.json was touched"
    cp -r P/runs/important-run P/runs/annotated && echo mine > P/runs/annotated/metrics/my-notes.csv
    refused "it holds metrics/my-notes.csv" \
      "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name annotated --force "${tiny[@]}"
    [ -s P/runs/annotated/checkpoints/latest.ckpt ] && [ -s P/runs/annotated/metrics/my-notes.csv ] ||
      fail "the annotated run was touched"
    ln -s "$work/P/runs/important-run" P/runs/link
    refused "is a link" "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name link --force "${tiny[@]}"
    # --force on a real run replaces it, byte-identical to a fresh run of the same flags; the
    # periodic checkpoints of the old, longer run are gone
    expect 0 "done" "$cli" train --algo spa-marl --episodes 9 --runs-dir P/runs --name again "${tiny[@]}"
    [ -e P/runs/again/checkpoints/policy_000000008.ckpt ] || ls P/runs/again/checkpoints
    expect 0 "done" "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name again --force "${tiny[@]}"
    expect 0 "done" "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name fresh "${tiny[@]}"
    for f in config.json metrics/train.csv metrics/eval.csv checkpoints/latest.ckpt; do
      cmp P/runs/again/$f P/runs/fresh/$f || fail "--force run differs from a fresh one in $f"
    done
    # (each run's one TensorBoard event file is named by its time and process)
    [ "$(cd P/runs/again && find . -type f -not -path './tb/*' | sort)" = "$(cd P/runs/fresh && find . -type f -not -path './tb/*' | sort)" ] ||
      fail "the replaced run kept files of the old one: $(cd P/runs/again && find . -type f | sort)"
    [ "$(ls P/runs/again/tb | wc -l)" -eq 1 ] || fail "the replaced run kept the old one's event file: $(ls P/runs/again/tb)"
    # an evaluation inside a run (evaluate --run's RUN/eval) is the run's own: replaced with it
    expect 0 "success_rate" "$cli" evaluate --run P/runs/again --episodes 3
    expect 0 "done" "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name again --force "${tiny[@]}"
    [ ! -e P/runs/again/eval ] || fail "the old run's evaluation survived --force"
    # an infeasible obstacle set is refused before the run directory exists
    refused "invalid env.num_obstacles" "$cli" train --algo spa-marl --episodes 5 --runs-dir P/runs --name x \
      --set env.num_obstacles=1000
    [ ! -e P/runs/x ] || fail "a refused config created its run directory"
    sentinels_intact force
    ;;
  sweep)
    # sweep --force replaces a sweep's directory, not a folder without a manifest
    refused "is not a sweep directory \(no sweep.json\)" \
      "$cli" sweep --algos maddpg --seeds 0 --episodes 3 --out P --force
    refused "is not a sweep directory" "$cli" sweep --algos maddpg --seeds 0 --episodes 3 --out P/runs --force
    refused "is not a sweep directory" "$cli" sweep --algos maddpg --seeds 0 --episodes 3 --out . --force
    refused "--out.*expected a path" "$cli" sweep --algos maddpg --seeds 0 --episodes 3 --out "" --force
    [ ! -e P/sweep.json ] && [ ! -e P/runs/sweep.json ] && [ ! -e sweep.json ] || fail "a refused sweep wrote its manifest"
    ;;
  outputs)
    # evaluate --out --force replaces an evaluation's files only
    echo '{"my": "data"}' > P/data/metrics.json
    refused "was not written by an evaluation" "$cli" evaluate --policy apf --episodes 3 --out P/data --force
    [ "$(cat P/data/metrics.json)" = '{"my": "data"}' ] || fail "the user's metrics.json was replaced"
    echo "a,b" > P/episodes.csv
    refused "episodes.csv' was not written by an evaluation" "$cli" evaluate --policy apf --episodes 3 --out P --force
    mkdir -p P/ev/metrics.json
    refused "is not a file an evaluation wrote" "$cli" evaluate --policy apf --episodes 3 --out P/ev --force
    refused "exists and is not a file" "$cli" evaluate --policy apf --episodes 3 --out P/ev
    refused "exists and is not a directory" "$cli" evaluate --policy apf --episodes 3 --out P/keep.txt --force
    refused "--out.*expected a path" "$cli" evaluate --policy apf --episodes 3 --out ""
    # an evaluation is replaced by --force
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 3 --out P/ev2
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 4 --out P/ev2 --force
    [ "$(wc -l < P/ev2/episodes.csv)" -eq 5 ] || fail "--force did not replace the evaluation"
    # render --out and export --marl-eval --out: a folder is never a file to write
    for out in P P/data .. / .; do
      refused "is a directory; expected a file path" "$cli" render --policy apf --seed 1 --out "$out" --force
    done
    refused "already exists" "$cli" render --policy apf --seed 1 --out P/keep.txt
    ;;
  export_out)
    make_important_run
    for out in P P/data P/runs .. / . P/runs/important-run; do
      refused "is a directory; expected a file path" "$cli" export --run P/runs/important-run --out "$out" --force
    done
    refused "already exists" "$cli" export --run P/runs/important-run --out P/keep.txt
    refused "--out.*expected a path" "$cli" export --run P/runs/important-run --out ""
    ;;
  obstacles)
    # an obstacle set that cannot be placed is refused before the first reset: exit 2, at once,
    # naming the field, nothing written
    start=$(date +%s)
    refused "invalid env.num_obstacles = 1000 .*cover at least" \
      "$cli" evaluate --policy apf --episodes 5 --set env.num_obstacles=1000 --out ev
    refused "invalid env.num_obstacles = 60 .*a probe reset could not place them" \
      "$cli" evaluate --policy apf --episodes 5 --set env.num_obstacles=60 --set env.obstacle_max_restarts=3 --out ev
    # config resolves what train would (torch-free builds have no train: the force case trains)
    refused "invalid env.num_obstacles" "$cli" config --set env.num_obstacles=1000
    [ $(( $(date +%s) - start )) -lt 30 ] || fail "the refusals took $(( $(date +%s) - start )) s"
    [ ! -e ev ] && [ ! -e P/runs/x ] || fail "a refused config wrote output"
    # the paper's layout and a crowded but feasible one still evaluate
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 5 --set env.num_obstacles=30 --out ev30
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case_name]"
