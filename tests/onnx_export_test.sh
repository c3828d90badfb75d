#!/usr/bin/env bash
# spa-cli export of a run's actors (docs/deploy.md, docs/cli.md), one ctest entry per case.
# Usage: onnx_export_test.sh SPA_CLI PYTHON_DIR CASE   (PYTHON_DIR: the build's python/, spa_marl)
#   <env>_<network> (flocking_mlp, flocking_set, flocking_attention, mpe_spread_mlp,
#     mpe_spread_set, mpe_spread_attention): a small run trained, exported as ONNX (checked by
#     onnx.checker, python3-onnx, and run by ONNX Runtime, onnxruntime-node: scripts/setup.sh
#     --tests) and as a torch.load file; ONNX Runtime, FlockActor.load of the file and
#     load_policy(run).to_torch() each act on 1 000 observations from the actor's own
#     trajectories, against our actor's actions, to 1e-6 or where float32 cannot give that to
#     twice float32's own error on those rows (tests/onnx/actor_rows.py says why); a shared actor
#     also flies twice its agents. mpe-spread's metadata also flies the env by its action rule.
#   mpe_spread_mappo: the same for a MAPPO run's shared actor and its agent-id actor
#   errors: bad --format, a run without a checkpoint, an unwritable --out: refused, nothing left
# The export cases exit 77 (skipped) where no Python imports onnx, torch and spa_marl or no node
# and onnxruntime-node are found; CI installs them (scripts/setup.sh --tests).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$(readlink -f "$1")"
pydir="$(readlink -f "$2")"
case_name="$3"
. "$here/test_lib.sh"
enter_scratch

ort_dir="${SPA_ORT_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/spa-marl/onnxruntime-node}"
need_runtimes() {
  py=""
  for p in "${SPA_TEST_PYTHON:-}" python3 /usr/bin/python3; do
    [ -n "$p" ] && PYTHONPATH="$pydir" "$p" -c 'import onnx, torch, spa_marl' > /dev/null 2>&1 && { py="$p"; break; }
  done
  [ -n "$py" ] || { echo "SKIPPED: no Python imports onnx, torch and spa_marl (Debian: python3-onnx, python3-torch; scripts/setup.sh --tests)"; exit 77; }
  command -v node > /dev/null && [ -d "$ort_dir/node_modules/onnxruntime-node" ] ||
    { echo "SKIPPED: no node or no onnxruntime-node in $ort_dir (scripts/setup.sh --tests)"; exit 77; }
}

# check_model ONNX: ONNX's own checker, full (shape inference included), and the metadata
check_model() {
  PYTHONPATH="$pydir" "$py" - "$1" "$2" <<'PY' || fail "onnx.checker refused $1"
import json, sys
import onnx
m = onnx.load(sys.argv[1])
onnx.checker.check_model(m, full_check=True)
meta = {p.key: p.value for p in m.metadata_props}
assert meta["format"] == "spa-marl-actor/1", meta
assert meta["env_name"] == sys.argv[2], meta
assert meta["action_mapping"], meta
json.loads(meta["env_config"]); json.loads(meta["observation_slices"])
assert [i.name for i in m.graph.input] == ["observations"], m.graph.input
assert [o.name for o in m.graph.output] == ["actions"], m.graph.output
print("onnx.checker", onnx.__version__, "accepts", sys.argv[1], "opset", m.opset_import[0].version)
PY
}

# compare RUN [num_agents]: 1 000 observations of RUN's env (actor_rows.py), ONNX Runtime (a
# shared actor's rows n at a time and all at once), the torch.load file and to_torch() against ours
compare() {
  local run="$1" n="${2:-}" mode=""
  PYTHONPATH="$pydir" "$py" "$here/onnx/actor_rows.py" "$run" rows.json 1000 $n || fail "actor_rows.py failed"
  NODE_PATH="$ort_dir/node_modules" node "$here/onnx/ort_compare.js" actor.onnx rows.json ||
    fail "ONNX Runtime's actions differ from ours"
  if grep -q '"shared": "true"' meta.json; then
    NODE_PATH="$ort_dir/node_modules" node "$here/onnx/ort_compare.js" actor.onnx rows.json whole ||
      fail "ONNX Runtime's actions on all rows at once differ from ours"
  fi
  PYTHONPATH="$pydir" "$py" "$here/onnx/torch_compare.py" "$run" rows.json actor.pt $n ||
    fail "the torch exports' actions differ from ours"
}

# exports ENV AGENTS: both files of runs/r, the ONNX model checked, its metadata kept in meta.json
exports() {
  expect 0 "wrote actor.onnx: $2.*\(ONNX\)" "$cli" export --run runs/r --format onnx --out actor.onnx
  expect 0 "wrote actor.pt: $2.*\(torch.load\)" "$cli" export --run runs/r --out actor.pt
  check_model actor.onnx "$1"
  PYTHONPATH="$pydir" "$py" -c 'import json, sys, onnx
json.dump({p.key: p.value for p in onnx.load(sys.argv[1]).metadata_props}, open("meta.json", "w"))' actor.onnx
}

tiny_train() {  # NAME ARGS...
  local name="$1"; shift
  expect 0 "done" "$cli" train --algo spa-marl --episodes 20 --name "$name" --runs-dir runs \
    --set learner.warmup_transitions=100 --set train.eval_every=10 --set train.eval_episodes=4 "$@"
}

