#!/usr/bin/env bash
# Builds the Debian package: dist/spa-marl_<version>_amd64.deb (cmake/SpaPackage.cmake), from a
# Release build of its own (build-package/, no tests or benchmarks), installed under /usr.
# Install it with `sudo apt-get install ./dist/spa-marl_*.deb`; scripts/package_test.sh tries
# that on a fresh Debian 12 (a debootstrap chroot). Extra arguments go to CMake.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
build="${SPA_PACKAGE_BUILD_DIR:-$root/build-package}"
dist="${SPA_DIST_DIR:-$root/dist}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr \
      -DSPA_BUILD_TESTS=OFF -DSPA_BUILD_BENCHMARKS=OFF -DSPA_BUILD_PYTHON=ON "$@" > /dev/null
cmake --build "$build" -j "${SPA_JOBS:-2}"
mkdir -p "$dist"
# cpack writes its staging tree beside the package; only the .deb is kept
staging="$(mktemp -d)"
trap 'rm -rf "$staging"' EXIT
(cd "$build" && cpack -G DEB -B "$staging" > "$staging/cpack.log") || { cat "$staging/cpack.log" >&2; exit 1; }
for deb in "$staging"/*.deb; do
  mv -f "$deb" "$dist/"
  echo "package: $dist/$(basename "$deb")"
  dpkg-deb --field "$dist/$(basename "$deb")" Package Version Architecture Depends
done
