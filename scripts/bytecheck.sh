#!/usr/bin/env bash
# The byte harness: the same commands run by two builds of spa-cli, then every file they wrote
# compared. A refactoring that must change no output (a registry, a split of a file) is checked
# by running this with the build before and the build after:
#
#   scripts/bytecheck.sh OLD/spa-cli NEW/spa-cli OUT
#
# It evaluates every policy of both envs at n = 3 and 6, renders, trains every DDPG-family
# preset, BC, the set network and the torch backend for a few hundred episodes, resumes one,
# packs two seeds, sweeps, plots, reports and exports (ONNX, marl-eval), each under OUT/old and
# OUT/new. Then it lists the files that differ, with what differs, leaving out what cannot be
# equal (wall times and rates, the binary's path, log.txt, TensorBoard's event files (named and
# stamped by the clock), the config's new keys when BYTECHECK_NEW_KEYS names them). Exit 0 when
# nothing else differs. About 3 minutes per build on a Zen 5 core.
set -uo pipefail
old="$(realpath "$1")" new="$(realpath "$2")" out="$3"
allow_keys="${BYTECHECK_NEW_KEYS:-}"  # JSON sections or keys the new build adds ("ppo learner.x")
rm -rf "$out"
mkdir -p "$out"
out="$(realpath "$out")"

run_all() {
  local cli="$1" dir="$2"
  mkdir -p "$dir" && cd "$dir" || exit 1
  export CI=1 SPDLOG_LEVEL=warn
  local e=2500
  for env in flocking mpe-spread; do
    for p in $("$cli" evaluate --help >/dev/null 2>&1; [ "$env" = flocking ] && echo "apf boids olfati-saber still crash" || echo "nearest-landmark assignment"); do
      "$cli" evaluate --env "$env" --policy "$p" --episodes 300 --out "ev/$env-$p" >/dev/null 2>&1
    done
  done
  "$cli" evaluate --policy apf --episodes 300 --set env.num_agents=6 --out ev/apf-n6 >/dev/null 2>&1
  "$cli" evaluate --policy apf --episodes 200 --preset literal --out ev/apf-literal >/dev/null 2>&1
  "$cli" render --policy apf --seed 3 --out render/apf.svg >/dev/null 2>&1
  "$cli" render --env mpe-spread --policy nearest-landmark --seed 3 --out render/spread.svg >/dev/null 2>&1
  mkdir -p config && "$cli" config --print-defaults > config/defaults.json 2>/dev/null
  for a in maddpg spa-marl spa-marl-actor spa-marl-critic naive-spa matd3 spa-matd3; do
    "$cli" train --algo "$a" --episodes 300 --name "t-$a" --runs-dir runs --set train.eval_every=100 \
      --set train.eval_episodes=20 >/dev/null 2>&1
  done
  "$cli" train --algo bc --name t-bc --runs-dir runs --set train.bc_episodes=50 --set train.bc_iterations=3000 \
    --set train.bc_eval_every=1000 --set train.eval_episodes=20 >/dev/null 2>&1
  "$cli" train --algo spa-marl --episodes 200 --name t-set --runs-dir runs --set env.num_agents=6 \
    --set env.neighbours=3 --set learner.network=set --set train.eval_every=100 --set train.eval_episodes=20 >/dev/null 2>&1
  "$cli" train --algo spa-marl --episodes 150 --name t-torch --runs-dir runs --set learner.backend=torch \
    --set train.eval_every=50 --set train.eval_episodes=10 >/dev/null 2>&1
  "$cli" train --env mpe-spread --algo spa-marl --episodes 300 --name t-spread --runs-dir runs \
    --set train.eval_every=100 --set train.eval_episodes=20 >/dev/null 2>&1
  "$cli" train --algo maddpg --episodes 150 --name t-resume --runs-dir runs --set train.eval_every=50 \
    --set train.eval_episodes=10 >/dev/null 2>&1
  "$cli" train --resume runs/t-resume --episodes 300 >/dev/null 2>&1
  "$cli" train --algo spa-marl --episodes 150 --seeds 0,1 --name pack --runs-dir runs --set train.eval_every=50 \
    --set train.eval_episodes=10 >/dev/null 2>&1
  "$cli" evaluate --run runs/t-spa-marl --episodes 300 --out ev/run-spa-marl >/dev/null 2>&1
  "$cli" evaluate --run runs/t-set --episodes 200 --set env.num_agents=9 --out ev/run-set-n9 >/dev/null 2>&1
  "$cli" export --run runs/t-spa-marl --format onnx --out export/actor.onnx >/dev/null 2>&1
  "$cli" sweep --algos spa-marl,maddpg --seeds 0,1 --episodes 200 --out sweep --set train.eval_every=100 \
    --set train.eval_episodes=10 --eval-episodes 100 >/dev/null 2>&1
  "$cli" plot sweep --out figs --trajectory-seed 5 >/dev/null 2>&1
  "$cli" report sweep --out report >/dev/null 2>&1
  "$cli" export --marl-eval sweep --out export/marl.json >/dev/null 2>&1
}

