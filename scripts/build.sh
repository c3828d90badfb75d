#!/usr/bin/env bash
# Configures and builds everything (Release, Ninja) into build/. Extra arguments go to CMake.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
build="${SPA_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
# two jobs: each LibTorch translation unit needs about 1 GB and 20 s. SPA_BUILD_TARGETS (e.g.
# "spa-cli") builds only those targets and what they need; by default everything, tests included.
targets=()
for t in ${SPA_BUILD_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build" -j "${SPA_JOBS:-2}" "${targets[@]}"
