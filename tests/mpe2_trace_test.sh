#!/usr/bin/env bash
# Records fresh MPE2 simple_spread_v3 traces (scripts/mpe2_trace.py, N = 3 and 5) from the MPE2
# source tree SPA_MPE2_DIR (with SPA_PETTINGZOO_DIR and SPA_GYMNASIUM_DIR, or those packages
# importable) and replays them through MpeSpreadEnv with the equality test of
# mpe_spread_env_test.cpp. Skipped (77) where SPA_MPE2_DIR is not set.
# Usage: mpe2_trace_test.sh MPE_SPREAD_TEST_BINARY REPO_DIR
set -euo pipefail
test_binary=$1
repo=$2
if [[ -z "${SPA_MPE2_DIR:-}" ]]; then
  echo "SPA_MPE2_DIR is not set: no MPE2 source tree to record a fresh trace from (skipped)"
  exit 77
fi
# Debian's interpreter has python3-numpy and python3-pygame; SPA_MPE2_PYTHON picks another
python=${SPA_MPE2_PYTHON:-/usr/bin/python3}
[[ -x "$python" ]] || python=python3
out=$(mktemp -d "${TMPDIR:-/tmp}/mpe2-trace-XXXXXX")
trap 'rm -rf "$out"' EXIT
for n in 3 5; do
  "$python" "$repo/scripts/mpe2_trace.py" --agents "$n" --out "$out/mpe2_spread_trace_n$n.json"
  # informational: a fresh trace differs from the committed one when MPE2's numbers changed
  # (the replay below then says whether the port still agrees)
  if "$python" - "$out/mpe2_spread_trace_n$n.json" "$repo/tests/data/mpe2_spread_trace_n$n.json" <<'PY'
import json, sys
fresh, committed = (json.load(open(p)) for p in sys.argv[1:3])
sys.exit(0 if fresh["runs"] == committed["runs"] else 1)
PY
  then
    echo "N = $n: the fresh trace's episodes equal the committed trace's"
  else
    echo "N = $n: the fresh trace's episodes differ from the committed trace's (MPE2 changed?)"
  fi
done
SPA_MPE2_TRACE_DIR="$out" "$test_binary" "[mpe2_trace]"
