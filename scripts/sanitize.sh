#!/usr/bin/env bash
# Builds the torch-free targets (the learners too: SPA_WITH_TORCH=OFF) and their tests with
# AddressSanitizer and UndefinedBehaviorSanitizer into build-asan/ and runs them (CI runs this
# after the suite).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
build="${SPA_ASAN_BUILD_DIR:-$root/build-asan}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPA_SANITIZE=ON \
  -DSPA_BUILD_LEARN=ON -DSPA_WITH_TORCH=OFF -DSPA_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "${SPA_JOBS:-2}"
cd "$build"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --output-on-failure -j 2 --timeout 900
