#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Builds the sspc wheel (`pip wheel .`: pyproject.toml, scikit-build-core over the CMake build)
# for Debian's /usr/bin/python3 (CPython 3.11, the Python of Blender 4.2+) and repairs it with
# auditwheel, which copies into the wheel (sspc.libs/) every shared library it needs that the
# manylinux policy does not promise on a plain Linux, and retags it manylinux_2_X. Writes
# OUT_DIR/sspc-<version>-cp311-cp311-manylinux_*.whl (default OUT_DIR: dist) and prints its
# path last. Needs .venv-packaging (scripts/install_deps.sh makes it).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-dist}
tools=$PWD/.venv-packaging
if [ ! -x "$tools/bin/auditwheel" ]; then
    echo "build_wheel: $tools/bin/auditwheel is missing: run scripts/install_deps.sh" >&2
    exit 1
fi
raw=$(mktemp -d)
trap 'rm -rf "$raw"' EXIT
# Without build isolation: the build runs on .venv-packaging's pinned scikit-build-core
# (scripts/packaging-requirements.txt) instead of whatever PyPI has that day.
"$tools/bin/python" -m pip wheel . --no-deps --no-build-isolation --wheel-dir "$raw"
mkdir -p "$out"
rm -f "$out"/sspc-*.whl
# auditwheel looks for patchelf on PATH: the pinned one of .venv-packaging.
PATH="$tools/bin:$PATH" "$tools/bin/auditwheel" repair --wheel-dir "$out" "$raw"/sspc-*.whl
wheel=$(ls "$out"/sspc-*.whl)
"$tools/bin/python" - "$wheel" <<'PY'
import os, sys, zipfile
libs = [n for n in zipfile.ZipFile(sys.argv[1]).namelist()
        if n.startswith("sspc.libs/") and not n.endswith("/")]
print("build_wheel: %.1f MB, %d libraries bundled in sspc.libs/"
      % (os.path.getsize(sys.argv[1]) / 1e6, len(libs)))
PY
echo "$wheel"
