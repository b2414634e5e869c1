#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs the dependencies, builds, runs the style and lint checks (scripts/lint.sh) and every
# test (ctest) in build/; then builds the sanitizer build build-asan/ (AddressSanitizer + UBSan,
# -DSSPC_SANITIZE=ON, no Python module, no benchmarks) and runs the tests labelled "fast"
# there. Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh --blender-5
scripts/build.sh
scripts/lint.sh
(cd build && ctest --output-on-failure --parallel 2 --no-tests=error)

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
# -O1 -g1 (line tables for the reports): GCC's sanitizer builds take several times longer at -O2
# with full debug information.
cmake -S . -B build-asan "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DSSPC_SANITIZE=ON -DSSPC_BUILD_PYTHON=OFF -DSSPC_BUILD_BENCHMARKS=OFF
# Only what the "fast" tests run: the engine's and the command's test programs (and the command).
cmake --build build-asan --parallel "$(nproc)" --target sspc_core_tests sspc_oiio_tests
cd build-asan
UBSAN_OPTIONS=print_stacktrace=1 ctest -L fast --output-on-failure --parallel 2 --no-tests=error
