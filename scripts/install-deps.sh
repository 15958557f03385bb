#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian 12 packages irnuc needs to build, test and run (idempotent; run as root).
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config git clang-format clang-14 libclang-rt-14-dev
      libtiff-dev libpng-dev libcli11-dev libfmt-dev nlohmann-json3-dev
      libgtest-dev libgmock-dev libbenchmark-dev libhwy-dev
      pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
      python3-dask python3-distributed python3-zarr
      ffmpeg libavformat-dev libavcodec-dev libswscale-dev libavutil-dev
      libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev gstreamer1.0-tools
      gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-libav
      python3-gi gir1.2-gstreamer-1.0
      python3-venv python3-pip python3-setuptools python3-wheel)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "irnuc: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
