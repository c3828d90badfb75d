#!/usr/bin/env bash
# README's main command: installs what is missing, builds spa-cli (not the tests), trains SPA-MARL
# with the built-in defaults on seeds 0, 1 and 2 for the smallest budget at which every seed passes
# the APF controller (docs/results.md, "The main command's budget"), evaluates the three runs and
# the APF controller over 2 500 seeds, then writes the report (tables, curves with APF drawn, a
# trajectory) and says what it shows.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
SPA_BUILD_TARGETS=spa-cli "$root/scripts/build.sh"
cli="${SPA_BUILD_DIR:-$root/build}/tools/spa-cli/spa-cli"
cd "$root"
episodes="${SPA_QUICKSTART_EPISODES:-20000}"
out="runs/quickstart-$(date +%Y%m%d-%H%M%S)"
start=$(date +%s)
# one single-threaded process per seed, all three at once: on two cores that ends sooner than two
# then one (the same work, shared), and a pack in one process would use one core only
"$cli" sweep --algos spa-marl --seeds 0,1,2 --pack 1 --jobs 3 --episodes "$episodes" --out "$out"
"$cli" report "$out" --out "$out/report" > "$out/summary.txt"
"$cli" plot "$out" --out "$out/figures" --trajectory-seed 3 --success-axis linear 2> "$out/plot.log" ||
  { cat "$out/plot.log" >&2; exit 1; }
minutes=$(( ($(date +%s) - start + 30) / 60 ))
echo
echo "== What you just saw ($minutes min) =="
cat "$out/summary.txt"
echo "SPA-MARL was trained for $episodes episodes on each of 3 seeds with the built-in defaults, then it and"
echo "the APF controller were evaluated on the same 2 500 unseen scenarios (the table above is aggregate.csv)."
echo "Report: $out/report/index.html (Table 1, every seed, curves with APF dashed, a trajectory)"
echo "Figures: $out/figures/convergence.svg, $out/figures/trajectory.svg"
