// SPDX-License-Identifier: GPL-3.0-or-later
// The combination kernel, written once with Highway and compiled for every SIMD target;
// HWY_DYNAMIC_DISPATCH picks the best one for the CPU at run time.
//
// Lanes are consecutive centre pixels of one row, so every neighbour read is one unaligned
// contiguous load per plane (HalfFrame pre-extends the buffers by the mirror rule). For one
// vector of centre pixels the window is visited in passes, each with few live values so
// that they stay in registers (AVX2 has 16): (1) every neighbour's weight w_i, and in
// training its distance terms d_ij, into a scratch; (2) the weighted sums that give g (and
// in training each neighbour's corrected colour u_i, into the scratch); training then, once
// the loss gradient G = dL/dg is known, over the scratch alone, (3) s_i = w_i G . (u_i - g)
// and the bandwidth gradient
//   dL/db_j = -(1/W) * sum_i d_ij s_i.
// Targets with more than 16 vector registers run pairs of loops within (1) and (2) as one
// loop each (kManyRegisters).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "combination.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/aligned_allocator.h>
#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "combination.hpp"

#ifndef SSPC_COMBINATION_SHARED_
#define SSPC_COMBINATION_SHARED_
namespace sspc::detail {

constexpr float kWeightSumFloor = 1e-5f;  // max(sum w, 1e-5) of METHOD.md
constexpr float kBandEpsilon = 1e-4f;     // b = 1 / (softplus^2 + 1e-4)
constexpr float kCentreFloor = 1e-4f;     // tau = softplus + 1e-4
constexpr float kLossEpsilon = 1e-2f;     // relative loss denominator
// Squared colour distances are clamped below this so log(1 + d) stays finite for fireflies.
constexpr float kMaxSquaredDistance = 1e30f;

// One row of centre pixels for the kernel.
struct RowJob {
    const HalfFrame* half = nullptr;
    const HalfFrame* other = nullptr;  // training only: the target half
    const ParamLayout* layout = nullptr;
    int radius = 0;
    int x = 0, y = 0, count = 0;      // first centre pixel (image coordinates) and length
    const float* params = nullptr;    // raw parameters, plane p at params + p * plane_stride
    std::ptrdiff_t plane_stride = 0;  // of params, out and grad
    float* out = nullptr;             // forward: 3 planes
    float* grad = nullptr;            // training: layout.count planes
    float* pixel_loss = nullptr;      // training, optional: each pixel's loss
    float loss_scale = 0.0f;
};

// The kernel's compile-time specialisation, from the setting and the present features.
enum KernelFlag : unsigned {
    kFlagWeighted = 1,
    kFlagSlopes = 2,
    kFlagAlbedo = 4,
    kFlagNormal = 8,
    kFlagVisibility = 16,
    kFlagTrain = 32,
    kFlagCount = 64
};

inline unsigned kernel_flags(const ParamLayout& l, bool train) {
    const Features& f = l.features;
    unsigned flags = 0;
    if (l.weighted) flags |= kFlagWeighted;
    if (l.slopes) flags |= kFlagSlopes;
    // A feature matters only where some term reads it.
    if (f.albedo && (l.weighted || l.slopes)) flags |= kFlagAlbedo;
    if (f.normal && (l.weighted || l.slopes)) flags |= kFlagNormal;
    if (f.visibility && l.weighted) flags |= kFlagVisibility;
    if (train) flags |= kFlagTrain;
    return flags;
}

}  // namespace sspc::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace sspc::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using detail::RowJob;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;
constexpr size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);
// The passes below are split so that each one's live values fit in 16 vector registers
// (x86's AVX2 and SSE targets); the others, with 32 (AVX-512, Arm, RISC-V) or none to spill
// (the emulated EMU128, which the tests run on every machine), run pairs of them as one loop,
// saving a load or a store of the scratch per neighbour. Each sum is taken in the same order
// either way.
#if HWY_ARCH_X86 && HWY_TARGET >= HWY_AVX2 && HWY_TARGET <= HWY_SSSE3
constexpr bool kManyRegisters = false;
#else
constexpr bool kManyRegisters = true;
#endif

// softplus(r) = max(r, 0) + log(1 + exp(-|r|)) and sigmoid(r), sharing one exp.
HWY_INLINE void SoftplusSigmoid(D d, V r, V& softplus, V& sigmoid) {
    const V one = hn::Set(d, 1.0f);
    const V e = hn::Exp(d, hn::Neg(hn::Abs(r)));
    softplus = hn::Add(hn::Max(r, hn::Zero(d)), hn::Log1p(d, e));
    const V inv = hn::Div(one, hn::Add(one, e));
    sigmoid = hn::IfThenElse(hn::Ge(r, hn::Zero(d)), inv, hn::Mul(e, inv));
}

// The neighbour weight exp(-sum_j b_j t_j) is evaluated in base 2, where the log needs no
// division and the exp no two-part ln 2: with log2 distances, w = 2^-(b_y log2(1 + |dy|^2)
// + b_z log2(1 + |dz|^2) + log2(e) (b_a t_a + b_n t_n + b_v t_v)). Both polynomials are
// least-squares fits for relative error, within 2e-7 of the exact function in float
// (benchmarks/RESULTS.md, "The combination kernel"); the oracle tests bound the result.
// They are evaluated by Estrin's scheme (pairs of terms, then pairs of pairs), which has
// fewer dependent steps than Horner's: the loop is bound by one neighbour's chain of them.
HWY_INLINE V Pair(D d, float c0, float c1, V x) {
    return hn::MulAdd(hn::Set(d, c1), x, hn::Set(d, c0));
}

