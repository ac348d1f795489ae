#!/usr/bin/env bash
# Installs the Debian packages MARVEL needs to build and test; idempotent, runs apt-get at most once.
set -euo pipefail

packages=(
  cmake g++ make pkg-config ninja-build clang-format clang-tidy-19 binutils
  libeigen3-dev catch2 libboost-dev libtomlplusplus-dev libcli11-dev libpng-dev
  libgpiod-dev linux-libc-dev libbenchmark-dev libopencv-dev
  # HIL bench VM (tests/hil): qemu, busybox initramfs, kernel-module builds, CAN and V4L2 tools
  qemu-system-x86 busybox-static cpio kmod xz-utils zstd gcc-12 libelf1 iproute2 can-utils
  v4l-utils
  # marvel-eval's HTML report checked in headless Chromium (tests/tools/eval), with a font for text
  chromium fonts-dejavu-core
  # Debian packages of the firmware (tools/deploy, tests/deploy): dpkg-deb, dpkg-shlibdeps, and
  # systemd-analyze to verify the unit
  dpkg dpkg-dev systemd
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: need root to install packages (run as root or install: ${missing[*]})" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
