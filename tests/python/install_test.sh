#!/usr/bin/env bash
# `cmake --install` puts a working spa_marl package under the prefix (outside the build tree).
# Usage: install_test.sh <build dir> <python> <install dir relative to the prefix>
set -euo pipefail
build="$1" python="$2" rel="$3"
prefix="$(mktemp -d)"
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
cd "$prefix"
PYTHONPATH="$prefix/$rel" "$python" - "$prefix" <<'PY'
import sys
import spa_marl
assert spa_marl.__file__.startswith(sys.argv[1]), spa_marl.__file__
env = spa_marl.FlockingEnv()
obs, _ = env.reset(seed=1)
env.step(spa_marl.ApfPolicy().act(obs))
print("installed spa_marl works:", spa_marl.__file__)
PY