// log2(x) for finite x >= 1: x = 2^k m with m in [sqrt(1/2), sqrt(2)), and
// log2(m) = f P(f), f = m - 1 (exact), P of degree 8.
HWY_INLINE V Log2AtLeastOne(D d, V x) {
    const hn::RebindToSigned<D> di;
    const auto bits = hn::BitCast(di, x);
    const auto k = hn::ShiftRightSame(hn::Sub(bits, hn::Set(di, 0x3f3504f3)), 23);
    const V f = hn::Sub(hn::BitCast(d, hn::Sub(bits, hn::ShiftLeft<23>(k))), hn::Set(d, 1.0f));
    const V f2 = hn::Mul(f, f), f4 = hn::Mul(f2, f2);
    const V p0 = hn::MulAdd(Pair(d, 0.4809107780456543f, -0.3606921136379242f, f), f2,
                            Pair(d, 1.4426950216293335f, -0.7213475108146667f, f));
    const V p1 = hn::MulAdd(Pair(d, 0.21611975133419037f, -0.2057081013917923f, f), f2,
                            Pair(d, 0.2879016697406769f, -0.23919463157653809f, f));
    const V p = hn::MulAdd(hn::MulAdd(hn::Set(d, 0.12280679494142532f), f4, p1), f4, p0);
    return hn::MulAdd(f, p, hn::ConvertTo(d, k));
}

// 2^x for x <= 0: 2^n 2^f with n = round(x), f in [-1/2, 1/2], 2^f a polynomial of
// degree 6; 0 for x < -126.5 (n = -127 makes the scale's bits 0).
HWY_INLINE V Exp2NonPositive(D d, V x) {
    const hn::RebindToSigned<D> di;
    x = hn::Max(x, hn::Set(d, -127.0f));
    const V n = hn::Round(x), f = hn::Sub(x, n);
    const V f2 = hn::Mul(f, f), f4 = hn::Mul(f2, f2);
    const V p0 = hn::MulAdd(Pair(d, 0.24022646248340607f, 0.05550329014658928f, f), f2,
                            Pair(d, 1.0f, 0.6931471824645996f, f));
    const V p1 = hn::MulAdd(hn::Set(d, 0.00015337580407503992f), f2,
                            Pair(d, 0.009618519805371761f, 0.001339986571110785f, f));
    const V scale =
        hn::BitCast(d, hn::ShiftLeft<23>(hn::Add(hn::ConvertTo(di, n), hn::Set(di, 127))));
    return hn::Mul(hn::MulAdd(p1, f4, p0), scale);
}

// Loads a parameter plane's lanes at column x; past the row end the lanes are copies.
HWY_INLINE V LoadLanes(D d, const float* p, int valid) {
    if (valid == int(hn::Lanes(d))) return hn::LoadU(d, p);
    HWY_ALIGN float tmp[kMaxLanes] = {};
    for (size_t i = 0; i < hn::Lanes(d); ++i) tmp[i] = p[std::min<int>(int(i), valid - 1)];
    return hn::Load(d, tmp);
}
HWY_INLINE void StoreLanes(D d, V v, float* p, int valid) {
    if (valid == int(hn::Lanes(d))) return hn::StoreU(v, d, p);
    HWY_ALIGN float tmp[kMaxLanes] = {};
    hn::Store(v, d, tmp);
    for (int i = 0; i < valid; ++i) p[i] = tmp[i];
}

