#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs every build and test dependency of sspc: Debian 12 packages for the build, and
# the project's .venv from PyPI for the Blender tests in official Blender (bpy). Run as root
# (CI and the README call it); it is idempotent and quick when everything is there.
set -euo pipefail
blender_5=0
for arg in "$@"; do
    case "$arg" in
        --blender-5) blender_5=1 ;;
        *) echo "install_deps: unknown argument '$arg' (have: --blender-5)" >&2; exit 2 ;;
    esac
done
packages=(
    build-essential cmake ninja-build pkg-config clang-format clang-tidy flake8
    libopenimageio-dev openimageio-tools python3-openimageio libopencolorio-dev libopenexr-dev
    libpng-dev pybind11-dev python3-dev python3-numpy python3-pytest python3-venv
    libhwy-dev libdnnl-dev libbenchmark-dev libgtest-dev
    # oneDNN's CMake package config requires OpenCL (its GPU runtime); libdnnl-dev only
    # recommends it, and recommends are not installed here.
    ocl-icd-opencl-dev
    blender xvfb python3-matplotlib
    # The render-farm test: a one-node Slurm cluster on loopback (tests/farm).
    munge slurm-wlm
)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "install_deps: all ${#packages[@]} packages already installed"
else
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    echo "install_deps: installing ${missing[*]}"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
        "${missing[@]}"
fi

# The project's virtual environment, .venv (ignored by git), from PyPI with every version
# pinned in venv-requirements.txt: official Blender as the bpy module, for the add-on's tests
# in the Blender artists use, and pyoidn. Made from Debian's /usr/bin/python3, the interpreter
# the sspc module is built for, seeing its site-packages (Debian's OpenImageIO and pytest; the
# pinned numpy < 2 that bpy needs comes first). Redone only when the pins change.
# --blender-5 also makes .venv-blender5 (Blender 5.0, venv-blender5-requirements.txt) for the
# opt-in tests in Blender 5.0 (ctest -L bpy5).
cd "$(dirname "$0")/.."
make_venv() {  # make_venv DIR REQUIREMENTS WHAT [VENV OPTIONS]
    if cmp -s "$2" "$1/sspc-requirements.txt"; then
        echo "install_deps: $1 up to date ($2)"
        return
    fi
    echo "install_deps: making $1 from $2 ($3)"
    rm -rf "$1"
    /usr/bin/python3 -m venv "${@:4}" "$1"
    "$1/bin/python" -m pip install --quiet --disable-pip-version-check -r "$2"
    cp "$2" "$1/sspc-requirements.txt"
}
make_venv .venv scripts/venv-requirements.txt "official Blender 4.5 as bpy: ~370 MB" \
    --system-site-packages
# The packaging tests (tests/packaging): the tools that build and repair the wheel
# (scikit-build-core, auditwheel, patchelf), and a Blender 4.5 that sees nothing but bpy and
# numpy (no system site-packages), to install the extension package into.
make_venv .venv-packaging scripts/packaging-requirements.txt "wheel build and repair tools"
make_venv .venv-bpy-clean scripts/venv-bpy-clean-requirements.txt \
    "a clean official Blender 4.5 as bpy: ~370 MB"
if [ "$blender_5" = 1 ]; then
    make_venv .venv-blender5 scripts/venv-blender5-requirements.txt \
        "official Blender 5.0 as bpy: ~380 MB" --system-site-packages
fi
