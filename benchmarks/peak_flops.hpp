// SPDX-License-Identifier: GPL-3.0-or-later
// A small FMA-bound kernel that measures this machine's attainable FP32 peak, so the
// benchmarks can report efficiency as a fraction of it on any CPU.
#pragma once

namespace sspc::bench {

/// Runs an FMA-only loop on every OpenMP thread (`threads`, 0 = OpenMP's default) for about
/// `seconds`; returns the achieved FLOP/s (an FMA counts 2). Best of three runs.
double measure_peak_flops(int threads, double seconds = 0.3);

/// The SIMD target the kernel ran on (e.g. "AVX3").
const char* peak_flops_target();

}  // namespace sspc::bench
