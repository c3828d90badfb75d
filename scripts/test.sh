#!/usr/bin/env bash
# README's test command: installs what is missing, builds, runs the whole suite.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh"
# what only the tests need: a real browser for the report's page (cli_report_browser)
"$root/scripts/setup.sh" --tests
cd "${SPA_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j 2 --timeout 900
