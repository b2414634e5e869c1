#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs every build and test dependency of sspc from Debian 12 packages.
# Run as root (CI and the README call it); it is idempotent.
set -euo pipefail
packages=(
    build-essential cmake ninja-build pkg-config clang-format clang-tidy flake8
    libopenimageio-dev openimageio-tools python3-openimageio libopencolorio-dev libopenexr-dev
    pybind11-dev python3-dev python3-numpy python3-pytest
    libhwy-dev libdnnl-dev libbenchmark-dev libgtest-dev
    # oneDNN's CMake package config requires OpenCL (its GPU runtime); libdnnl-dev only
    # recommends it, and recommends are not installed here.
    ocl-icd-opencl-dev
    blender xvfb python3-matplotlib
)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "install_deps: all ${#packages[@]} packages already installed"
    exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
