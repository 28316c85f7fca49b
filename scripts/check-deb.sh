#!/usr/bin/env bash
# Builds the Debian package (cpack -G DEB) and checks that it installs into a clean Debian 12
# root with apt and that the installed programs run, after lintian finds no error or warning in
# it (issues #8, #15; not part of CI: it downloads a
# minimal bookworm with debootstrap and takes minutes). Needs root (debootstrap, chroot).
# Usage: scripts/check-deb.sh [BUILD_DIR (default build-deb)] [MIRROR (default deb.debian.org)]
# Without a reachable mirror it says so and exits 3; IMUTESTER_DEB_FALLBACK=1 then installs the
# package on this machine instead (apt-get install ./imutester_*.deb, then apt-get remove) --
# not a clean root: libraries already here hide a missing dependency.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build-deb}"
mirror="${2:-http://deb.debian.org/debian}"
export DEBIAN_FRONTEND=noninteractive

echo "== build and package in $build"
# Only the packaged programs are built (not the test suites): install does not wait for 'all'.
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DIMUTESTER_WERROR=ON
fi
cmake -S "$root" -B "$build" -DCMAKE_SKIP_INSTALL_ALL_DEPENDENCY=ON >/dev/null
cmake --build "$build" --target imutester imutester-cli imutester-sim --parallel 2
rm -f "$build"/imutester_*.deb
(cd "$build" && cpack -G DEB >/dev/null)
deb="$(ls "$build"/imutester_*.deb)"
echo "package: $deb ($(stat -c %s "$deb") bytes)"
dpkg-deb --field "$deb" Package Version Architecture Depends
dpkg-deb --contents "$deb" | awk '{ print $6 }' | grep -E '^\./usr/(bin|share/(applications|metainfo|man))/' 

# The checks run inside the target root (or on this machine for the fallback).
checks='set -e
imutester-cli --version
imutester-sim --help >/dev/null && echo "imutester-sim --help: ok"
missing=$(ldd /usr/bin/imutester /usr/bin/imutester-cli /usr/bin/imutester-sim | grep "not found" || true)
if [ -n "$missing" ]; then echo "missing libraries: $missing"; exit 1; fi
echo "ldd: every library of the three programs resolves"
printf "0\n1\n2\n3\n4\n5\n6\n7\n8\n9\n" > /tmp/ten.txt
imutester-cli adev /tmp/ten.txt --rate 1 --taus list:1 --format json'

if ! command -v debootstrap >/dev/null || ! command -v lintian >/dev/null; then
  apt-get install -y debootstrap lintian >/dev/null
fi
# Debian's own checks of the package (copyright file, doc folder, Depends, man pages, ...).
echo "== lintian"
lintian --fail-on error,warning "$deb"
echo "lintian: no errors or warnings"
target="$(mktemp -d "${TMPDIR:-/tmp}/imutester-deb-root.XXXXXX")"
cleanup() {
  for m in proc dev/pts dev; do
    umount -l "$target/$m" 2>/dev/null || true
  done
  rm -rf --one-file-system "$target"
}
trap cleanup EXIT
echo "== debootstrap bookworm (minbase) into $target from $mirror"
start=$(date +%s)
if ! debootstrap --variant=minbase bookworm "$target" "$mirror" > "$target.log" 2>&1; then
  tail -n 5 "$target.log" >&2
  echo "check-deb: debootstrap could not build a bookworm root from $mirror" >&2
  if [ "${IMUTESTER_DEB_FALLBACK:-0}" != "1" ]; then
    exit 3
  fi
  echo "== fallback: installing on this machine (NOT a clean root)"
  apt-get install -y "$deb"
  bash -c "$checks"
  apt-get remove -y imutester
  exit 0
fi
rm -f "$target.log"
echo "debootstrap took $(( $(date +%s) - start )) s"
mount -t proc proc "$target/proc"
mount --bind /dev "$target/dev"
mount --bind /dev/pts "$target/dev/pts"
cp "$deb" "$target/tmp/"
echo "== apt-get install ./$(basename "$deb") in the clean root"
start=$(date +%s)
chroot "$target" apt-get update -q >/dev/null
chroot "$target" bash -c "cd /tmp && apt-get install -y -q ./$(basename "$deb")" | tail -n 3
echo "install took $(( $(date +%s) - start )) s; $(chroot "$target" dpkg-query -W -f '${Version}' imutester) installed"
chroot "$target" bash -c "$checks"
chroot "$target" apt-get remove -y -q imutester | tail -n 1
echo "check-deb: OK: the package installs into a clean bookworm root and its programs run"
