#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs the Debian packages cuboid needs to build and test, if any are missing.
# Usage: scripts/setup-deps.sh [host|cross|peers]...   (default: host)
set -euo pipefail

want_host=(build-essential cmake pkg-config libeigen3-dev libusb-1.0-0-dev libgtest-dev libgmock-dev libbenchmark-dev)
want_cross=(g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user)
want_peers=(libopencv-dev libpcl-dev)

sets=("$@")
[ ${#sets[@]} -eq 0 ] && sets=(host)
pkgs=()
for s in "${sets[@]}"; do
  case "$s" in
    host) pkgs+=("${want_host[@]}") ;;
    cross) pkgs+=("${want_cross[@]}") ;;
    peers) pkgs+=("${want_peers[@]}") ;;
    *) echo "setup-deps: unknown set '$s' (host, cross, peers)" >&2; exit 2 ;;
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
echo "setup-deps: installing ${missing[*]}" >&2
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
