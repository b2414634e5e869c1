#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The style and lint checks scripts/test.sh runs (after the build, which writes
# build/compile_commands.json): clang-format over every C++ file, flake8 (.flake8) over every
# Python file, clang-tidy (.clang-tidy: cognitive complexity at most 40) over oiio_plugin/ and
# bindings/, and an SPDX licence line at the top of every source file. Exits non-zero on the
# first kind of finding; `clang-format -i FILE` fixes the first.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t cpp < <(git ls-files '*.cpp' '*.hpp')
echo "lint: clang-format --dry-run -Werror (${#cpp[@]} files)"
clang-format --dry-run -Werror "${cpp[@]}"
echo "lint: flake8"
/usr/bin/python3 -m flake8 .
mapfile -t tidy < <(git ls-files 'oiio_plugin/*.cpp' 'bindings/*.cpp')
echo "lint: clang-tidy (${#tidy[@]} files)"
printf '%s\n' "${tidy[@]}" | xargs -P "$(nproc)" -n 4 clang-tidy -p build --quiet 2>/dev/null
echo "lint: SPDX headers"
missing=$(git ls-files '*.cpp' '*.hpp' '*.py' '*.pyi' '*.sh' '*.toml' '*CMakeLists.txt' .ci/run |
          while read -r f; do head -3 "$f" | grep -q 'SPDX-License-Identifier: GPL-3.0-or-later' ||
          echo "$f"; done)
if [ -n "$missing" ]; then
    echo "lint: no SPDX-License-Identifier line in the first three lines of:" >&2
    echo "$missing" >&2
    exit 1
fi
echo "lint: clean"
