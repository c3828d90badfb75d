#!/usr/bin/env bash
# spa-cli export --format onnx (docs/deploy.md), one ctest entry per case.
# Usage: onnx_export_test.sh SPA_CLI PYTHON_DIR CASE   (PYTHON_DIR: the build's python/, spa_marl)
#   flocking, set, mpe_spread: a tiny run exported, checked by onnx.checker (python3-onnx) and
#     run by ONNX Runtime (onnxruntime-node, installed by scripts/setup.sh --tests) on 1 000
#     observations of the run's env, against our own actor's actions to 1e-6
#   errors: bad --format, a run without a checkpoint, an unwritable --out: refused, nothing left
# The ONNX cases exit 77 (skipped) where no Python imports onnx and spa_marl or no node and
# onnxruntime-node are found; CI installs both (scripts/setup.sh --tests).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$(readlink -f "$1")"
pydir="$(readlink -f "$2")"
case_name="$3"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
. "$here/test_lib.sh"

ort_dir="${SPA_ORT_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/spa-marl/onnxruntime-node}"
need_runtimes() {
  py=""
  for p in "${SPA_TEST_PYTHON:-}" python3 /usr/bin/python3; do
    [ -n "$p" ] && PYTHONPATH="$pydir" "$p" -c 'import onnx, spa_marl' > /dev/null 2>&1 && { py="$p"; break; }
  done
  [ -n "$py" ] || { echo "SKIPPED: no Python imports onnx and spa_marl (Debian: python3-onnx; scripts/setup.sh --tests)"; exit 77; }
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

# compare ONNX RUN [whole [num_agents]]: 1 000 observations of RUN's env, ONNX Runtime against ours
compare() {
  local model="$1" run="$2" mode="${3:-}" n="${4:-}"
  PYTHONPATH="$pydir" "$py" "$here/onnx/actor_rows.py" "$run" rows.json 1000 $n > /dev/null || fail "actor_rows.py failed"
  NODE_PATH="$ort_dir/node_modules" node "$here/onnx/ort_compare.js" "$model" rows.json 1e-6 $mode ||
    fail "ONNX Runtime's actions differ from ours ($model)"
}

tiny_train() {  # NAME ARGS...
  local name="$1"; shift
  expect 0 "done" "$cli" train --algo spa-marl --episodes 20 --name "$name" --runs-dir runs \
    --set learner.warmup_transitions=100 --set train.eval_every=10 --set train.eval_episodes=4 "$@"
}

case "$case_name" in
  flocking)
    need_runtimes
    tiny_train r
    expect 0 "wrote actor.onnx: 3 actors.*\(ONNX\)" "$cli" export --run runs/r --format onnx --out actor.onnx
    check_model actor.onnx flocking
    compare actor.onnx runs/r
    ;;
  set)
    need_runtimes
    tiny_train r --set env.num_agents=6 --set env.neighbours=4 --set learner.network=set
    expect 0 "wrote actor.onnx: 1 shared actor" "$cli" export --run runs/r --format onnx --out actor.onnx
    check_model actor.onnx flocking
    # the free 'agents' dimension: all 1 000 rows at once, and the n = 6 actor flying 12 agents
    compare actor.onnx runs/r whole
    compare actor.onnx runs/r "" 12
    ;;
  mpe_spread)
    need_runtimes
    tiny_train r --env mpe-spread
    expect 0 "wrote actor.onnx: 3 actors" "$cli" export --run runs/r --format onnx --out actor.onnx
    check_model actor.onnx mpe-spread
    compare actor.onnx runs/r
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
