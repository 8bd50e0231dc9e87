#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs the Debian packages cuboid needs to build and test, if any are missing.
# Usage: scripts/setup-deps.sh [host|cross|insns|peers]...   (default: host)
set -euo pipefail

want_host=(build-essential cmake pkg-config libeigen3-dev libusb-1.0-0-dev libgtest-dev libgmock-dev libbenchmark-dev)
# cross: the Debian cross compilers, qemu-user (ctest runs ARM binaries under it), and the
# target's libraries as Debian multiarch packages (Multi-Arch: same, they install beside the
# host's in /usr/lib/<triple>): libusb for the D435 command channel, GoogleTest for the test
# binaries. googletest (the sources in /usr/src/googletest) is the fallback that
# cmake/CuboidCrossGTest.cmake builds when no target GoogleTest package is installed.
# Eigen is header-only: the host's libeigen3-dev serves every architecture.
want_cross=(g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user googletest
            libusb-1.0-0-dev:arm64 libusb-1.0-0-dev:armhf
            libgtest-dev:arm64 libgtest-dev:armhf libgmock-dev:arm64 libgmock-dev:armhf)
# insns: scripts/count-insns.sh (callgrind on the host; the qemu plugin is built from a
# source embedded in the script, so only a host C compiler is needed beyond qemu-user).
want_insns=(valgrind qemu-user gcc)
want_peers=(libopencv-dev libpcl-dev)

sets=("$@")
[ ${#sets[@]} -eq 0 ] && sets=(host)
pkgs=()
for s in "${sets[@]}"; do
  case "$s" in
    host) pkgs+=("${want_host[@]}") ;;
    cross) pkgs+=("${want_cross[@]}") ;;
    insns) pkgs+=("${want_insns[@]}") ;;
    peers) pkgs+=("${want_peers[@]}") ;;
    *) echo "setup-deps: unknown set '$s' (host, cross, insns, peers)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
# Multiarch: a package named pkg:arch needs that dpkg architecture enabled before the
# apt-get update that fetches its index (Debian wiki, Multiarch/HOWTO).
for p in "${missing[@]}"; do
  case "$p" in
    *:*) arch=${p##*:}
         dpkg --print-foreign-architectures | grep -qx "$arch" || {
           echo "setup-deps: dpkg --add-architecture $arch" >&2
           $SUDO dpkg --add-architecture "$arch"
         } ;;
  esac
done
echo "setup-deps: installing ${missing[*]}" >&2
# Wait (up to 10 min) for another apt/dpkg on the machine instead of failing at once.
lock=(-o DPkg::Lock::Timeout=600)
$SUDO apt-get "${lock[@]}" update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get "${lock[@]}" install -y -qq --no-install-recommends "${missing[@]}" >&2
