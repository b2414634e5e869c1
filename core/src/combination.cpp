// SPDX-License-Identifier: GPL-3.0-or-later
// The combination kernel, written once with Highway and compiled for every SIMD target;
// HWY_DYNAMIC_DISPATCH picks the best one for the CPU at run time.
//
// Lanes are consecutive centre pixels of one row, so every neighbour read is one unaligned
// contiguous load per plane (HalfFrame pre-extends the buffers by the mirror rule). The
// training variant fuses forward and backward in a single pass over the window: besides the
// forward sums it accumulates, per bandwidth term j, D_j = sum_i w_i d_ij and
// M_jk = sum_i w_i d_ij u_ik (u_i = the neighbour's corrected colour), which is all the
// bandwidth gradient needs once the loss gradient G = dL/dg is known at the end:
//   dL/db_j = -(1/W) * (sum_k G_k M_jk - (G . g) D_j).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "combination.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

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

// softplus(r) = max(r, 0) + log(1 + exp(-|r|)) and sigmoid(r), sharing one exp.
HWY_INLINE void SoftplusSigmoid(D d, V r, V& softplus, V& sigmoid) {
    const V one = hn::Set(d, 1.0f);
    const V e = hn::Exp(d, hn::Neg(hn::Abs(r)));
    softplus = hn::Add(hn::Max(r, hn::Zero(d)), hn::Log1p(d, e));
    const V inv = hn::Div(one, hn::Add(one, e));
    sigmoid = hn::IfThenElse(hn::Ge(r, hn::Zero(d)), inv, hn::Mul(e, inv));
}

// Highway's Log for arguments >= 1, which are never subnormal: its variant without the
// subnormal rescaling saves five operations in the innermost loop.
HWY_INLINE V LogAtLeastOne(D d, V x) { return hn::impl::Log<D, V, false>(d, x); }

