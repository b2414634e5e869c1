#!/usr/bin/env bash
# Installs the dependencies, builds, and runs every test (ctest). Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
cd build
ctest --output-on-failure --parallel 2 --no-tests=error
