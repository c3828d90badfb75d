#!/usr/bin/env bash
# The Debian package CPack makes from this build (cmake/SpaPackage.cmake; scripts/package.sh
# makes the release one from a build of its own): its name, its dependencies on Debian's
# packages, its files under /usr, and spa-cli and spa_marl run from its unpacked tree.
# Installing it on a fresh Debian 12 is scripts/package_test.sh (a debootstrap chroot, too slow
# for ctest). Usage: deb_test.sh <build dir>
set -uo pipefail
build="$1" case_name=deb
. "$(dirname "$0")/test_lib.sh"
scratch_dir
command -v dpkg-deb > /dev/null || { echo "SKIPPED: no dpkg-deb"; exit 77; }
(cd "$build" && cpack -G DEB -B "$work/out" > "$work/cpack.log" 2>&1) || fail "cpack: $(tail -20 "$work/cpack.log")"
version="$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")"
deb="$work/out/spa-marl_${version}_amd64.deb"
[ -f "$deb" ] || fail "no $deb: $(ls "$work/out")"
depends="$(dpkg-deb --field "$deb" Depends)"
for p in libtorch-dev libeigen3-dev nlohmann-json3-dev libspdlog-dev libcli11-dev libopenblas0-openmp python3-numpy libtorch1.13; do
  grep -qE "(^|, )$p( |,|$)" <<< "$depends" || fail "Depends lacks $p: $depends"
done
dpkg-deb --contents "$deb" | awk '{print $6}' > "$work/files"
for f in ./usr/bin/spa-cli ./usr/include/spa/core/multi_agent_env.hpp ./usr/include/spa/experiment/env_registry.hpp \
         ./usr/include/spa/spa-cli/cli.hpp ./usr/lib/cmake/spa/spaConfig.cmake ./usr/lib/libspa_core.a \
         ./usr/lib/python3/dist-packages/spa_marl/__init__.py; do
  grep -qxF "$f" "$work/files" || fail "the package lacks $f"
done
grep -q "^./usr/lib/python3/dist-packages/spa_marl/_core.*\.so$" "$work/files" || fail "the package lacks spa_marl's extension"
if grep -v "^./usr" "$work/files" | grep -v "^./$"; then fail "files outside /usr"; fi
dpkg-deb -x "$deb" "$work/root"
expect 0 "^spa-cli $version \(commit" "$work/root/usr/bin/spa-cli" --version
expect 0 "success_rate" "$work/root/usr/bin/spa-cli" evaluate --policy apf --episodes 20 --out "$work/apf"
py="$(command -v python3)"; [ -x /usr/bin/python3 ] && py=/usr/bin/python3
PYTHONPATH="$work/root/usr/lib/python3/dist-packages" "$py" -c "import spa_marl, sys; assert spa_marl.__file__.startswith(sys.argv[1]), spa_marl.__file__" "$work/root" ||
  fail "the packaged spa_marl does not import"
echo "PASS [deb]: $(basename "$deb"), $(wc -l < "$work/files") entries"
