#!/usr/bin/env bash
# README's main command: installs what is missing, builds, trains SPA-MARL briefly with the
# built-in defaults, then evaluates the trained actors and the APF controller over 2 500 seeds.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh"
cli="${SPA_BUILD_DIR:-$root/build}/tools/spa-cli/spa-cli"
cd "$root"
name="quickstart-$(date +%Y%m%d-%H%M%S)"
"$cli" train --algo spa-marl --episodes "${SPA_QUICKSTART_EPISODES:-2000}" --name "$name"
"$cli" evaluate --run "runs/$name"
"$cli" evaluate --policy apf --out "runs/$name/eval-apf"
