#!/usr/bin/env bash
# `cmake --install` and the CMake package (docs/architecture.md, "Using spa-marl as a library").
# Usage: install_test.sh <build dir> <source dir> <case>
#   example:    installs into a scratch prefix, builds examples/custom_env against it with
#               find_package(spa) (outside both trees), trains SPA-MARL and MADDPG a few hundred
#               episodes on its rendezvous env and evaluates them and its controller
#   algorithm:  the same with examples/custom_algorithm, a learner family registered from
#               outside: trained, resumed, evaluated and exported on both built-in envs
#   layout:     what the prefix holds: spa-cli (whose --version names the commit), headers,
#               libraries, the package files, the Python package
#   unwritable: an install prefix that cannot be made fails naming it
set -uo pipefail
build="$1" src="$2" case_name="$3"
. "$(dirname "$0")/test_lib.sh"
scratch_dir
prefix="$work/prefix"

install_prefix() {
  cmake --install "$build" --prefix "$prefix" > "$work/install.log" 2>&1 || fail "cmake --install: $(tail -5 "$work/install.log")"
}

case "$case_name" in
  layout)
    install_prefix
    for f in bin/spa-cli include/spa/core/multi_agent_env.hpp include/spa/core/policy.hpp \
             include/spa/experiment/env_registry.hpp include/spa/spa-cli/cli.hpp \
             include/spa/flocking/flocking_env.hpp lib/libspa_core.a lib/libspa_cli.a \
             lib/cmake/spa/spaConfig.cmake lib/cmake/spa/spaConfigVersion.cmake lib/cmake/spa/spaTargets.cmake; do
      [ -e "$prefix/$f" ] || fail "the install lacks $f"
    done
    # the cli's own headers are not public
    [ ! -e "$prefix/include/spa/spa-cli/commands.hpp" ] || fail "a private header was installed"
    grep -q "spa::core" "$prefix/lib/cmake/spa/spaTargets.cmake" || fail "no spa::core in the exported targets"
    # nothing in the package points back into the source or build tree
    if grep -rl -e "$src" -e "$build" "$prefix/lib/cmake/spa"; then fail "the package files name the tree"; fi
    expect 0 "^spa-cli [0-9]+\.[0-9]+\.[0-9]+ \(commit [0-9a-f]{7,}(-dirty)?|unknown\)" "$prefix/bin/spa-cli" --version
    expect 0 "success_rate" "$prefix/bin/spa-cli" evaluate --policy apf --episodes 20 --out "$work/apf"
    ;;
  unwritable)
    # a prefix under a regular file can be made by nobody, root included
    touch "$work/file"
    out="$(cmake --install "$build" --prefix "$work/file/prefix" 2>&1)" && fail "an install under a file succeeded"
    grep -q "$work/file/prefix" <<< "$out" || fail "the error does not name the prefix: $out"
    ;;
  example)
    install_prefix
    launcher=()
    if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
    # the example sees only the prefix: not this tree's build, not its sources
    cp -r "$src/examples/custom_env" "$work/custom_env"
    cmake -S "$work/custom_env" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
          -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" > "$work/configure.log" 2>&1 ||
      fail "configuring the example: $(tail -20 "$work/configure.log")"
    cmake --build "$work/build" -j 2 > "$work/build.log" 2>&1 || fail "building the example: $(tail -30 "$work/build.log")"
    cli="$work/build/rendezvous-cli"
    expect 0 "rendezvous" "$cli" train --help
    # it calls itself by its own name, in its help, version and hints
    expect 0 "^rendezvous-cli: SPA-MARL on the registered envs \(flocking, mpe-spread, rendezvous\)" "$cli" --help
    grep -q "spa-cli" <<< "$last_out" && fail "rendezvous-cli --help says spa-cli: $last_out"
    expect 0 "^rendezvous-cli [0-9]+\.[0-9]+\.[0-9]+ \(commit" "$cli" --version
    expect 2 "unknown subcommand 'trian'; did you mean 'train'\?.*rendezvous-cli --help" "$cli" trian
    # config --fields lists the env's own fields, though its entry declares no help for them
    expect 0 "\| \`env.gather_radius\` \| \`0.15\` \|" "$cli" config --fields --env rendezvous
    grep -q '| `centroid.gain` | `4.0` |' <<< "$last_out" || fail "config --fields lacks the centroid section: $last_out"
    expect 0 "gathered_rate" "$cli" evaluate --env rendezvous --policy local-centroid --episodes 50 --out "$work/prior"
    for algo in spa-marl maddpg; do
      expect 0 "gathered_rate" "$cli" train --env rendezvous --algo "$algo" --episodes 300 --name "$algo" --runs-dir "$work/runs"
      grep -q "evaluate it with: rendezvous-cli evaluate --run" <<< "$last_out" || fail "the hint names another program"
      expect 0 "gathered_rate" "$cli" evaluate --run "$work/runs/$algo" --episodes 50 --out "$work/eval-$algo"
      grep -q '"env_name": "rendezvous"' "$work/runs/$algo/config.json" || fail "$algo's config.json does not name rendezvous"
      grep -q '"prior": "local-centroid"' "$work/runs/$algo/config.json" || fail "$algo's prior is not the env's controller"
    done
    # the env's own sections and refusals come through the registry like a built-in env's
    expect 2 "invalid env.gather_radius = -1" "$cli" evaluate --env rendezvous --policy local-centroid --set env.gather_radius=-1
    expect 2 "no config key 'apf'" "$cli" evaluate --env rendezvous --policy local-centroid --set apf.k_att=1
    # a sweep's report gives the line that makes it again with this program and its --env
    expect 0 "done" "$cli" sweep --env rendezvous --algos maddpg --seeds 0 --episodes 40 --eval-episodes 10 \
      --out "$work/sw" --set train.eval_every=20 --set train.eval_episodes=4
    expect 0 "local-centroid controller" "$cli" report "$work/sw" --out "$work/rep"
    grep -q "rendezvous-cli sweep --algos maddpg --seeds 0 --episodes 40 --eval-episodes 10 --env rendezvous" "$work/rep/index.html" ||
      fail "the report's sweep line: $(grep -o '[a-z-]*cli sweep [^<]*' "$work/rep/index.html")"
    grep -q "(absent) now" "$work/rep/index.html" && fail "the report compares with another env's defaults"
    # docs/architecture.md's program over the registry, its two files as written there
    mkdir -p "$work/step_env"
    awk '/<!-- library-example/{f=1} f && /^```cpp$/{c=1; next} c && /^```$/{c=0; f=0} c' "$src/docs/architecture.md" \
      > "$work/step_env/step_env.cpp"
    awk '/^# CMakeLists.txt beside it/{c=1} c && /^```$/{c=0} c' "$src/docs/architecture.md" > "$work/step_env/CMakeLists.txt"
    [ -s "$work/step_env/step_env.cpp" ] && [ -s "$work/step_env/CMakeLists.txt" ] || fail "no library example in docs/architecture.md"
    cmake -S "$work/step_env" -B "$work/step_env/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
          -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" > "$work/step_env.log" 2>&1 &&
      cmake --build "$work/step_env/build" >> "$work/step_env.log" 2>&1 || fail "docs/architecture.md's example: $(tail -20 "$work/step_env.log")"
    expect 0 "^mpe-spread: 4 agents, return -[0-9.]+, (covered|uncovered)$" "$work/step_env/build/step_env"
    # the built-in envs are still there
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 10 --out "$work/apf"
    ;;
  algorithm)
    # examples/custom_algorithm: a learner family registered from outside, against the prefix only
    install_prefix
    launcher=()
    if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
    cp -r "$src/examples/custom_algorithm" "$work/custom_algorithm"
    cmake -S "$work/custom_algorithm" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
          -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" > "$work/configure.log" 2>&1 ||
      fail "configuring the example: $(tail -20 "$work/configure.log")"
    cmake --build "$work/build" -j 2 > "$work/build.log" 2>&1 || fail "building the example: $(tail -30 "$work/build.log")"
    cli="$work/build/es-cli"
    expect 0 "es" "$cli" train --help
    expect 0 "coverage_rate" "$cli" train --env mpe-spread --algo es --episodes 40 --name es --runs-dir "$work/runs" \
      --set train.eval_every=20 --set train.eval_episodes=5
    head -1 "$work/runs/es/metrics/train.csv" | grep -q "accepted,return_before,return_candidate" ||
      fail "train.csv lacks the family's columns"
    expect 0 "coverage_rate" "$cli" train --resume "$work/runs/es" --episodes 60
    expect 0 "coverage_rate" "$cli" train --env mpe-spread --algo es --episodes 60 --name es2 --runs-dir "$work/runs" \
      --set train.eval_every=20 --set train.eval_episodes=5
    cmp "$work/runs/es/metrics/train.csv" "$work/runs/es2/metrics/train.csv" || fail "the resumed run differs"
    expect 0 "coverage_rate" "$cli" evaluate --run "$work/runs/es" --episodes 20 --out "$work/ev"
    expect 0 "wrote" "$cli" export --run "$work/runs/es" --format onnx --out "$work/es.onnx"
    expect 0 "success_rate" "$cli" train --algo es --episodes 10 --name fl --runs-dir "$work/runs" --set train.eval_every=5 \
      --set train.eval_episodes=3
    expect 0 "es does not read learner.tau" "$cli" train --algo es --episodes 2 --name w --runs-dir "$work/runs" \
      --set learner.tau=0.1 --set train.eval_every=0
    # another family's networks are refused by name
    expect 2 "learner.algo = es \(the es family\)" "$cli" train --algo maddpg --episodes 2 --name bad \
      --runs-dir "$work/runs" --init-from "$work/runs/fl"
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case_name]"
