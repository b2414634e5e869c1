#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs the dependencies, builds, and corrects the bundled example frame with the paper
# preset (SSPC_PRESET=fast|balanced|auto for another), printing sspc's reference-free error
# estimate and the relMSE, PSNR and SMAPE of noisy, denoised and corrected against the example's
# 4096-spp reference. It writes the corrected EXR and a picture, noisy | denoised | corrected |
# reference side by side in sRGB (the sspc command's --preview; docs/example.png is one), into
# a new temporary folder.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
dir="$(mktemp -d)"
out="$dir/example_corrected.exr"
picture="$dir/example.png"
build/bin/sspc examples/data/example_A.exr examples/data/example_B.exr -o "$out" \
    --preset "${SSPC_PRESET:-paper}" --visibility-pass AO \
    --reference examples/data/example_ref.exr --preview "$picture"
echo "corrected frame written to $out"
echo "picture (noisy | denoised | corrected | reference) written to $picture"