set6="--set env.num_agents=6 --set env.neighbours=4"
spread_set="--set env.num_agent_neighbors=2 --set env.num_landmark_neighbors=3 --set env.others_as_set=true"
case "$case_name" in
  flocking_mlp)
    need_runtimes
    tiny_train r
    exports flocking "3 actors"
    compare runs/r
    # docs/deploy.md's Node snippet, as written there, as a .js file (CommonJS: no top-level await)
    awk '/^```js$/{f=1; next} /^```$/{f=0} f' "$here/../docs/deploy.md" > run_actor.js
    [ -s run_actor.js ] || fail "no js snippet in docs/deploy.md"
    NODE_PATH="$ort_dir/node_modules" node run_actor.js > snippet.out 2>&1 || fail "docs/deploy.md's Node snippet fails: $(cat snippet.out)"
    grep -q "\[ 3, 3 \]" snippet.out || fail "docs/deploy.md's Node snippet printed: $(cat snippet.out)"
    ;;
  flocking_set | flocking_attention)
    need_runtimes
    if [ "$case_name" = flocking_set ]; then tiny_train r $set6 --set learner.network=set
    else tiny_train r $set6 --set learner.network=attention --set learner.backend=torch; fi
    exports flocking "1 shared actor"
    # the free 'agents' dimension: the n = 6 actor flying 6 and 12 agents
    compare runs/r
    compare runs/r 12
    ;;
  mpe_spread_mlp)
    need_runtimes
    # long enough for the weights to leave their initial scale: the trained actor's float32
    # error, not a fresh one's, is what the tolerance is about
    expect 0 "done" "$cli" train --env mpe-spread --algo maddpg --episodes 3000 --name r --runs-dir runs \
      --set train.eval_every=1500 --set train.eval_episodes=4
    exports mpe-spread "3 actors"
    # the metadata's action rule, followed literally, moves an agent where it says
    PYTHONPATH="$pydir" "$py" "$here/onnx/action_mapping_check.py" actor.onnx || fail "the metadata's action mapping is wrong"
    compare runs/r
    ;;
  mpe_spread_set | mpe_spread_attention)
    need_runtimes
    if [ "$case_name" = mpe_spread_set ]; then tiny_train r --env mpe-spread $spread_set --set learner.network=set
    else tiny_train r --env mpe-spread $spread_set --set learner.network=attention --set learner.backend=torch; fi
    exports mpe-spread "1 shared actor"
    compare runs/r
    compare runs/r 6
    ;;
  mpe_spread_mappo)
    # the PPO family's deterministic policy tanh(mu(o)): a shared actor, and one with agent ids,
    # which deploys as per-agent actors whose first-layer biases hold the ids' weights
    need_runtimes
    ppo=(--set ppo.num_envs=8 --set ppo.rollout_steps=25 --set train.eval_every=0)
    expect 0 "done" "$cli" train --env mpe-spread --algo mappo --env-steps 20000 --name r --runs-dir runs "${ppo[@]}"
    exports mpe-spread "1 shared actor"
    compare runs/r
    rm -rf runs/r actor.onnx actor.pt
    expect 0 "done" "$cli" train --env mpe-spread --algo mappo --env-steps 20000 --name r --runs-dir runs "${ppo[@]}" \
      --set ppo.agent_id=true
    exports mpe-spread "3 actors"
    compare runs/r
    ;;
  errors)
    tiny_train r
    expect 2 "invalid --format = tflite: expected torch \| onnx" "$cli" export --run runs/r --format tflite --out a.bin
    [ ! -e a.bin ] || fail "a refused --format left a.bin"
    expect 2 "--format goes with --run" "$cli" export --marl-eval runs --format onnx
    # a run directory whose checkpoints are gone
    cp -r runs/r runs/bare && rm -rf runs/bare/checkpoints
    out="$("$cli" export --run runs/bare --format onnx --out bare.onnx 2>&1)"; rc=$?
    [ "$rc" -eq 1 ] || [ "$rc" -eq 2 ] || fail "export of a run without a checkpoint: exit $rc -> $out"
    grep -q "runs/bare" <<< "$out" || fail "the error does not name the run: $out"
    [ ! -e bare.onnx ] || fail "a failed export left bare.onnx"
    # an --out that cannot be written: exit 1 naming it, nothing partial
    mkdir ro && chmod 555 ro
    if [ "$(id -u)" -ne 0 ]; then
      expect 1 "ro/a.onnx" "$cli" export --run runs/r --format onnx --out ro/a.onnx
    fi
    touch file
    expect 1 "file/nodir/a.onnx" "$cli" export --run runs/r --format onnx --out file/nodir/a.onnx
    ls ro | grep -q . && fail "a refused export left files in ro/: $(ls ro)"
    # an existing file is kept without --force
    expect 0 "wrote" "$cli" export --run runs/r --format onnx --out a.onnx
    cp a.onnx before.onnx
    expect 2 "already exists" "$cli" export --run runs/r --format onnx --out a.onnx
    cmp -s a.onnx before.onnx || fail "a refused export changed a.onnx"
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case_name]"
