// SPDX-License-Identifier: GPL-3.0-or-later
// The 3×3 weight gradient by Winograd's F(2×2, 3×3) (Lavin and Gray, "Fast Algorithms for
// Convolutional Neural Networks", 2016), written once with Highway and dispatched per
// target. A 2×2 tile of outputs of the correlation with a 3×3 kernel g is
//   Y = A' [(G g G') ⊙ (B' d B)] A
// over the 4×4 inputs d around it, B' = [1 0 -1 0; 0 1 1 0; 0 -1 1 0; 0 1 0 -1],
// G = [1 0 0; 1/2 1/2 1/2; 1/2 -1/2 1/2; 0 0 1], A' = [1 1 1 0; 0 1 -1 -1]; so, given the
// outputs' gradients dY, g's gradient is
//   dg = G' [sum over the tiles of (A dY A') ⊙ (B' d B)] G,
// 16 products per tile and pair of channels where the direct sum takes 36. The kernel sums
// the tiles' products position by position (numbered row by row); add_to_oihw() applies
// G' . G once to the sum.
//
// One tile row at a time, its tiles' transforms go into a scratch (position by position);
// then for each position the sums over the row's tiles, the lanes being output channels: each
// transformed input broadcast against a vector of transformed output gradients, 12 sums in
// registers (two output blocks × 6 input channels), 2 vector loads and 6 broadcasts per 12
// FMAs. The tiles are summed in order, so the bits depend only on the inputs and the rows.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "weight_gradient.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/aligned_allocator.h>
#include <hwy/highway.h>

#include <algorithm>
#include <bit>
#include <cstddef>

#include "weight_gradient.hpp"

#ifndef SSPC_WEIGHT_GRADIENT_SHARED_
#define SSPC_WEIGHT_GRADIENT_SHARED_
namespace sspc::detail {
constexpr int kPositions = 16;  // of a transformed 4×4 tile
// Floats of a partial: a vector per position, input channel and output block.
inline std::size_t partial_floats(int inputs, int outputs, int lanes) {
    return std::size_t(kPositions) * std::size_t(inputs) *
           std::size_t((outputs + lanes - 1) / lanes) * std::size_t(lanes);
}
}  // namespace sspc::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace sspc::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;
using detail::kPositions;

// A tile row's transforms: u[p][t][input channels], v[p][t][output channels] (each padded to
// whole blocks), for `tiles` tiles; position p's at p * u_p (v_p) floats.
struct RowTransforms {
    float* u;
    float* v;
    int tiles, u_stride, v_stride;
    std::ptrdiff_t u_p, v_p;
};
// A cache line more between positions than their tiles take: rows of 2^k tiles would put
// every position's vectors 4 KB apart, and the L1 cache keeps only 8 lines of one set.
constexpr std::ptrdiff_t kPositionPadding = 16;

// partial[p][i][block] += sum over the row's tiles t of u[p][t][i] v[p][t][block], for input
// channels i .. i + kInputs - 1 and output blocks ob .. ob + kBlocks - 1.
template <int kBlocks, int kInputs>
HWY_INLINE void TileSums(float* partial, const RowTransforms& r, int inputs, int blocks, int ob,
                         int i) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    for (int p = 0; p < kPositions; ++p) {
        float* slot = partial + ((std::ptrdiff_t(p) * inputs + i) * blocks + ob) * lanes;
        V s[kBlocks][kInputs];
        for (int c = 0; c < kInputs; ++c)
            for (int b = 0; b < kBlocks; ++b)
                s[b][c] = hn::LoadU(d, slot + (std::ptrdiff_t(c) * blocks + b) * lanes);
        const float* up = r.u + p * r.u_p + i;
        const float* vp = r.v + p * r.v_p + ob * lanes;
        for (int t = 0; t < r.tiles; ++t, up += r.u_stride, vp += r.v_stride) {
            V gv[kBlocks];
            for (int b = 0; b < kBlocks; ++b) gv[b] = hn::LoadU(d, vp + b * lanes);
            for (int c = 0; c < kInputs; ++c) {
                const V x = hn::Set(d, up[c]);
                for (int b = 0; b < kBlocks; ++b) s[b][c] = hn::MulAdd(gv[b], x, s[b][c]);
            }
        }
        for (int c = 0; c < kInputs; ++c)
            for (int b = 0; b < kBlocks; ++b)
                hn::StoreU(s[b][c], d, slot + (std::ptrdiff_t(c) * blocks + b) * lanes);
    }
}

