#!/usr/bin/env bash
# A run's TensorBoard event files read by TensorBoard's own loader (tests/tensorboard/read_events.py)
# and checked against its CSVs, for a fresh run, a resumed one and a PPO run. Needs a
# tensorflow/tensorboard tree (SPA_TENSORBOARD_SRC: a checkout or a git repository, e.g. the
# project machines' mirror /work/.mirror/tensorflow+tensorboard/repo, taken when present), protoc
# and Debian's python3-protobuf and python3-absl; skipped (77) without them.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$(readlink -f "$1")"
case_name=tensorboard
. "$here/test_lib.sh"
enter_scratch
src="${SPA_TENSORBOARD_SRC:-/work/.mirror/tensorflow+tensorboard/repo}"
[ -e "$src" ] || { echo "SKIPPED: no tensorflow/tensorboard tree (set SPA_TENSORBOARD_SRC)"; exit 77; }
command -v protoc > /dev/null || { echo "SKIPPED: no protoc (apt-get install protobuf-compiler)"; exit 77; }
/usr/bin/python3 -c "import google.protobuf, absl" 2> /dev/null ||
  { echo "SKIPPED: no python3-protobuf or python3-absl"; exit 77; }
mkdir tb
if [ -d "$src/tensorboard" ]; then cp -r "$src/tensorboard" tb/
else git --git-dir="$src" archive HEAD tensorboard 2> /dev/null | tar -x -C tb || true; fi
[ -d tb/tensorboard/compat/proto ] || fail "no tensorboard/compat/proto in $src"
(cd tb && protoc --python_out=. $(find tensorboard -name "*.proto")) || fail "protoc failed"
check() { /usr/bin/python3 "$here/tensorboard/read_events.py" "$work/tb" "$1" "$2" || fail "$1's events"; }
small=(--set learner.warmup_transitions=100 --set train.eval_every=40 --set train.eval_episodes=5
       --set train.progress_window=20 --set train.save_every=50)
expect 0 "success_rate" "$cli" train --algo spa-marl --episodes 120 --name s --runs-dir runs "${small[@]}"
check runs/s 20
# killed at 70 episodes with its last checkpoint at 50 (made so: the checkpoint of a 50-episode
# run kept, the run continued to 70, the checkpoint put back), then resumed to 120: the events of
# 50-70 go, the rest are the straight run's, each once
expect 0 "success_rate" "$cli" train --algo spa-marl --episodes 50 --name r --runs-dir runs "${small[@]}"
cp runs/r/checkpoints/latest.ckpt at50.ckpt
expect 0 "success_rate" "$cli" train --resume runs/r --episodes 70
cp at50.ckpt runs/r/checkpoints/latest.ckpt
expect 0 "success_rate" "$cli" train --resume runs/r --episodes 120
[ "$(ls runs/r/tb | wc -l)" -eq 3 ] || fail "each resume did not start a new event file: $(ls runs/r/tb)"
check runs/r 20
cmp runs/s/metrics/train.csv runs/r/metrics/train.csv || fail "the resumed run's train.csv differs"
# the PPO family's columns
expect 0 "coverage_rate" "$cli" train --env mpe-spread --algo mappo --env-steps 3000 --name p --runs-dir runs \
  --set ppo.num_envs=4 --set ppo.rollout_steps=25 --set train.eval_every=20 --set train.eval_episodes=5 \
  --set train.progress_window=8
check runs/p 8
# off: no tb/
expect 0 "done" "$cli" train --algo maddpg --episodes 5 --name off --runs-dir runs --set train.tensorboard=false \
  --set train.eval_every=0
[ ! -e runs/off/tb ] || fail "train.tensorboard=false wrote tb/"
# a writer that cannot write (tb/ blocked by a file: as a full or read-only disk) is one warning;
# the training goes on and completes, its CSVs and checkpoints as ever
expect 0 "done" "$cli" train --algo maddpg --episodes 10 --name blocked --runs-dir runs --set train.eval_every=5 \
  --set train.eval_episodes=3
rm -rf runs/blocked/tb && touch runs/blocked/tb
expect 0 "no TensorBoard events" "$cli" train --resume runs/blocked --episodes 20
[ "$(wc -l < runs/blocked/metrics/train.csv)" -eq 21 ] || fail "the blocked run's train.csv is not complete"
grep -q '"status": "completed"' runs/blocked/results.json || fail "the blocked run did not complete"
echo "PASS [tensorboard]"
