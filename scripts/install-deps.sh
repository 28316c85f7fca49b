#!/usr/bin/env bash
# Installs the Debian 12 packages IMUTester needs, only those that are missing.
# Used by ./run.sh and ./test.sh; safe to run again.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  qt6-base-dev qt6-svg-dev libqt6svg6-dev libqcustomplot-dev
  libeigen3-dev libserialport-dev libfast-float-dev
  libzstd-dev liblz4-dev libbz2-dev libsqlite3-dev
  clang libclang-rt-14-dev
  xvfb xauth imagemagick poppler-utils
  desktop-file-utils appstream dpkg-dev fakeroot
  gcc-avr avr-libc avrdude simavr libsimavr-dev libelf-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "Installing missing packages: ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
