#!/usr/bin/env bash
# README's test command: installs what is missing, builds, runs the whole suite.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh"
cd "${SPA_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j 2 --timeout 900