// Loads a parameter plane's lanes at column x; past the row end the lanes are copies.
HWY_INLINE V LoadLanes(D d, const float* p, int valid) {
    if (valid == int(hn::Lanes(d))) return hn::LoadU(d, p);
    HWY_ALIGN float tmp[kMaxLanes];
    for (size_t i = 0; i < hn::Lanes(d); ++i) tmp[i] = p[std::min<int>(int(i), valid - 1)];
    return hn::Load(d, tmp);
}
HWY_INLINE void StoreLanes(D d, V v, float* p, int valid) {
    if (valid == int(hn::Lanes(d))) return hn::StoreU(v, d, p);
    HWY_ALIGN float tmp[kMaxLanes];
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
        V sp_t, sg_t;
        SoftplusSigmoid(d, raw(L.centre), sp_t, sg_t);
        const V tau = hn::Add(sp_t, hn::Set(d, detail::kCentreFloor));

        // Sums over the window; the centre contributes w_c = tau with zero differences.
        V W = tau;
        V sy0 = hn::Mul(tau, yc0), sy1 = hn::Mul(tau, yc1), sy2 = hn::Mul(tau, yc2);
        V sz0 = zero, sz1 = zero, sz2 = zero, sa0 = zero, sa1 = zero, sa2 = zero;
        V sn0 = zero, sn1 = zero, sn2 = zero;
        // Training: D_j and M_jk for j in {albedo, normal, visibility, noisy, denoised}.
        V Da = zero, Dn = zero, Dv = zero, Dy = zero, Dz = zero;
        V Ma0 = zero, Ma1 = zero, Ma2 = zero, Mn0 = zero, Mn1 = zero, Mn2 = zero;
        V Mv0 = zero, Mv1 = zero, Mv2 = zero, My0 = zero, My1 = zero, My2 = zero;
        V Mz0 = zero, Mz1 = zero, Mz2 = zero;

        for (int dy = -r; dy <= r; ++dy) {
            const int left = cx - r, row = cy + dy;
            const float* py0 = h.at(kNoisyR, left, row);
            const float* py1 = h.at(kNoisyG, left, row);
            const float* py2 = h.at(kNoisyB, left, row);
            const float* pz0 = h.at(kDenoisedR, left, row);
            const float* pz1 = h.at(kDenoisedG, left, row);
            const float* pz2 = h.at(kDenoisedB, left, row);
            const float *pa0 = nullptr, *pa1 = nullptr, *pa2 = nullptr;
            const float *pn0 = nullptr, *pn1 = nullptr, *pn2 = nullptr, *pv = nullptr;
            if constexpr (kA) {
                pa0 = h.at(kAlbedoR, left, row), pa1 = h.at(kAlbedoG, left, row);
                pa2 = h.at(kAlbedoB, left, row);
            }
            if constexpr (kN) {
                pn0 = h.at(kNormalX, left, row), pn1 = h.at(kNormalY, left, row);
                pn2 = h.at(kNormalZ, left, row);
            }
            if constexpr (kV) pv = h.at(kVisibility, left, row);

            for (int k = 0; k < side; ++k) {
                if (dy == 0 && k == r) continue;  // the centre is already in the sums
                const V yi0 = hn::LoadU(d, py0 + k), yi1 = hn::LoadU(d, py1 + k),
                        yi2 = hn::LoadU(d, py2 + k);
                const V dz0 = hn::Sub(hn::LoadU(d, pz0 + k), zc0),
                        dz1 = hn::Sub(hn::LoadU(d, pz1 + k), zc1),
                        dz2 = hn::Sub(hn::LoadU(d, pz2 + k), zc2);
                V da0 = zero, da1 = zero, da2 = zero, dn0 = zero, dn1 = zero, dn2 = zero;
                if constexpr (kA) {
                    da0 = hn::Sub(hn::LoadU(d, pa0 + k), ac0);
                    da1 = hn::Sub(hn::LoadU(d, pa1 + k), ac1);
                    da2 = hn::Sub(hn::LoadU(d, pa2 + k), ac2);
                }
                if constexpr (kN) {
                    dn0 = hn::Sub(hn::LoadU(d, pn0 + k), nc0);
                    dn1 = hn::Sub(hn::LoadU(d, pn1 + k), nc1);
                    dn2 = hn::Sub(hn::LoadU(d, pn2 + k), nc2);
                }
                V w = one;
                V ta = zero, tn = zero, tv = zero, ty = zero, tz = zero;  // distance terms
                if constexpr (kW) {
                    const V ey0 = hn::Sub(yi0, yc0), ey1 = hn::Sub(yi1, yc1),
                            ey2 = hn::Sub(yi2, yc2);
                    const V y2 = hn::MulAdd(ey2, ey2, hn::MulAdd(ey1, ey1, hn::Mul(ey0, ey0)));
                    const V z2 = hn::MulAdd(dz2, dz2, hn::MulAdd(dz1, dz1, hn::Mul(dz0, dz0)));
                    ty = LogAtLeastOne(d, hn::Add(one, hn::Min(y2, max_d2)));
                    tz = LogAtLeastOne(d, hn::Add(one, hn::Min(z2, max_d2)));
                    V e = hn::MulAdd(band_z, tz, hn::Mul(band_y, ty));
                    if constexpr (kWA) {
                        ta = hn::MulAdd(da2, da2, hn::MulAdd(da1, da1, hn::Mul(da0, da0)));
                        e = hn::MulAdd(band_a, ta, e);
                    }
                    if constexpr (kWN) {
                        tn = hn::MulAdd(dn2, dn2, hn::MulAdd(dn1, dn1, hn::Mul(dn0, dn0)));
                        e = hn::MulAdd(band_n, tn, e);
                    }
                    if constexpr (kV) {
                        const V dv = hn::Sub(hn::LoadU(d, pv + k), vc);
                        tv = hn::Mul(dv, dv);
                        e = hn::MulAdd(band_v, tv, e);
                    }
                    w = hn::Exp(d, hn::Neg(e));
                }
                W = hn::Add(W, w);
                sy0 = hn::MulAdd(w, yi0, sy0), sy1 = hn::MulAdd(w, yi1, sy1),
                sy2 = hn::MulAdd(w, yi2, sy2);
                sz0 = hn::MulAdd(w, dz0, sz0), sz1 = hn::MulAdd(w, dz1, sz1),
                sz2 = hn::MulAdd(w, dz2, sz2);
                if constexpr (kSA) {
                    sa0 = hn::MulAdd(w, da0, sa0), sa1 = hn::MulAdd(w, da1, sa1);
                    sa2 = hn::MulAdd(w, da2, sa2);
                }
                if constexpr (kSN) {
                    sn0 = hn::MulAdd(w, dn0, sn0), sn1 = hn::MulAdd(w, dn1, sn1);
                    sn2 = hn::MulAdd(w, dn2, sn2);
                }
                if constexpr (kT && kW) {
                    // u_i = y_i - beta_z (z_i - z_c) - beta_a (a_i - a_c) - beta_n (n_i - n_c)
                    V u0 = hn::NegMulAdd(bz0, dz0, yi0), u1 = hn::NegMulAdd(bz1, dz1, yi1),
                      u2 = hn::NegMulAdd(bz2, dz2, yi2);
                    if constexpr (kSA) {
                        u0 = hn::NegMulAdd(ba0, da0, u0), u1 = hn::NegMulAdd(ba1, da1, u1);
                        u2 = hn::NegMulAdd(ba2, da2, u2);
                    }
                    if constexpr (kSN) {
                        u0 = hn::NegMulAdd(bn0, dn0, u0), u1 = hn::NegMulAdd(bn1, dn1, u1);
                        u2 = hn::NegMulAdd(bn2, dn2, u2);
                    }
                    auto accumulate = [&](V t, V& Dj, V& M0, V& M1, V& M2) {
                        const V wt = hn::Mul(w, t);
                        Dj = hn::Add(Dj, wt);
                        M0 = hn::MulAdd(wt, u0, M0), M1 = hn::MulAdd(wt, u1, M1);
                        M2 = hn::MulAdd(wt, u2, M2);
                    };
                    accumulate(ty, Dy, My0, My1, My2);
                    accumulate(tz, Dz, Mz0, Mz1, Mz2);
                    if constexpr (kWA) accumulate(ta, Da, Ma0, Ma1, Ma2);
                    if constexpr (kWN) accumulate(tn, Dn, Mn0, Mn1, Mn2);
                    if constexpr (kV) accumulate(tv, Dv, Mv0, Mv1, Mv2);
                }
            }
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
            HWY_ALIGN float lane_loss[kMaxLanes];
            hn::Store(pixel_loss, d, lane_loss);
            for (int i = 0; i < valid; ++i) loss += lane_loss[i];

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
                const V Gg = hn::MulAdd(G2, cg2, hn::MulAdd(G1, cg1, hn::Mul(G0, cg0)));
                // db/draw = -2 softplus sigmoid b^2
                auto bandwidth = [&](int channel, V Dj, V M0, V M1, V M2, V b, V sp, V sg) {
                    const V GM = hn::MulAdd(G2, M2, hn::MulAdd(G1, M1, hn::Mul(G0, M0)));
                    const V db = hn::Neg(hn::Mul(winv, hn::NegMulAdd(Gg, Dj, GM)));
                    const V dbdraw =
                        hn::Mul(hn::Mul(hn::Set(d, -2.0f), hn::Mul(sp, sg)), hn::Mul(b, b));
                    store(channel, hn::Mul(db, dbdraw));
                };
                bandwidth(L.band_noisy, Dy, My0, My1, My2, band_y, sp_y, sg_y);
                bandwidth(L.band_denoised, Dz, Mz0, Mz1, Mz2, band_z, sp_z, sg_z);
                if constexpr (kWA) bandwidth(L.band_albedo, Da, Ma0, Ma1, Ma2, band_a, sp_a, sg_a);
                if constexpr (kWN) bandwidth(L.band_normal, Dn, Mn0, Mn1, Mn2, band_n, sp_n, sg_n);
                if constexpr (kV)
                    bandwidth(L.band_visibility, Dv, Mv0, Mv1, Mv2, band_v, sp_v, sg_v);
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

// Runs one kernel row per image row of the region, in parallel; per-row losses are summed
// afterwards in row order so the total does not depend on the thread count.
double run_rows(detail::RowJob base, const Region& region, unsigned flags) {
    std::vector<double> row_loss(size_t(region.height), 0.0);
#pragma omp parallel for schedule(static)
    for (int j = 0; j < region.height; ++j) {
        detail::RowJob job = base;
        job.x = region.x;
        job.y = region.y + j;
        job.count = region.width;
        job.params = base.params + std::ptrdiff_t(j) * region.width;
        if (job.out) job.out = base.out + std::ptrdiff_t(j) * region.width;
        if (job.grad) job.grad = base.grad + std::ptrdiff_t(j) * region.width;
        row_loss[size_t(j)] = HWY_DYNAMIC_DISPATCH(CombineRow)(job, flags);
    }
    double total = 0.0;
    for (double l : row_loss) total += l;
    return total;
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
    run_rows(job, region, detail::kernel_flags(layout, false));
}

double combine_train(float* grad, const HalfFrame& half, const HalfFrame& other,
                     const ParamLayout& layout, int window, const Region& region,
                     const float* params, float loss_scale) {
    check_features(layout, half);
    check_window(half, window, region);
    detail::RowJob job;
    job.half = &half;
    job.other = &other;
    job.layout = &layout;
    job.radius = window / 2;
    job.params = params;
    job.plane_stride = std::ptrdiff_t(region.width) * region.height;
    job.grad = grad;
    job.loss_scale = loss_scale;
    return run_rows(job, region, detail::kernel_flags(layout, true));
}

double combination_flops_per_neighbour(const ParamLayout& l, bool train) {
    // An FMA counts 2 flops; exp and log count as the ~20 flops of Highway's polynomials.
    constexpr double kExp = 20, kLog = 20;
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
            f += 6 * slope_groups + 8 * terms;  // u_i, then w t_j, D_j and M_j per term
        }
    }
    return f;
}

std::string combination_simd_target() { return HWY_DYNAMIC_DISPATCH(TargetName)(); }

}  // namespace sspc
#endif
