#!/usr/bin/env bash
# `cmake --install` puts a working spa_marl package where the prefix's Debian python3 looks
# (tools/python/CMakeLists.txt). Usage: install_test.sh <build dir> <python> [<install dir>]
#   ~/.local (README's --prefix): the user site, lib/python3.X/site-packages; python3 imports it
#     with no PYTHONPATH (HOME pointed at a scratch home)
#   another prefix P: lib/python3.X/site-packages (a venv's layout), imported with PYTHONPATH
#   .../usr/local and .../usr: the layouts Debian's python3 searches there (lib/python3.X/
#     dist-packages, lib/python3/dist-packages), checked by path
# With <install dir> (SPA_PYTHON_INSTALL_DIR set by hand) only that directory under P is checked.
set -euo pipefail
build="$1" python="$2" rel="${3:-auto}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
versioned="$("$python" -c 'import sys; print(f"python{sys.version_info[0]}.{sys.version_info[1]}")')"

# imports PREFIX [PYTHONPATH]: the installed package steps an APF episode, from under PREFIX
imports() {
  (cd "$work" && PYTHONPATH="${2:-}" HOME="$work/home" "$python" - "$1" <<'PY')
import sys
import spa_marl
assert spa_marl.__file__.startswith(sys.argv[1]), (spa_marl.__file__, sys.argv[1])
env = spa_marl.FlockingEnv()
obs, _ = env.reset(seed=1)
env.step(spa_marl.ApfPolicy().act(obs))
print("installed spa_marl works:", spa_marl.__file__)
PY
}

if [ "$rel" != auto ]; then
  cmake --install "$build" --prefix "$work/p" > /dev/null
  imports "$work/p" "$work/p/$rel"
  exit 0
fi
cmake --install "$build" --prefix "$work/home/.local" > "$work/install.log"
[ -e "$work/home/.local/lib/$versioned/site-packages/spa_marl/__init__.py" ] || { echo "FAIL: not in the user site"; exit 1; }
grep -q "spa_marl (Python) in $work/home/.local/lib/$versioned/site-packages" "$work/install.log" ||
  { echo "FAIL: the install does not say where the package went: $(cat "$work/install.log")"; exit 1; }
imports "$work/home/.local"  # no PYTHONPATH: the user site is on sys.path
cmake --install "$build" --prefix "$work/p" > /dev/null
imports "$work/p" "$work/p/lib/$versioned/site-packages"
cmake --install "$build" --prefix "$work/usr/local" > /dev/null
[ -e "$work/usr/local/lib/$versioned/dist-packages/spa_marl/__init__.py" ] || { echo "FAIL: /usr/local's layout"; exit 1; }
cmake --install "$build" --prefix "$work/usr" > /dev/null
[ -e "$work/usr/lib/python3/dist-packages/spa_marl/__init__.py" ] || { echo "FAIL: /usr's layout"; exit 1; }
# what Debian's python3 searches under /usr/local and /usr: those very directories
"$python" -c 'import sys; assert any(p.endswith("/usr/local/lib/" + sys.argv[1] + "/dist-packages") for p in sys.path) or sys.prefix != "/usr", sys.path' "$versioned"
echo "PASS"
