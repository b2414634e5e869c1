#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Fuzzes the sspc command's EXR reading and Blender pass resolution (tests/fuzz/) with libFuzzer:
# configures a clang build in build-fuzz/ (-DSSPC_BUILD_FUZZERS=ON), builds fuzz_blender_frame
# and runs it from the committed seed corpus for a fixed number of runs. Not part of CI.
#
#   scripts/fuzz.sh [RUNS [MAX_SECONDS]]      # defaults: 20000 runs, at most 600 s
#
# New interesting inputs go to build-fuzz/corpus/ (the committed tests/fuzz/corpus/ is only
# read). A crash or sanitizer report stops the run, is saved as build-fuzz/crash-* (or leak-*,
# oom-*, timeout-*) and makes the script fail: turn it into a regression test in
# tests/oiio_plugin/ (see test_fuzz_regressions.cpp) before committing anything else.
# Needs clang++-14 (or clang++) and libclang-rt-14-dev (Debian: apt-get install clang
# libclang-rt-14-dev); FUZZ_JOBS=N runs N fuzzing processes at once (default 1).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-20000}
max_seconds=${2:-600}
clang=$(command -v clang++-14 || command -v clang++ || true)
if [ -z "$clang" ]; then
    echo "fuzz.sh: no clang++ (Debian: apt-get install clang libclang-rt-14-dev)" >&2
    exit 2
fi
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S . -B build-fuzz "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER="$clang" -DSSPC_BUILD_FUZZERS=ON -DSSPC_BUILD_TESTS=OFF \
    -DSSPC_BUILD_PYTHON=OFF -DSSPC_BUILD_BENCHMARKS=OFF
cmake --build build-fuzz --parallel "$(nproc)" --target fuzz_blender_frame
mkdir -p build-fuzz/corpus
# -rss_limit_mb: the reader refuses frames over 2^16 pixels in the fuzzer, so more memory than
# this is a bug (an allocation sized by the header before it was checked).
jobs=${FUZZ_JOBS:-1}
build-fuzz/tests/fuzz/fuzz_blender_frame -runs="$runs" -max_total_time="$max_seconds" \
    -max_len=65536 -rss_limit_mb=2048 -timeout=30 -dict=tests/fuzz/exr.dict \
    -artifact_prefix=build-fuzz/ -print_final_stats=1 \
    $( [ "$jobs" -gt 1 ] && echo "-jobs=$jobs -workers=$jobs" ) \
    build-fuzz/corpus tests/fuzz/corpus