template <unsigned kFlags>
HWY_NOINLINE double CombineRowT(const RowJob& job) {
    constexpr bool kW = kFlags & detail::kFlagWeighted;
    constexpr bool kS = kFlags & detail::kFlagSlopes;
    constexpr bool kA = kFlags & detail::kFlagAlbedo;
    constexpr bool kN = kFlags & detail::kFlagNormal;
    constexpr bool kV = kFlags & detail::kFlagVisibility;
    constexpr bool kT = kFlags & detail::kFlagTrain;
    constexpr bool kSA = kS && kA, kSN = kS && kN;  // slope terms
    constexpr bool kWA = kW && kA, kWN = kW && kN;  // weight terms

    const D d;
    const int lanes = int(hn::Lanes(d));
    const HalfFrame& h = *job.half;
    const ParamLayout& L = *job.layout;
    const int r = job.radius;
    const int side = 2 * r + 1;
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0f);
    const V max_d2 = hn::Set(d, detail::kMaxSquaredDistance);
    double loss = 0.0;
    // The scratch holds, per neighbour, one vector of w_i (unused without weights) in one
    // array, and its distance terms in another: with weights the two colour distances, in
    // training also the feature distances. Most passes read only the weights, which stay in
    // the L1 cache beside the planes that way. Only training reads the terms after pass 1,
    // which takes one window row at a time: the forward keeps one row of them.
    // Training with weights also keeps each neighbour's corrected colour u_i (3 vectors) in
    // a third array, which pass 2 forms from the planes it reads anyway, so that pass 3
    // reads 3 aligned vectors instead of every plane again.
    constexpr int kTerms = kW ? 2 + (kT ? kWA + kWN + kV : 0) : 0;
    constexpr bool kKeepU = kT && kW;
    const size_t neighbours = size_t(side) * side - 1;
    const size_t term_records = kT ? neighbours : size_t(side);
    const auto scratch = hwy::AllocateAligned<float>(
        (neighbours * (kKeepU ? 4 : 1) + term_records * kTerms) * lanes);
    float* const weights = scratch.get();
    float* const terms = weights + neighbours * lanes;
    float* const corrected = terms + term_records * kTerms * lanes;

    for (int x0 = 0; x0 < job.count; x0 += lanes) {
        const int valid = std::min(lanes, job.count - x0);
        const int cx = job.x + x0, cy = job.y;
        const float* pp = job.params + x0;
        auto raw = [&](int channel) {
            return LoadLanes(d, pp + channel * job.plane_stride, valid);
        };

        // Centre values.
        const V yc0 = hn::LoadU(d, h.at(kNoisyR, cx, cy)),
                yc1 = hn::LoadU(d, h.at(kNoisyG, cx, cy)),
                yc2 = hn::LoadU(d, h.at(kNoisyB, cx, cy));
        const V zc0 = hn::LoadU(d, h.at(kDenoisedR, cx, cy)),
                zc1 = hn::LoadU(d, h.at(kDenoisedG, cx, cy)),
                zc2 = hn::LoadU(d, h.at(kDenoisedB, cx, cy));
        V ac0 = zero, ac1 = zero, ac2 = zero, nc0 = zero, nc1 = zero, nc2 = zero, vc = zero;
        if constexpr (kA) {
            ac0 = hn::LoadU(d, h.at(kAlbedoR, cx, cy));
            ac1 = hn::LoadU(d, h.at(kAlbedoG, cx, cy));
            ac2 = hn::LoadU(d, h.at(kAlbedoB, cx, cy));
        }
        if constexpr (kN) {
            nc0 = hn::LoadU(d, h.at(kNormalX, cx, cy));
            nc1 = hn::LoadU(d, h.at(kNormalY, cx, cy));
            nc2 = hn::LoadU(d, h.at(kNormalZ, cx, cy));
        }
        if constexpr (kV) vc = hn::LoadU(d, h.at(kVisibility, cx, cy));

        // Parameters. Eq. 1 (settings A, B) is Eq. 2 with beta_z = 1 and no other slopes.
        V rz0 = zero, rz1 = zero, rz2 = zero, ra0 = zero, ra1 = zero, ra2 = zero;
        V rn0 = zero, rn1 = zero, rn2 = zero;
        V bz0 = one, bz1 = one, bz2 = one, ba0 = zero, ba1 = zero, ba2 = zero;
        V bn0 = zero, bn1 = zero, bn2 = zero;
        if constexpr (kS) {
            rz0 = raw(L.slope_denoised), rz1 = raw(L.slope_denoised + 1),
            rz2 = raw(L.slope_denoised + 2);
            bz0 = hn::Tanh(d, rz0), bz1 = hn::Tanh(d, rz1), bz2 = hn::Tanh(d, rz2);
        }
        if constexpr (kSA) {
            ra0 = raw(L.slope_albedo), ra1 = raw(L.slope_albedo + 1), ra2 = raw(L.slope_albedo + 2);
            ba0 = hn::Tanh(d, ra0), ba1 = hn::Tanh(d, ra1), ba2 = hn::Tanh(d, ra2);
        }
        if constexpr (kSN) {
            rn0 = raw(L.slope_normal), rn1 = raw(L.slope_normal + 1), rn2 = raw(L.slope_normal + 2);
            bn0 = hn::Tanh(d, rn0), bn1 = hn::Tanh(d, rn1), bn2 = hn::Tanh(d, rn2);
        }
        // Bandwidths b = 1 / (softplus(raw)^2 + eps); keep softplus and sigmoid for backward.
        V band_a = zero, band_n = zero, band_v = zero, band_y = zero, band_z = zero;
        V sp_a = zero, sp_n = zero, sp_v = zero, sp_y = zero, sp_z = zero;
        V sg_a = zero, sg_n = zero, sg_v = zero, sg_y = zero, sg_z = zero;
        const V eps = hn::Set(d, detail::kBandEpsilon);
        auto band = [&](int channel, V& b, V& sp, V& sg) {
            SoftplusSigmoid(d, raw(channel), sp, sg);
            b = hn::Div(one, hn::MulAdd(sp, sp, eps));
        };
        if constexpr (kW) {
            band(L.band_noisy, band_y, sp_y, sg_y);
            band(L.band_denoised, band_z, sp_z, sg_z);
            if constexpr (kWA) band(L.band_albedo, band_a, sp_a, sg_a);
            if constexpr (kWN) band(L.band_normal, band_n, sp_n, sg_n);
            if constexpr (kV) band(L.band_visibility, band_v, sp_v, sg_v);
        }
        // The bandwidths of the feature terms in base 2 (the colour terms' logs already are).
        const V log2e = hn::Set(d, 1.4426950408889634f);
        const V band2_a = hn::Mul(band_a, log2e), band2_n = hn::Mul(band_n, log2e),
                band2_v = hn::Mul(band_v, log2e);
        V sp_t, sg_t;
        SoftplusSigmoid(d, raw(L.centre), sp_t, sg_t);
        const V tau = hn::Add(sp_t, hn::Set(d, detail::kCentreFloor));

        // The scratch index of window row dy's first neighbour (the centre row lacks the
        // centre, the rows below it are one short).
        auto row_first = [&](int dy) { return size_t(dy + r) * side - (dy > 0 ? 1 : 0); };
        // Neighbour i's terms, i in the row that starts at record `row`: the forward keeps
        // one row of them.
        auto terms_of = [&](size_t i, size_t row) {
            return terms + (kT ? i : i - row) * kTerms * lanes;
        };
        // Visits the neighbours (not the centre) of window row dy: fn(p, k, w, t) with p the
        // planes at the row's left end, k the column in it, w and t the neighbour's weight and
        // terms in the scratch.
        auto for_row = [&](int dy, auto&& fn) {
            float* w = weights + row_first(dy) * lanes;
            float* t = terms_of(row_first(dy), row_first(dy));
            std::array<const float*, kPlaneCount> p{};
            for (int q = 0; q < kPlaneCount; ++q) p[size_t(q)] = h.at(Plane(q), cx - r, cy + dy);
            for (int k = 0; k < side; ++k) {
                if (dy == 0 && k == r) continue;
                fn(p, k, w, t);
                w += lanes, t += kTerms * lanes;
            }
        };
        auto for_each_neighbour = [&](auto&& fn) {
            for (int dy = -r; dy <= r; ++dy) for_row(dy, fn);
        };
        // The same over the scratch alone, records first to end - 1 (in the forward, of one
        // row): fn(w, t).
        auto for_records = [&](size_t first, size_t end, auto&& fn) {
            for (size_t i = first; i < end; ++i) fn(weights + i * lanes, terms_of(i, first));
        };
        auto for_each_record = [&](auto&& fn) { for_records(0, neighbours, fn); };
        // c - x_i, the difference negated: x86 subtracts a memory operand, not from one, so
        // this way the load folds into the subtraction. Squares, and products negated back
        // (NegMulAdd), have the bits of x_i - c's.
        auto neg_diff = [&](const float* plane, int k, V centre) {
            return hn::Sub(centre, hn::LoadU(d, plane + k));
        };
        auto norm2 = [&](const float* p0, const float* p1, const float* p2, int k, V c0, V c1,
                         V c2) {
            const V e0 = neg_diff(p0, k, c0), e1 = neg_diff(p1, k, c1), e2 = neg_diff(p2, k, c2);
            return hn::MulAdd(e2, e2, hn::MulAdd(e1, e1, hn::Mul(e0, e0)));
        };

        // Pass 1, with weights: every neighbour's w_i (and, training, its distance terms)
        // into the scratch, in short loops. A loop body holding a neighbour's whole chain
        // (loads, norms, log2, exp2) is ~130 instructions of ~120 cycles' latency, so the
        // out-of-order window overlaps only about two neighbours; short loops overlap many.
        // And a loop reading fewer planes keeps their centre values in registers, where a
        // spilled one costs a load beside each neighbour's: the loads bound these loops.
        // The loops go one window row at a time, so that what one writes the next reads
        // from the L1 cache (the whole window's scratch and planes do not fit in it).
        // (1a) The feature terms' exponent (base 2), then 1 + |dy|^2 and 1 + |dz|^2.
        auto features = [&](const auto& p, int k, float* w, float* t) {
            V e = zero, ta = zero, tn = zero, tv = zero;
            if constexpr (kWA) {
                ta = norm2(p[kAlbedoR], p[kAlbedoG], p[kAlbedoB], k, ac0, ac1, ac2);
                e = hn::Mul(band2_a, ta);
            }
            if constexpr (kWN) {
                tn = norm2(p[kNormalX], p[kNormalY], p[kNormalZ], k, nc0, nc1, nc2);
                e = hn::MulAdd(band2_n, tn, e);
            }
            if constexpr (kV) {
                const V dv = neg_diff(p[kVisibility], k, vc);
                tv = hn::Mul(dv, dv);
                e = hn::MulAdd(band2_v, tv, e);
            }
            hn::Store(e, d, w);
            if constexpr (kT) {
                int next = 2;
                if constexpr (kWA) hn::Store(ta, d, t + next++ * lanes);
                if constexpr (kWN) hn::Store(tn, d, t + next++ * lanes);
                if constexpr (kV) hn::Store(tv, d, t + next * lanes);
            }
        };
        auto colours = [&](const auto& p, int k, float*, float* t) {
            const V y2 = norm2(p[kNoisyR], p[kNoisyG], p[kNoisyB], k, yc0, yc1, yc2);
            const V z2 = norm2(p[kDenoisedR], p[kDenoisedG], p[kDenoisedB], k, zc0, zc1, zc2);
            hn::Store(hn::Add(one, hn::Min(y2, max_d2)), d, t);
            hn::Store(hn::Add(one, hn::Min(z2, max_d2)), d, t + lanes);
        };
        // (1b) The logs, over the scratch alone: the whole exponent replaces the feature
        // terms', and in training the logs replace the squared distances. (1c) The weight
        // w_i replaces the exponent.
        auto logs = [&](float* w, float* t) {
            const V ty = Log2AtLeastOne(d, hn::Load(d, t));
            const V tz = Log2AtLeastOne(d, hn::Load(d, t + lanes));
            hn::Store(hn::Add(hn::Load(d, w), hn::MulAdd(band_z, tz, hn::Mul(band_y, ty))), d, w);
            if constexpr (kT) hn::Store(ty, d, t), hn::Store(tz, d, t + lanes);
        };
        auto weight_of_exponent = [&](float* w, float*) {
            hn::Store(Exp2NonPositive(d, hn::Neg(hn::Load(d, w))), d, w);
        };
        if constexpr (kW)
            for (int dy = -r; dy <= r; ++dy) {
                if constexpr (kManyRegisters) {
                    for_row(dy, [&](const auto& p, int k, float* w, float* t) {
                        features(p, k, w, t), colours(p, k, w, t);
                    });
                } else {
                    for_row(dy, features);
                    for_row(dy, colours);
                }
                const size_t first = row_first(dy), end = row_first(dy + 1);
                for_records(first, end, logs);
                for_records(first, end, weight_of_exponent);
            }

        // Pass 2: the weighted sums; the centre contributes w_c = tau with zero differences.
        // With 16 registers the slope features' sums take a pass of their own.
        V W = tau;
        V sy0 = hn::Mul(tau, yc0), sy1 = hn::Mul(tau, yc1), sy2 = hn::Mul(tau, yc2);
        V sz0 = zero, sz1 = zero, sz2 = zero, sa0 = zero, sa1 = zero, sa2 = zero;
        V sn0 = zero, sn1 = zero, sn2 = zero;
        auto weight = [&](const float* w) { return kW ? hn::Load(d, w) : one; };
        // Neighbour i's corrected colour u_i, from its weight's place w.
        auto corrected_of = [&](const float* w) { return corrected + (w - weights) * 3; };
        auto load_u = [&](const float* w, V& u0, V& u1, V& u2) {
            const float* u = corrected_of(w);
            u0 = hn::Load(d, u), u1 = hn::Load(d, u + lanes), u2 = hn::Load(d, u + 2 * lanes);
        };
        auto store_u = [&](const float* w, V u0, V u1, V u2) {
            float* u = corrected_of(w);
            hn::Store(u0, d, u), hn::Store(u1, d, u + lanes), hn::Store(u2, d, u + 2 * lanes);
        };
        // Each adds its planes' terms to the sums and (kKeepU) to u_i = y_i - beta_z (z_i -
        // z_c) - beta_a (a_i - a_c) - beta_n (n_i - n_c).
        auto colour_sums = [&](const auto& p, int k, V w, V& u0, V& u1, V& u2) {
            const V y0 = hn::LoadU(d, p[kNoisyR] + k), y1 = hn::LoadU(d, p[kNoisyG] + k),
                    y2 = hn::LoadU(d, p[kNoisyB] + k);
            const V dz0 = neg_diff(p[kDenoisedR], k, zc0), dz1 = neg_diff(p[kDenoisedG], k, zc1),
                    dz2 = neg_diff(p[kDenoisedB], k, zc2);
            W = hn::Add(W, w);
            sy0 = hn::MulAdd(w, y0, sy0), sy1 = hn::MulAdd(w, y1, sy1);
            sy2 = hn::MulAdd(w, y2, sy2);
            sz0 = hn::NegMulAdd(w, dz0, sz0), sz1 = hn::NegMulAdd(w, dz1, sz1);
            sz2 = hn::NegMulAdd(w, dz2, sz2);
            if constexpr (kKeepU)
                u0 = hn::MulAdd(bz0, dz0, y0), u1 = hn::MulAdd(bz1, dz1, y1),
                u2 = hn::MulAdd(bz2, dz2, y2);
        };
        auto slope_sums = [&](const auto& p, int k, V w, V& u0, V& u1, V& u2) {
            if constexpr (kSA) {
                const V da0 = neg_diff(p[kAlbedoR], k, ac0), da1 = neg_diff(p[kAlbedoG], k, ac1),
                        da2 = neg_diff(p[kAlbedoB], k, ac2);
                sa0 = hn::NegMulAdd(w, da0, sa0), sa1 = hn::NegMulAdd(w, da1, sa1);
                sa2 = hn::NegMulAdd(w, da2, sa2);
                if constexpr (kKeepU)
                    u0 = hn::MulAdd(ba0, da0, u0), u1 = hn::MulAdd(ba1, da1, u1),
                    u2 = hn::MulAdd(ba2, da2, u2);
            }
            if constexpr (kSN) {
                const V dn0 = neg_diff(p[kNormalX], k, nc0), dn1 = neg_diff(p[kNormalY], k, nc1),
                        dn2 = neg_diff(p[kNormalZ], k, nc2);
                sn0 = hn::NegMulAdd(w, dn0, sn0), sn1 = hn::NegMulAdd(w, dn1, sn1);
                sn2 = hn::NegMulAdd(w, dn2, sn2);
                if constexpr (kKeepU)
                    u0 = hn::MulAdd(bn0, dn0, u0), u1 = hn::MulAdd(bn1, dn1, u1),
                    u2 = hn::MulAdd(bn2, dn2, u2);
            }
        };
        if constexpr (kManyRegisters) {
            for_each_neighbour([&](const auto& p, int k, const float* wp, float*) {
                const V w = weight(wp);
                V u0 = zero, u1 = zero, u2 = zero;
                colour_sums(p, k, w, u0, u1, u2), slope_sums(p, k, w, u0, u1, u2);
                if constexpr (kKeepU) store_u(wp, u0, u1, u2);
            });
        } else {
            for_each_neighbour([&](const auto& p, int k, const float* wp, float*) {
                V u0 = zero, u1 = zero, u2 = zero;
                colour_sums(p, k, weight(wp), u0, u1, u2);
                if constexpr (kKeepU) store_u(wp, u0, u1, u2);
            });
            if constexpr (kSA || kSN)
                for_each_neighbour([&](const auto& p, int k, const float* wp, float*) {
                    V u0 = zero, u1 = zero, u2 = zero;
                    if constexpr (kKeepU) load_u(wp, u0, u1, u2);
                    slope_sums(p, k, weight(wp), u0, u1, u2);
                    if constexpr (kKeepU) store_u(wp, u0, u1, u2);
                });
        }

        const V floor = hn::Set(d, detail::kWeightSumFloor);
        const auto above_floor = hn::Ge(W, floor);
        const V winv = hn::Div(one, hn::Max(W, floor));
        V n0 = hn::NegMulAdd(bz0, sz0, sy0), n1 = hn::NegMulAdd(bz1, sz1, sy1),
          n2 = hn::NegMulAdd(bz2, sz2, sy2);
        if constexpr (kSA) {
            n0 = hn::NegMulAdd(ba0, sa0, n0), n1 = hn::NegMulAdd(ba1, sa1, n1);
            n2 = hn::NegMulAdd(ba2, sa2, n2);
        }
        if constexpr (kSN) {
            n0 = hn::NegMulAdd(bn0, sn0, n0), n1 = hn::NegMulAdd(bn1, sn1, n1);
            n2 = hn::NegMulAdd(bn2, sn2, n2);
        }
        const V g0 = hn::Mul(n0, winv), g1 = hn::Mul(n1, winv), g2 = hn::Mul(n2, winv);

        if constexpr (!kT) {
            StoreLanes(d, g0, job.out + x0, valid);
            StoreLanes(d, g1, job.out + job.plane_stride + x0, valid);
            StoreLanes(d, g2, job.out + 2 * job.plane_stride + x0, valid);
        } else {
            const HalfFrame& o = *job.other;
            const V t0 = hn::LoadU(d, o.at(kNoisyR, cx, cy)),
                    t1 = hn::LoadU(d, o.at(kNoisyG, cx, cy)),
                    t2 = hn::LoadU(d, o.at(kNoisyB, cx, cy));
            const V zm = hn::Mul(hn::Add(hn::Add(hn::LoadU(d, o.at(kDenoisedR, cx, cy)),
                                                 hn::LoadU(d, o.at(kDenoisedG, cx, cy))),
                                         hn::LoadU(d, o.at(kDenoisedB, cx, cy))),
                                 hn::Set(d, 1.0f / 3.0f));
            const V den_inv = hn::Div(one, hn::MulAdd(zm, zm, hn::Set(d, detail::kLossEpsilon)));
            const V e0 = hn::Sub(g0, t0), e1 = hn::Sub(g1, t1), e2 = hn::Sub(g2, t2);
            const V pixel_loss =
                hn::Mul(hn::MulAdd(e2, e2, hn::MulAdd(e1, e1, hn::Mul(e0, e0))), den_inv);
            HWY_ALIGN float lane_loss[kMaxLanes] = {};
            hn::Store(pixel_loss, d, lane_loss);
            for (int i = 0; i < valid; ++i) loss += lane_loss[i];
            if (job.pixel_loss) StoreLanes(d, pixel_loss, job.pixel_loss + x0, valid);

            // G = dL/dg
            const V gs = hn::Mul(hn::Set(d, 2.0f * job.loss_scale), den_inv);
            const V G0 = hn::Mul(gs, e0), G1 = hn::Mul(gs, e1), G2 = hn::Mul(gs, e2);
            // dg/dw_i = (u_i - g) / W while W is above its floor, u_i / floor below it.
            const V cg0 = hn::IfThenElseZero(above_floor, g0),
                    cg1 = hn::IfThenElseZero(above_floor, g1),
                    cg2 = hn::IfThenElseZero(above_floor, g2);
            float* gp = job.grad + x0;
            auto store = [&](int channel, V v) {
                StoreLanes(d, v, gp + channel * job.plane_stride, valid);
            };
            // Centre weight: w_c = tau with u_c = y_c; d tau / d raw = sigmoid.
            const V dtau = hn::Mul(
                hn::MulAdd(G2, hn::Sub(yc2, cg2),
                           hn::MulAdd(G1, hn::Sub(yc1, cg1), hn::Mul(G0, hn::Sub(yc0, cg0)))),
                winv);
            store(L.centre, hn::Mul(dtau, sg_t));
            // Slopes: dg_k/dbeta_k = -S_k / W; d tanh = 1 - tanh^2.
            auto slope = [&](int channel, V Gk, V Sk, V bk) {
                const V dbeta = hn::Neg(hn::Mul(hn::Mul(Gk, Sk), winv));
                store(channel, hn::Mul(dbeta, hn::NegMulAdd(bk, bk, one)));
            };
            if constexpr (kS) {
                slope(L.slope_denoised, G0, sz0, bz0), slope(L.slope_denoised + 1, G1, sz1, bz1);
                slope(L.slope_denoised + 2, G2, sz2, bz2);
            }
            if constexpr (kSA) {
                slope(L.slope_albedo, G0, sa0, ba0), slope(L.slope_albedo + 1, G1, sa1, ba1);
                slope(L.slope_albedo + 2, G2, sa2, ba2);
            }
            if constexpr (kSN) {
                slope(L.slope_normal, G0, sn0, bn0), slope(L.slope_normal + 1, G1, sn1, bn1);
                slope(L.slope_normal + 2, G2, sn2, bn2);
            }
            if constexpr (kW) {
                // s_i = w_i G . (u_i - g), with u_i from pass 2, and at once sum_i d_ij s_i per
                // term j. The dot product is a tree of two chains (its latency bounds the
                // loop).
                const V offset = hn::MulAdd(G2, cg2, hn::MulAdd(G1, cg1, hn::Mul(G0, cg0)));
                V Sy = zero, Sz = zero, Sa = zero, Sn = zero, Sv = zero;
                for_each_record([&](const float* w, const float* t) {
                    V u0, u1, u2;
                    load_u(w, u0, u1, u2);
                    const V q =
                        hn::Add(hn::MulAdd(G1, u1, hn::Mul(G0, u0)), hn::MulSub(G2, u2, offset));
                    const V si = hn::Mul(hn::Load(d, w), q);
                    Sy = hn::MulAdd(si, hn::Load(d, t), Sy);
                    Sz = hn::MulAdd(si, hn::Load(d, t + lanes), Sz);
                    int next = 2;
                    if constexpr (kWA) Sa = hn::MulAdd(si, hn::Load(d, t + next++ * lanes), Sa);
                    if constexpr (kWN) Sn = hn::MulAdd(si, hn::Load(d, t + next++ * lanes), Sn);
                    if constexpr (kV) Sv = hn::MulAdd(si, hn::Load(d, t + next * lanes), Sv);
                });
                // db/draw = -2 softplus sigmoid b^2
                auto bandwidth = [&](int channel, V Sj, V b, V sp, V sg) {
                    const V db = hn::Neg(hn::Mul(winv, Sj));
                    const V dbdraw =
                        hn::Mul(hn::Mul(hn::Set(d, -2.0f), hn::Mul(sp, sg)), hn::Mul(b, b));
                    store(channel, hn::Mul(db, dbdraw));
                };
                // The colour terms were stored in base 2: t_j = ln 2 log2(1 + d^2).
                const V ln2 = hn::Set(d, 0.6931471805599453f);
                bandwidth(L.band_noisy, hn::Mul(Sy, ln2), band_y, sp_y, sg_y);
                bandwidth(L.band_denoised, hn::Mul(Sz, ln2), band_z, sp_z, sg_z);
                if constexpr (kWA) bandwidth(L.band_albedo, Sa, band_a, sp_a, sg_a);
                if constexpr (kWN) bandwidth(L.band_normal, Sn, band_n, sp_n, sg_n);
                if constexpr (kV) bandwidth(L.band_visibility, Sv, band_v, sp_v, sg_v);
            }
        }
    }
    return loss;
}

