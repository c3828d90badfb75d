#!/usr/bin/env bash
# docs/config.md is what scripts/config_docs.sh writes from this spa-cli: a field added,
# renamed or given another default or check without the page regenerated fails here.
# Usage: config_docs_test.sh SPA_CLI SOURCE_DIR
set -uo pipefail
cli="$1" src="$2" case_name=config_docs
. "$(dirname "$0")/test_lib.sh"
scratch_dir
bash "$src/scripts/config_docs.sh" "$cli" "$work/config.md" || fail "scripts/config_docs.sh failed"
diff -u "$src/docs/config.md" "$work/config.md" > "$work/diff" ||
  fail "docs/config.md is stale (run scripts/config_docs.sh build/tools/spa-cli/spa-cli): $(head -40 "$work/diff")"
echo "PASS [config_docs]: $(grep -c '^| `' "$src/docs/config.md") fields"
