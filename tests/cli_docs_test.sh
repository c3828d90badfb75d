#!/usr/bin/env bash
# docs/cli.md against `spa-cli <command> --help`, so that they cannot drift apart: every flag a
# subcommand's --help lists is documented in its section (or in "Configuration", the flags every
# config-reading command shares), every flag of a section's synopsis exists in --help, and every
# subcommand of `spa-cli --help` has a section. Usage: cli_docs_test.sh SPA_CLI DOCS/cli.md
set -uo pipefail
cli="$1"
docs="$2"
case_name=docs
fail() { echo "FAIL [$case_name]: $*" >&2; exit 1; }
# every mismatch is listed before the test fails
problems=()
problem() { problems+=("$*"); }

# the text of "## NAME" up to the next "## "
section() { awk -v h="## $1" '$0 == h { on = 1; next } on && /^## / { exit } on { print }' "$docs"; }
shared="$(section "Configuration (shared by every subcommand)")"
[ -n "$shared" ] || fail "docs/cli.md has no Configuration section"

subcommands="$("$cli" --help | awk '/^Subcommands:/ { on = 1; next } on && NF { print $1 }')"
[ -n "$subcommands" ] || fail "spa-cli --help lists no subcommand"
for cmd in $subcommands; do
  text="$(section "$cmd")"
  [ -n "$text" ] || { problem "docs/cli.md has no '## $cmd' section"; continue; }
  help="$("$cli" "$cmd" --help)" || fail "spa-cli $cmd --help failed"
  flags="$(grep -oE '^ +(-[a-zA-Z],)?--[a-z][a-z0-9-]*' <<< "$help" | grep -oE -- '--[a-z][a-z0-9-]*' | sort -u)"
  for f in $flags; do
    [ "$f" = "--help" ] && continue
    grep -qE -- "$f([^a-z0-9-]|$)" <<< "$text" || grep -qE -- "\`$f([^a-z0-9-]|$)" <<< "$shared" ||
      problem "spa-cli $cmd --help has $f, and docs/cli.md's '## $cmd' does not document it"
  done
  # the synopsis: the first code span that starts with `spa-cli <cmd>`, up to its closing backtick
  synopsis="$(tr '\n' ' ' <<< "$text" | grep -oE "\`spa-cli $cmd [^\`]*\`" | head -1)"
  [ -n "$synopsis" ] || problem "docs/cli.md's '## $cmd' has no synopsis (\`spa-cli $cmd ...\`)"
  for f in $(grep -oE -- '--[a-z][a-z0-9-]*' <<< "$synopsis" | sort -u); do
    grep -qE -- "^ +(-[a-zA-Z],)?$f([^a-z0-9-]|$)" <<< "$help" ||
      problem "docs/cli.md's synopsis of $cmd has $f, which spa-cli $cmd --help does not"
  done
  # numbers are numbers: no INT-like option shows as TEXT
  for f in --seed --seed-base --trajectory-seed --episodes --threads; do
    grep -qE -- "^ +$f TEXT" <<< "$help" && problem "spa-cli $cmd --help shows $f as TEXT"
  done
done
if [ ${#problems[@]} -gt 0 ]; then
  printf '  %s\n' "${problems[@]}" >&2
  fail "${#problems[@]} mismatch(es) between docs/cli.md and --help"
fi
echo "PASS [$case_name]"