template <size_t... I>
constexpr auto MakeKernelTable(std::index_sequence<I...>) {
    return std::array<double (*)(const RowJob&), sizeof...(I)>{&CombineRowT<unsigned(I)>...};
}

const char* TargetName() { return hwy::TargetName(HWY_TARGET); }

double CombineRow(const RowJob& job, unsigned flags) {
    static constexpr auto kTable = MakeKernelTable(std::make_index_sequence<detail::kFlagCount>{});
    return kTable[flags](job);
}

}  // namespace sspc::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sspc {
HWY_EXPORT(CombineRow);
HWY_EXPORT(TargetName);

ParamLayout ParamLayout::make(Setting setting, const Features& f) {
    ParamLayout l;
    l.weighted = setting == Setting::B || setting == Setting::D;
    l.slopes = setting == Setting::C || setting == Setting::D;
    l.features = f;
    int next = 0;
    if (l.slopes) {
        l.slope_denoised = next, next += 3;
        if (f.albedo) l.slope_albedo = next, next += 3;
        if (f.normal) l.slope_normal = next, next += 3;
    }
    if (l.weighted) {
        if (f.albedo) l.band_albedo = next++;
        if (f.normal) l.band_normal = next++;
        if (f.visibility) l.band_visibility = next++;
        l.band_noisy = next++;
        l.band_denoised = next++;
    }
    l.centre = next++;
    l.count = next;
    return l;
}