// The sums for input channels i .. inputs - 1, in runs of kInputs, kInputs / 2, ... 1 (a
// power of two).
template <int kBlocks, int kInputs>
HWY_INLINE void TileSumsOfRest(float* partial, const RowTransforms& r, int inputs, int blocks,
                               int ob, int i) {
    for (; i + kInputs <= inputs; i += kInputs)
        TileSums<kBlocks, kInputs>(partial, r, inputs, blocks, ob, i);
    if constexpr (kInputs > 1)
        TileSumsOfRest<kBlocks, kInputs / 2>(partial, r, inputs, blocks, ob, i);
}

template <int kBlocks>
HWY_INLINE void AllTileSums(float* partial, const RowTransforms& r, int inputs, int blocks,
                            int ob) {
    constexpr int kInputs = 6;  // with two blocks, 12 sums
    int i = 0;
    for (; i + kInputs <= inputs; i += kInputs)
        TileSums<kBlocks, kInputs>(partial, r, inputs, blocks, ob, i);
    TileSumsOfRest<kBlocks, std::bit_floor(unsigned(kInputs))>(partial, r, inputs, blocks, ob, i);
}

// One tile's inputs d, the 4×4 pixels from (y0, x0) of the w × h channel block at `block`
// (with kEdge, those outside the image are 0), transformed to B' d B, position p's vector
// at up[p * p_stride]. Row i of B' takes two rows of d: those two are loaded for it, so that
// few values live.
template <bool kEdge>
HWY_INLINE void TransformInput(D d, float* up, std::ptrdiff_t p_stride, const float* block, int y0,
                               int x0, int w, int h) {
    const int lanes = int(hn::Lanes(d));
    auto load_row = [&](int r, V(&row)[4]) {
        for (int c = 0; c < 4; ++c) {
            const int yy = y0 + r, xx = x0 + c;
            if (kEdge && (yy < 0 || yy >= h || xx < 0 || xx >= w))
                row[c] = hn::Zero(d);
            else
                row[c] = hn::LoadU(d, block + (std::ptrdiff_t(yy) * w + xx) * lanes);
        }
    };
    // The columns of one row f of B' d: f B.
    auto store_row = [&](const V(&f)[4]) {
        hn::StoreU(hn::Sub(f[0], f[2]), d, up), up += p_stride;
        hn::StoreU(hn::Add(f[1], f[2]), d, up), up += p_stride;
        hn::StoreU(hn::Sub(f[2], f[1]), d, up), up += p_stride;
        hn::StoreU(hn::Sub(f[1], f[3]), d, up), up += p_stride;
    };
    V a[4], b[4], f[4], g[4];
    load_row(0, a), load_row(2, b);
    for (int c = 0; c < 4; ++c) f[c] = hn::Sub(a[c], b[c]);  // d0 - d2
    store_row(f);
    load_row(1, a);
    for (int c = 0; c < 4; ++c) f[c] = hn::Add(a[c], b[c]), g[c] = hn::Sub(b[c], a[c]);
    store_row(f);  // d1 + d2
    store_row(g);  // d2 - d1
    load_row(3, b);
    for (int c = 0; c < 4; ++c) f[c] = hn::Sub(a[c], b[c]);  // d1 - d3
    store_row(f);
}

// One tile's output gradients, the 2×2 pixels from (y0, x0) of the w × h channel block at
// `block` (0 outside the image), transformed to A dY A', A = [1 0; 1 1; 1 -1; 0 -1],
// position p's vector at vp[p * p_stride].
HWY_INLINE void TransformGradient(D d, float* vp, std::ptrdiff_t p_stride, const float* block,
                                  int y0, int x0, int w, int h) {
    const int lanes = int(hn::Lanes(d));
    auto at = [&](int a, int b) {
        const int yy = y0 + a, xx = x0 + b;
        if (yy >= h || xx >= w) return hn::Zero(d);
        return hn::LoadU(d, block + (std::ptrdiff_t(yy) * w + xx) * lanes);
    };
    const V g00 = at(0, 0), g01 = at(0, 1), g10 = at(1, 0), g11 = at(1, 1);
    // A dY: rows dY0, dY0 + dY1, dY0 - dY1, -dY1; then each row's two columns the same way.
    const V rows[4][2] = {{g00, g01},
                          {hn::Add(g00, g10), hn::Add(g01, g11)},
                          {hn::Sub(g00, g10), hn::Sub(g01, g11)},
                          {hn::Neg(g10), hn::Neg(g11)}};
    for (int r = 0; r < 4; ++r) {
        const V c0 = rows[r][0], c1 = rows[r][1];
        hn::StoreU(c0, d, vp), vp += p_stride;
        hn::StoreU(hn::Add(c0, c1), d, vp), vp += p_stride;
        hn::StoreU(hn::Sub(c0, c1), d, vp), vp += p_stride;
        hn::StoreU(hn::Neg(c1), d, vp), vp += p_stride;
    }
}

