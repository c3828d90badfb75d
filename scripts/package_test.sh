#!/usr/bin/env bash
# The Debian package on a clean system: a fresh Debian 12 (debootstrap's minbase, in a chroot),
# `apt-get install ./spa-marl_*.deb` there, then what a user runs first: spa-cli --version,
# spa-cli evaluate --policy apf, python3 -c "import spa_marl" with no PYTHONPATH, and (with
# --example) examples/custom_env built against the package with find_package(spa). Needs root.
# Usage: scripts/package_test.sh [DEB] [--example]   (DEB: default dist/spa-marl_*.deb)
# The chroot is made once in $SPA_CHROOT (default /var/tmp/spa-bookworm) and copied per run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
deb="" example=no
for a in "$@"; do
  case "$a" in
    --example) example=yes ;;
    *) deb="$a" ;;
  esac
done
[ -n "$deb" ] || deb="$(ls "$root"/dist/spa-marl_*_amd64.deb | tail -1)"
[ -f "$deb" ] || { echo "package_test: no package '$deb' (scripts/package.sh makes it)" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "package_test: needs root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap > /dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >&2

base="${SPA_CHROOT:-/var/tmp/spa-bookworm}"
# the mirror: SPA_DEBIAN_MIRROR, else the first Debian archive this machine's apt sources use
# (deb822 .sources files' URIs, or a sources.list deb line), so that no host is named here
apt_mirror() {
  local uri
  uri="$(cat /etc/apt/sources.list.d/*.sources 2> /dev/null | awk '/^URIs:/ { for (k = 2; k <= NF; ++k) print $k }' |
         grep -v -- '-security' | head -1)"
  [ -n "$uri" ] || uri="$(awk '$1 == "deb" { for (k = 2; k <= NF; ++k) if ($k ~ /^(https?|file):/) { print $k; exit } }' \
                          /etc/apt/sources.list 2> /dev/null | grep -v -- '-security' | head -1)"
  echo "$uri"
}
mirror="${SPA_DEBIAN_MIRROR:-$(apt_mirror)}"
[ -n "$mirror" ] || { echo "package_test: no Debian mirror in /etc/apt/sources*; set SPA_DEBIAN_MIRROR" >&2; exit 2; }
if [ ! -x "$base/usr/bin/apt-get" ]; then
  echo "package_test: debootstrap bookworm into $base" >&2
  debootstrap --variant=minbase bookworm "$base" "$mirror" > /dev/null
fi
sys="$(mktemp -d /var/tmp/spa-pkgtest.XXXXXX)"
cleanup() {
  umount "$sys/proc" 2> /dev/null || true
  rm -rf "$sys"
}
trap cleanup EXIT
cp -a "$base/." "$sys/"
mount -t proc proc "$sys/proc"
cp /etc/resolv.conf "$sys/etc/resolv.conf" 2> /dev/null || true
cp "$deb" "$sys/tmp/"
in_sys() { chroot "$sys" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 "$@"; }

echo "package_test: apt-get install ./$(basename "$deb") on a fresh bookworm" >&2
in_sys apt-get update -qq
in_sys env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "/tmp/$(basename "$deb")" > "$sys/tmp/apt.log" 2>&1 ||
  { tail -30 "$sys/tmp/apt.log" >&2; exit 1; }
in_sys spa-cli --version
in_sys spa-cli evaluate --policy apf --episodes 200 --out /tmp/apf
in_sys python3 -c "import spa_marl, sys; env = spa_marl.FlockingEnv(); obs, _ = env.reset(seed=1); print('spa_marl from', spa_marl.__file__, 'with', len(obs), 'agents')"
if [ "$example" = yes ]; then
  in_sys env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends cmake ninja-build g++ > /dev/null
  cp -r "$root/examples/custom_env" "$sys/tmp/custom_env"
  in_sys cmake -S /tmp/custom_env -B /tmp/custom_env/build -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
  in_sys cmake --build /tmp/custom_env/build
  in_sys /tmp/custom_env/build/rendezvous-cli train --env rendezvous --algo spa-marl --episodes 300 --name r --runs-dir /tmp/runs
  in_sys /tmp/custom_env/build/rendezvous-cli evaluate --run /tmp/runs/r --episodes 100 --out /tmp/eval
fi
echo "package_test: PASS ($(basename "$deb") on a fresh Debian 12)"