namespace {

// Runs the kernel on each span of centre pixels (inside `region`, which the planes of
// params, out, grad and pixel_loss cover), in parallel; per-span losses are summed
// afterwards in span order so the total does not depend on the thread count.
double run_spans(detail::RowJob base, const Region& region, const std::vector<RowSpan>& spans,
                 unsigned flags) {
    std::vector<double> span_loss(spans.size(), 0.0);
#pragma omp parallel for schedule(dynamic, 4)
    for (size_t i = 0; i < spans.size(); ++i) {
        const RowSpan& span = spans[i];
        const std::ptrdiff_t at =
            std::ptrdiff_t(span.y - region.y) * region.width + (span.x - region.x);
        detail::RowJob job = base;
        job.x = span.x;
        job.y = span.y;
        job.count = span.count;
        job.params = base.params + at;
        if (job.out) job.out = base.out + at;
        if (job.grad) job.grad = base.grad + at;
        if (job.pixel_loss) job.pixel_loss = base.pixel_loss + at;
        span_loss[i] = HWY_DYNAMIC_DISPATCH(CombineRow)(job, flags);
    }
    double total = 0.0;
    for (double l : span_loss) total += l;
    return total;
}

// Every row of the region as one span.
std::vector<RowSpan> rows_of(const Region& region) {
    std::vector<RowSpan> spans(size_t(region.height));
    for (int j = 0; j < region.height; ++j)
        spans[size_t(j)] = RowSpan{region.x, region.y + j, region.width};
    return spans;
}

// The layout may leave out features the frame holds, never read one it lacks.
void check_features(const ParamLayout& layout, const HalfFrame& half) {
    const Features &need = layout.features, &have = half.features();
    if ((need.albedo && !have.albedo) || (need.normal && !have.normal) ||
        (need.visibility && !have.visibility))
        throw std::invalid_argument("combination: the layout reads a feature the frame lacks");
}

// Every window read must lie in the frame's extended domain: past it is other memory.
void check_window(const HalfFrame& half, int window, const Region& region) {
    const Region& d = half.domain();
    const int r = window / 2;
    if (region.x - r < d.x || region.y - r < d.y || region.x + region.width + r > d.x + d.width ||
        region.y + region.height + r > d.y + d.height)
        throw std::invalid_argument("combination: window " + std::to_string(window) +
                                    " reads past the frame's extended domain");
}

void check_spans(const Region& region, const std::vector<RowSpan>& spans) {
    for (const RowSpan& s : spans)
        if (s.count < 0 || s.x < region.x || s.x + s.count > region.x + region.width ||
            s.y < region.y || s.y >= region.y + region.height)
            throw std::invalid_argument("combination: a span of row " + std::to_string(s.y) +
                                        " lies outside the parameters' region");
}

}  // namespace

