// SPDX-License-Identifier: GPL-3.0-or-later
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "peak_flops.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>
#include <omp.h>

#include <algorithm>
#include <chrono>

#include "peak_flops.hpp"

HWY_BEFORE_NAMESPACE();
namespace sspc::bench::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// 12 independent FMA chains hide the FMA latency on every current core; returns the FLOPs.
double FmaLoop(long iterations, float* sink) {
    const hn::ScalableTag<float> d;
    const auto m = hn::Set(d, 0.999999f), c = hn::Set(d, 1e-7f);
    auto a0 = hn::Set(d, 1.0f), a1 = hn::Set(d, 1.1f), a2 = hn::Set(d, 1.2f), a3 = hn::Set(d, 1.3f);
    auto a4 = hn::Set(d, 1.4f), a5 = hn::Set(d, 1.5f), a6 = hn::Set(d, 1.6f), a7 = hn::Set(d, 1.7f);
    auto a8 = hn::Set(d, 1.8f), a9 = hn::Set(d, 1.9f), a10 = hn::Set(d, 2.0f),
         a11 = hn::Set(d, 2.1f);
    for (long i = 0; i < iterations; ++i) {
        a0 = hn::MulAdd(a0, m, c), a1 = hn::MulAdd(a1, m, c), a2 = hn::MulAdd(a2, m, c);
        a3 = hn::MulAdd(a3, m, c), a4 = hn::MulAdd(a4, m, c), a5 = hn::MulAdd(a5, m, c);
        a6 = hn::MulAdd(a6, m, c), a7 = hn::MulAdd(a7, m, c), a8 = hn::MulAdd(a8, m, c);
        a9 = hn::MulAdd(a9, m, c), a10 = hn::MulAdd(a10, m, c), a11 = hn::MulAdd(a11, m, c);
    }
    const auto s = hn::Add(hn::Add(hn::Add(a0, a1), hn::Add(a2, a3)),
                           hn::Add(hn::Add(hn::Add(a4, a5), hn::Add(a6, a7)),
                                   hn::Add(hn::Add(a8, a9), hn::Add(a10, a11))));
    *sink = hn::GetLane(hn::SumOfLanes(d, s));
    return double(iterations) * 12 * 2 * hn::Lanes(d);
}

const char* TargetName() { return hwy::TargetName(HWY_TARGET); }

}  // namespace sspc::bench::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sspc::bench {
HWY_EXPORT(FmaLoop);
HWY_EXPORT(TargetName);

double measure_peak_flops(int threads, double seconds) {
    if (threads <= 0) threads = omp_get_max_threads();
    float sink = 0;
    long iterations = 1 << 20;
    double best = 0;
    for (int attempt = 0; attempt < 3 || best == 0; ++attempt) {
        double flops = 0;
        const auto start = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads) reduction(+ : flops)
        {
            float local = 0;
            flops += HWY_DYNAMIC_DISPATCH(FmaLoop)(iterations, &local);
#pragma omp atomic
            sink += local;
        }
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (s < seconds / 3) {  // too short to time: grow and retry
            iterations *= 2;
            --attempt;
            continue;
        }
        best = std::max(best, flops / s);
    }
    return sink == 12345.0f ? best + 1 : best;  // keeps the loop's result alive
}

const char* peak_flops_target() { return HWY_DYNAMIC_DISPATCH(TargetName)(); }

}  // namespace sspc::bench
#endif