void WeightGradient(float* partial, const BlockedImage& x, const BlockedImage& g, int row_begin,
                    int row_end) {
    const D d;
    const int lanes = int(hn::Lanes(d)), w = x.width, h = x.height;
    const int in_blocks = (x.channels + lanes - 1) / lanes;
    const int blocks = (g.channels + lanes - 1) / lanes;
    const std::ptrdiff_t plane = std::ptrdiff_t(h) * w * lanes;
    std::fill(partial, partial + detail::partial_floats(x.channels, g.channels, lanes), 0.0f);
    RowTransforms r;
    r.tiles = (w + 1) / 2, r.u_stride = in_blocks * lanes, r.v_stride = blocks * lanes;
    r.u_p = std::ptrdiff_t(r.tiles) * r.u_stride + kPositionPadding;
    r.v_p = std::ptrdiff_t(r.tiles) * r.v_stride + kPositionPadding;
    const auto u = hwy::AllocateAligned<float>(size_t(kPositions * r.u_p));
    const auto v = hwy::AllocateAligned<float>(size_t(kPositions * r.v_p));
    r.u = u.get(), r.v = v.get();
    for (int ty = row_begin / 2; ty < (row_end + 1) / 2; ++ty) {
        const int y0 = 2 * ty - 1;
        for (int t = 0; t < r.tiles; ++t) {
            const int x0 = 2 * t - 1;
            const bool inside = y0 >= 0 && y0 + 4 <= h && x0 >= 0 && x0 + 4 <= w;
            for (int ib = 0; ib < in_blocks; ++ib) {
                float* up = r.u + std::ptrdiff_t(t) * r.u_stride + ib * lanes;
                if (inside)
                    TransformInput<false>(d, up, r.u_p, x.data + ib * plane, y0, x0, w, h);
                else
                    TransformInput<true>(d, up, r.u_p, x.data + ib * plane, y0, x0, w, h);
            }
            for (int b = 0; b < blocks; ++b)
                TransformGradient(d, r.v + std::ptrdiff_t(t) * r.v_stride + b * lanes, r.v_p,
                                  g.data + b * plane, 2 * ty, 2 * t, w, h);
        }
        int ob = 0;
        for (; ob + 2 <= blocks; ob += 2) AllTileSums<2>(partial, r, x.channels, blocks, ob);
        if (ob < blocks) AllTileSums<1>(partial, r, x.channels, blocks, ob);
    }
}

}  // namespace sspc::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sspc {
HWY_EXPORT(WeightGradient);

std::size_t weight_gradient_floats(int inputs, int outputs) {
    return detail::partial_floats(inputs, outputs, image_block());
}

void weight_gradient(float* partial, const BlockedImage& x, const BlockedImage& g, int row_begin,
                     int row_end) {
    HWY_DYNAMIC_DISPATCH(WeightGradient)(partial, x, g, row_begin, row_end);
}

// dW = G' M G for each output o and input i, M the partial's 4×4 sums (in double: the
// transform's sums cancel where the positions' sums do).
void add_to_oihw(float* oihw, const float* partial, int inputs, int outputs) {
    const int lanes = image_block();
    const int blocks = (outputs + lanes - 1) / lanes;
    constexpr double kG[4][3] = {{1, 0, 0}, {0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0, 0, 1}};
    for (int o = 0; o < outputs; ++o)
        for (int i = 0; i < inputs; ++i) {
            double m[4][4];
            for (int p = 0; p < detail::kPositions; ++p)
                m[p / 4][p % 4] = partial[((std::size_t(p) * inputs + i) * blocks + o / lanes) *
                                              std::size_t(lanes) +
                                          std::size_t(o % lanes)];
            for (int k = 0; k < 3; ++k)
                for (int l = 0; l < 3; ++l) {
                    double sum = 0.0;
                    for (int p = 0; p < 4; ++p)
                        for (int q = 0; q < 4; ++q) sum += kG[p][k] * m[p][q] * kG[q][l];
                    oihw[(std::size_t(o) * inputs + i) * 9 + std::size_t(k * 3 + l)] += float(sum);
                }
        }
}

}  // namespace sspc
#endif