void combine(float* out, const HalfFrame& half, const ParamLayout& layout, int window,
             const Region& region, const float* params) {
    check_features(layout, half);
    check_window(half, window, region);
    detail::RowJob job;
    job.half = &half;
    job.layout = &layout;
    job.radius = window / 2;
    job.params = params;
    job.plane_stride = std::ptrdiff_t(region.width) * region.height;
    job.out = out;
    run_spans(job, region, rows_of(region), detail::kernel_flags(layout, false));
}

double combine_train(float* grad, const HalfFrame& half, const HalfFrame& other,
                     const ParamLayout& layout, int window, const Region& region,
                     const float* params, float loss_scale) {
    return combine_train(grad, nullptr, half, other, layout, window, region, rows_of(region),
                         params, loss_scale);
}

double combine_train(float* grad, float* pixel_loss, const HalfFrame& half, const HalfFrame& other,
                     const ParamLayout& layout, int window, const Region& region,
                     const std::vector<RowSpan>& spans, const float* params, float loss_scale) {
    check_features(layout, half);
    check_window(half, window, region);
    check_spans(region, spans);
    detail::RowJob job;
    job.half = &half;
    job.other = &other;
    job.layout = &layout;
    job.radius = window / 2;
    job.params = params;
    job.plane_stride = std::ptrdiff_t(region.width) * region.height;
    job.grad = grad;
    job.pixel_loss = pixel_loss;
    job.loss_scale = loss_scale;
    return run_spans(job, region, spans, detail::kernel_flags(layout, true));
}