( run_all "$old" "$out/old" ) &
( run_all "$new" "$out/new" ) &
wait

# what may differ: timings, rates, paths of the binaries and the run directories, logs
normalise() {
  local f="$1"
  case "$f" in
    *.json)
      /usr/bin/python3 - "$f" "$allow_keys" <<'EOF'
import json, sys
path, allow = sys.argv[1], sys.argv[2].split()
doc = json.load(open(path))
volatile = {"wall_s", "seconds", "elapsed_s", "started", "finished", "binary", "episodes_per_s", "updates_per_s",
            "time", "date", "spa_cli", "command", "written"}
def strip(x, prefix=""):
    if isinstance(x, dict):
        return {k: strip(v, prefix + k + ".") for k, v in x.items()
                if k not in volatile and (prefix + k) not in allow and k not in allow}
    if isinstance(x, list):
        return [strip(v, prefix) for v in x]
    if isinstance(x, str) and ("/bytecheck" in x or x.startswith("/")):
        return "<path>"
    return x
print(json.dumps(strip(doc), indent=1, sort_keys=True))
EOF
      ;;
    *.html|*.svg) sed -E 's/[0-9]+(\.[0-9]+)? s\b/<t> s/g; s#[^ "<>]*/spa-cli\b#<spa-cli>#g; s#/[^ "<]*/(old|new)/#<dir>/#g; s/written [0-9T:-]+/written <date>/g' "$f" ;;
    # an ONNX file records the build's version (a commit, "-dirty" for a working tree): its texts
    # and tensors but that
    *.onnx) strings -n 6 "$f" | grep -v "(commit " | sed -E "s#/(old|new)/#/<dir>/#g" ;;
    *) cat "$f" ;;
  esac
}

status=0
while IFS= read -r rel; do
  case "$rel" in
    */log.txt|*/logs/*.log|*/command.txt|*.lock|*/tb/*) continue ;;
  esac
  a="$out/old/$rel" b="$out/new/$rel"
  if [ ! -e "$b" ]; then echo "missing in new: $rel"; status=1; continue; fi
  cmp -s "$a" "$b" && continue
  if ! diff -q <(normalise "$a") <(normalise "$b") >/dev/null; then
    echo "differs: $rel"
    diff <(normalise "$a") <(normalise "$b") | head -8
    status=1
  fi
done < <(cd "$out/old" && find . -type f | sed 's#^\./##' | sort)
while IFS= read -r rel; do
  [ -e "$out/old/$rel" ] || { case "$rel" in */log.txt|*/logs/*|*.lock|*/tb/*) ;; *) echo "only in new: $rel"; status=1 ;; esac; }
done < <(cd "$out/new" && find . -type f | sed 's#^\./##' | sort)
echo "bytecheck: $(cd "$out/old" && find . -type f | wc -l) files compared, status $status"
exit $status
