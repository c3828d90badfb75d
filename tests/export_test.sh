#!/usr/bin/env bash
# spa-cli export tests, one ctest entry per case. Usage: export_test.sh SPA_CLI PYTHON_DIR CASE
# (PYTHON_DIR: the build's python/, whose spa_marl.torch_actor.FlockActor is the one module the
# file loads into). `actor` needs a Python with PyTorch: it tries $SPA_TEST_PYTHON, python3, then
# /usr/bin/python3 (a pyenv python3 ahead on PATH may lack Debian's python3-torch) and exits 77
# (skipped) when none imports torch. Every env's and network's export against our actor on 1 000
# observations is onnx_export_test.sh's; the marl-eval export of a real sweep is sweep_test.sh's
# marl_eval case.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$(readlink -f "$1")"
pydir="$(readlink -f "$2")"
case_name="$3"

. "$here/test_lib.sh"
enter_scratch

tiny_train() {
  expect 0 "done" "$cli" train --algo spa-marl --episodes 6 --name "$1" --runs-dir runs \
    --set learner.warmup_transitions=100 --set train.eval_every=3 --set train.eval_episodes=4
}

case "$case_name" in
  actor)
    py=""
    for p in "${SPA_TEST_PYTHON:-}" python3 /usr/bin/python3; do
      [ -n "$p" ] && PYTHONPATH="$pydir" "$p" -c 'import torch, spa_marl' >/dev/null 2>&1 && { py="$p"; break; }
    done
    if [ -z "$py" ]; then
      echo "SKIPPED: no Python that imports torch and spa_marl (tried \$SPA_TEST_PYTHON, python3, /usr/bin/python3)"
      exit 77
    fi
    tiny_train r
    expect 0 "wrote actor.pt: 3 actors" "$cli" export --run runs/r --out actor.pt
    # a checkpoint named explicitly is the same file as latest's
    expect 0 "wrote" "$cli" export --run runs/r --checkpoint latest.ckpt --out named.pt
    cmp -s actor.pt named.pt || fail "--checkpoint latest.ckpt wrote another file than latest"
    # refused without --force, and left as it was
    expect 2 "already exists" "$cli" export --run runs/r --out actor.pt
    cmp -s actor.pt named.pt || fail "a refused export changed actor.pt"
    expect 0 "wrote" "$cli" export --run runs/r --out actor.pt --force
    # spa-cli's own actions: every step of three episodes, with the observations they came from
    for s in 1 2 3; do
      expect 0 "wrote" "$cli" render --run runs/r --seed "$s" --out "ep$s.svg" --json "ep$s.json"
    done
    PYTHONPATH="$pydir" "$py" - actor.pt runs/r/config.json ep1.json ep2.json ep3.json <<'EOF' || fail "the exported actors differ"
import json, sys
import torch
from spa_marl.torch_actor import FlockActor  # the one definition (docs/cli.md shows it)

d = torch.load(sys.argv[1])
assert type(d) is dict, type(d)
assert sorted(d) == ["act_dim", "format", "hidden", "num_agents", "obs_dim", "shared", "state_dict"], sorted(d)
assert d["shared"] is False, d["shared"]
assert d["format"] == "spa-marl-actor/1", d["format"]
cfg = json.load(open(sys.argv[2]))
env = cfg["env"]
assert d["num_agents"] == env["num_agents"], d["num_agents"]
assert d["obs_dim"] == 2 + 2 * (env["num_agents"] - 1) + env["num_rays"] + 2, d["obs_dim"]
assert d["act_dim"] == (3 if env["action_mode"] == "polar_vector" else 2), d["act_dim"]
assert d["hidden"] == cfg["learner"]["actor_hidden"], (d["hidden"], cfg["learner"]["actor_hidden"])
assert all(type(x) is int for x in [d["num_agents"], d["obs_dim"], d["act_dim"], *d["hidden"]])
sd = d["state_dict"]
assert all(v.dtype == torch.float32 for v in sd.values())
net = FlockActor(d["num_agents"], d["obs_dim"], d["act_dim"], d["hidden"], d["shared"])
assert list(sd) == list(net.state_dict()), (list(sd), list(net.state_dict()))
net.load_state_dict(sd, strict=True)
worst, count = 0.0, 0
with torch.no_grad():
    for path in sys.argv[3:]:
        steps = json.load(open(path))["steps"]
        obs = torch.tensor([s["observations"] for s in steps], dtype=torch.float32)      # [T, n, obs]
        want = torch.tensor([s["actions"] for s in steps], dtype=torch.float64)          # [T, n, act]
        assert obs.shape[1:] == (d["num_agents"], d["obs_dim"]), obs.shape
        # the whole episode as one batch, and its first steps one at a time (as a controller would)
        got = net(obs).double()
        worst = max(worst, (got - want).abs().max().item())
        for t in range(min(5, len(steps))):
            worst = max(worst, (net(obs[t]).double() - want[t]).abs().max().item())
        count += want.numel()
# spa-cli's tanh is a rational approximation with |error| < 1e-6 (libspa/nn/fast_math.hpp)
print(f"{count} action components, largest difference {worst:.3g}")
assert worst <= 1e-6, worst
EOF
    ;;
  errors)
    tiny_train r
    expect 2 "one of --run RUN or --marl-eval DIR is required" "$cli" export --out a.pt
    expect 2 "exclude each other" "$cli" export --run runs/r --marl-eval runs --out a.pt
    expect 2 "--run needs --out" "$cli" export --run runs/r
    expect 2 "--run 'nowhere': not a run directory" "$cli" export --run nowhere --out a.pt
    # a run directory whose checkpoint is gone
    mkdir -p gone && cp runs/r/config.json gone/
    expect 2 "gone/checkpoints/latest.ckpt" "$cli" export --run gone --out a.pt
    expect 2 "invalid --checkpoint = nope.ckpt" "$cli" export --run runs/r --checkpoint nope.ckpt --out a.pt
    echo garbage >bad.ckpt
    expect 2 "bad.ckpt" "$cli" export --run runs/r --checkpoint bad.ckpt --out a.pt
    # a directory that is not a sweep (here a run directory), and one that does not exist
    expect 2 "--marl-eval 'runs/r': not a sweep directory \(no runs/r/sweep.json\)" \
      "$cli" export --marl-eval runs/r
    expect 2 "--marl-eval 'nowhere': not a sweep directory" "$cli" export --marl-eval nowhere --out m.json
    expect 2 "--checkpoint goes with --run" "$cli" export --marl-eval runs/r --checkpoint latest
    [ ! -e a.pt ] && [ ! -e m.json ] && [ ! -e runs/r/marl_eval.json ] && [ ! -e nowhere ] ||
      fail "a refused export wrote something: $(ls -R)"
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case_name]"
