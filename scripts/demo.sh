#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs the dependencies, builds, and corrects the bundled example frame with the paper
# preset, printing relMSE of noisy, denoised and corrected against its 4096-spp reference.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
out="$(mktemp -d)/example_corrected.exr"
build/bin/sspc examples/data/example_A.exr examples/data/example_B.exr -o "$out" \
    --preset "${SSPC_PRESET:-paper}" --visibility-pass AO \
    --reference examples/data/example_ref.exr
echo "corrected frame written to $out"