double combination_flops_per_neighbour(const ParamLayout& l, bool train) {
    // An FMA counts 2 flops; exp and log count the arithmetic of their polynomials above.
    constexpr double kExp = 16, kLog = 20;
    const bool albedo = l.slope_albedo >= 0 || l.band_albedo >= 0;
    const bool normal = l.slope_normal >= 0 || l.band_normal >= 0;
    const int slope_groups = 1 + (l.slope_albedo >= 0) + (l.slope_normal >= 0);
    double f = 3 + 3 * albedo + 3 * normal;  // feature differences
    f += 1 + 6 * (1 + slope_groups);         // W, S_y and one 3-channel sum per slope group
    if (l.weighted) {
        f += 3 + 5 + 5 + 2 * (2 + kLog) + 3;  // colour differences, norms, log(1 + min(.)), b.t
        f += 7 * (l.band_albedo >= 0) + 7 * (l.band_normal >= 0) + 4 * (l.band_visibility >= 0);
        f += 1 + kExp;
        if (train) {
            const int terms =
                2 + (l.band_albedo >= 0) + (l.band_normal >= 0) + (l.band_visibility >= 0);
            // u_i in pass 2 (3 multiply-adds per slope group), s_i = w_i (G . u_i - G . g),
            // then s_i t_j
            f += 6 * slope_groups + 7 + 2 * terms;
        }
    }
    return f;
}

std::string combination_simd_target() { return HWY_DYNAMIC_DISPATCH(TargetName)(); }

}  // namespace sspc
#endif
