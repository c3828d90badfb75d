#!/usr/bin/env bash
# spa-cli report: the page of a tiny sweep and of a committed summary, its refusals, and the page
# loaded in a real browser (Debian's chromium, headless) with no console error. Usage:
# report_test.sh SPA_CLI CASE [REPO_ROOT]; `browser` exits 77 (skipped) where chromium is missing.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$(readlink -f "$1")"
case_name="$2"
root="$(cd "$here/.." && pwd)"

. "$here/test_lib.sh"
enter_scratch

make_sweep() {
  expect 0 "done" "$cli" sweep --algos maddpg,spa-marl --seeds 0,1 --jobs 2 --out sw --episodes 6 \
    --eval-episodes 20 --set train.eval_every=2 --set train.eval_episodes=3 --set learner.warmup_transitions=50 \
    --set learner.noise_sigma=0.2 --threads-per-run 1
}

# count PATTERN FILE: lines of FILE matching PATTERN
count() { grep -cE -- "$1" "$2"; }

check_page() {
  local page="$1"
  [ -s "$page" ] || fail "no $page"
  for id in table1-data seeds-data budgets-data config-data convergence convergence-linear summary; do
    grep -q "id=\"$id\"" "$page" || fail "$page lacks #$id"
  done
  # self-contained: no script, no external resource (the SVG namespace is a name, not a fetch)
  grep -qiE '<script|<link|<img|<iframe|@import|url\(http' "$page" && fail "$page loads something"
  [ "$(grep -oE 'https?://[^"]*' "$page" | grep -v '^http://www.w3.org/2000/svg$' | wc -l)" -eq 0 ] ||
    fail "$page names an address: $(grep -oE 'https?://[^"]*' "$page" | sort -u | head -3)"
  # the APF controller is a table row and a dashed line in every convergence panel
  grep -q '<tr class="apf"><td>APF controller</td>' "$page" || fail "no APF row"
  [ "$(grep -o 'class="reference"' "$page" | wc -l)" -eq 4 ] || fail "expected 4 APF reference lines (2 figures x 2 panels)"
}

case "$case_name" in
  sweep)
    make_sweep
    # a pack size other than the default (every seed in one) is part of the command shown
    expect 0 "done" "$cli" sweep --algos maddpg --seeds 0,1 --pack 1 --out sw1 --episodes 3 --eval-episodes 5 \
      --set train.eval_every=3 --set train.eval_episodes=2 --set learner.warmup_transitions=50 --threads-per-run 1
    expect 0 "reaches the target" "$cli" report sw1 --out rep1
    grep -q 'spa-cli sweep --algos maddpg --seeds 0,1 --episodes 3 --eval-episodes 5 --pack 1 --set' rep1/index.html ||
      fail "the sweep command lacks --pack 1"
    expect 0 "reaches the target in .* against .* for the APF controller" "$cli" report sw --out rep
    page=rep/index.html
    check_page "$page"
    # every seed a row, both algorithms and APF in Table 1, the budget and the config difference
    for run in maddpg-s0 maddpg-s1 spa-marl-s0 spa-marl-s1; do
      [ "$(count "<tr><td>$run</td>" "$page")" -eq 2 ] || fail "$run is not in the seed and budget tables"
    done
    grep -q '<tr><td>maddpg</td><td>2</td>' "$page" && grep -q '<tr><td>spa-marl</td><td>2</td>' "$page" ||
      fail "Table 1 lacks an algorithm row"
    grep -q 'learner.noise_sigma = 0.1 by default, 0.2 now' "$page" || fail "the config difference is not shown"
    grep -q 'learner.warmup_transitions' "$page" || fail "the config difference is not shown"
    grep -q 'spa-cli sweep --algos maddpg,spa-marl --seeds 0,1 --episodes 6 --eval-episodes 20 --set' "$page" ||
      fail "the sweep command is not shown"
    grep -q 'spa-cli report sw --out rep' "$page" || fail "the report's own command is not shown"
    grep -q 'id="budgets-data"' "$page" && grep -qE '<td>6</td><td>[0-9]+</td>' "$page" || fail "no budget rows"
    # the trajectory of a trained run beside APF
    grep -q 'One evaluation episode (seed 3) played by the APF controller' "$page" || fail "no trajectory"
    [ "$(grep -o '<svg' "$page" | wc -l)" -eq 3 ] || fail "expected 3 figures"
    # the same sweep, the same page (but for the command line)
    expect 0 "reaches the target" "$cli" report sw --out rep2
    cmp <(grep -v 'spa-cli report' rep/index.html) <(grep -v 'spa-cli report' rep2/index.html) ||
      fail "two reports of one sweep differ"
    # refusals, nothing overwritten
    before=$(md5sum < "$page")
    expect 2 "already exists" "$cli" report sw --out rep
    [ "$(md5sum < "$page")" = "$before" ] || fail "index.html was overwritten"
    expect 0 "reaches the target" "$cli" report sw --out rep --force
    expect 2 "not a sweep directory" "$cli" report sw/runs --out nope
    expect 2 "is a training run, not a sweep.*spa-cli evaluate --run sw/runs/maddpg-s0" "$cli" report sw/runs/maddpg-s0 --out nope
    grep -q '<h1>Sweep report: sw (maddpg, spa-marl, env flocking)</h1>' "$page" || fail "the title does not name the sweep's algorithms"
    [ ! -e nope ] || fail "a refused report wrote output"
    rm sw/results.json
    expect 2 "aggregate the sweep first" "$cli" report sw --out nope
    [ ! -e nope ] || fail "a refused report wrote output"
    ;;
  summary)
    # a committed summary (sweep.json and results.json only): tables and curves, no trajectory
    cp -r "$root/docs/results/table1-200k" t1
    expect 0 "spa-marl reaches the target in 92.3 % of 2500 evaluation episodes .* 3 of its 3 seeds beat it" \
      "$cli" report t1 --out rep
    check_page rep/index.html
    grep -q 'has no checkpoint here' rep/index.html || fail "the missing trajectory is not explained"
    grep -q '<td>0.706<span class="se"> &plusmn; 0.009</span></td>' rep/index.html || fail "APF's success is not 0.706"
    # bold where a direction is better: success, collision, crossing, reward, flock distance; never
    # time_steps or force (a run that crashes early has fewer of both)
    [ "$(grep -o 'class="best"' rep/index.html | wc -l)" -eq 5 ] || fail "not 5 bold cells in Table 1"
    grep -q "percentage points, the standard error over seeds" <<< "$last_out" || fail "the ± has no unit"
    # the sentence when not every seed beats APF: none of them (15 000 episodes), one of three
    cp -r "$root/docs/results/table1-15k" t15
    expect 0 "for the APF controller it learns from; none of its 3 seeds beats it\.$" "$cli" report t15 --out rep15
    cp -r "$root/docs/results/priors-15k/boids" boids
    expect 0 "; 1 of its 3 seeds beats it, the others do not\.$" "$cli" report boids --out repb
    ;;
  spread_summary)
    # an mpe-spread sweep's summary: its configuration against mpe-spread's defaults (not
    # flocking's: no apf, boids, ... field "(absent) now"), the sweep line with its --env, and the
    # text table's columns in line although the reference label is longer than an algorithm's
    cp -r "$root/docs/results/spread-n3-60k" sp
    expect 0 "against 34.6 % for the nearest-landmark policy" "$cli" report sp --out rep
    page=rep/index.html
    grep -q "(absent) now" "$page" && fail "the configuration is compared with another env's defaults"
    grep -q '<tr><td>spa-marl</td><td style="text-align:left">none</td></tr>' "$page" ||
      fail "spa-marl's configuration differs from mpe-spread's defaults"
    grep -q 'spa-cli config --env mpe-spread --set learner.algo=ALGO' "$page" || fail "the defaults' command lacks --env"
    line="$(grep -o 'spa-cli sweep --algos maddpg,spa-marl[^<]*' "$page")"
    grep -q -- "--env mpe-spread" <<< "$line" || fail "the sweep line lacks --env mpe-spread: $line"
    table="$(grep -E '^(method|maddpg|spa-marl|nearest-landmark policy) +(seeds|[0-9]+|-) ' <<< "$last_out")"
    [ "$(wc -l <<< "$table")" -eq 4 ] || fail "the text table has not 4 rows: $table"
    [ "$(awk '{ print length($0) }' <<< "$table" | sort -u | wc -l)" -eq 1 ] || fail "the text table's rows differ in width: $table"
    # the line, into a fresh directory, is accepted (planned and written out, not trained: --emit slurm)
    read -ra words <<< "${line#spa-cli }"
    words[${#words[@]}-1]=again
    expect 0 "submit with" "$cli" "${words[@]}" --emit slurm
    ;;
  browser)
    browser="$(command -v chromium || command -v chromium-browser || true)"
    [ -n "$browser" ] || { echo "chromium is not installed: skipped"; exit 77; }
    cp -r "$root/docs/results/table1-200k" t1
    expect 0 "reaches the target" "$cli" report t1 --out rep
    flags=(--headless=new --no-sandbox --disable-gpu --disable-dev-shm-usage --hide-scrollbars
           --no-first-run --user-data-dir="$work/profile" --enable-logging=stderr --v=0)
    "$browser" "${flags[@]}" --dump-dom "file://$work/rep/index.html" > dom.html 2> console.log ||
      fail "chromium failed: $(tail -5 console.log)"
    # what the browser built: the tables and the figures are in its DOM
    for id in table1-data seeds-data budgets-data config-data convergence convergence-linear; do
      grep -q "id=\"$id\"" dom.html || fail "the loaded page lacks #$id"
    done
    [ "$(grep -o '<svg' dom.html | wc -l)" -ge 2 ] || fail "the loaded page has no figures"
    # no console message of the page (a bad SVG attribute or a failed load is logged as one)
    grep -E 'CONSOLE|Uncaught|Failed to load|net::ERR' console.log && fail "the page logged errors"
    "$browser" "${flags[@]}" --window-size=1280,2600 --screenshot="$work/shot.png" \
      "file://$work/rep/index.html" 2>> console.log || fail "no screenshot: $(tail -5 console.log)"
    [ "$(stat -c %s shot.png)" -gt 50000 ] || fail "the screenshot is (nearly) empty"
    [ -n "${SPA_REPORT_SCREENSHOT:-}" ] && cp shot.png "$SPA_REPORT_SCREENSHOT"
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case_name]"
