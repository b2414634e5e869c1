// SPDX-License-Identifier: GPL-3.0-or-later
// The 3×3 weight gradient by Winograd's F(4×4, 3×3) (winograd-inl.h), written once with
// Highway and dispatched per target. As a 4×4 tile of outputs of the correlation with a
// 3×3 kernel g is Y = A' [(G g G') ⊙ (B' d B)] A, given the outputs' gradients dY, g's
// gradient is
//   dg = G' [sum over the tiles of (A dY A') ⊙ (B' d B)] G,
// 36 products per tile and pair of channels where the direct sum takes 144. The kernel sums
// the tiles' products position by position (numbered row by row); add_to_oihw() applies
// G' . G once to the sum. The bias gradient, each output channel's sum over the pixels,
// comes with it: the gradient transform reads every output gradient once.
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
#include "winograd-inl.h"

#ifndef SSPC_WEIGHT_GRADIENT_SHARED_
#define SSPC_WEIGHT_GRADIENT_SHARED_
namespace sspc::detail {
using winograd::kPositions;
// A partial: a vector per position, input channel and output block, then the bias
// gradient's vector per output block.
inline std::size_t bias_offset(int inputs, int outputs, int lanes) {
    return std::size_t(kPositions) * std::size_t(inputs) *
           std::size_t((outputs + lanes - 1) / lanes) * std::size_t(lanes);
}
inline std::size_t partial_floats(int inputs, int outputs, int lanes) {
    return bias_offset(inputs, outputs, lanes) +
           std::size_t((outputs + lanes - 1) / lanes) * std::size_t(lanes);
}
}  // namespace sspc::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace sspc::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;
using sspc::winograd::kPositions;
using sspc::winograd::kSpan;
using sspc::winograd::kTile;
using winograd::GradientLine;
using winograd::PrefetchRows;
using winograd::TransformInput;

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

// One tile's output gradients, the 4×4 pixels from (y0, x0) of the w × h channel block at
// `block` (0 outside the image), transformed to A dY A', position p's vector at
// vp[p * p_stride], and their sum added to the vector at `sum`; `rows` is a scratch of
// kPositions vectors.
HWY_INLINE void TransformGradient(D d, float* vp, std::ptrdiff_t p_stride, const float* block,
                                  int y0, int x0, int w, int h, float* rows, float* sum) {
    const int lanes = int(hn::Lanes(d));
    V tile_sum = hn::Zero(d);
    for (int r = 0; r < kTile; ++r) {  // dY A': each row's columns combined
        V y[kTile], m[kSpan];
        for (int c = 0; c < kTile; ++c) {
            const int yy = y0 + r, xx = x0 + c;
            y[c] = yy < h && xx < w ? hn::LoadU(d, block + (std::ptrdiff_t(yy) * w + xx) * lanes)
                                    : hn::Zero(d);
        }
        GradientLine(d, y, m);
        for (int c = 0; c < kSpan; ++c) hn::Store(m[c], d, rows + (r * kSpan + c) * lanes);
        tile_sum = hn::Add(tile_sum, hn::Add(hn::Add(y[0], y[1]), hn::Add(y[2], y[3])));
    }
    hn::StoreU(hn::Add(hn::LoadU(d, sum), tile_sum), d, sum);
    for (int c = 0; c < kSpan; ++c) {  // then each column's rows
        V y[kTile], m[kSpan];
        for (int r = 0; r < kTile; ++r) y[r] = hn::Load(d, rows + (r * kSpan + c) * lanes);
        GradientLine(d, y, m);
        for (int r = 0; r < kSpan; ++r) hn::StoreU(m[r], d, vp + (r * kSpan + c) * p_stride);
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
    float* const bias = partial + detail::bias_offset(x.channels, g.channels, lanes);
    RowTransforms r;
    r.tiles = (w + kTile - 1) / kTile, r.u_stride = in_blocks * lanes, r.v_stride = blocks * lanes;
    r.u_p = std::ptrdiff_t(r.tiles) * r.u_stride + kPositionPadding;
    r.v_p = std::ptrdiff_t(r.tiles) * r.v_stride + kPositionPadding;
    const auto u = hwy::AllocateAligned<float>(size_t(kPositions * r.u_p));
    const auto v = hwy::AllocateAligned<float>(size_t(kPositions * r.v_p));
    const auto rows = hwy::AllocateAligned<float>(size_t(kPositions) * lanes);
    r.u = u.get(), r.v = v.get();
    for (int ty = row_begin / kTile; row_begin < row_end && kTile * ty < row_end; ++ty) {
        const int y0 = kTile * ty - 1;
        for (int t = 0; t < r.tiles; ++t) {
            const int x0 = kTile * t - 1;
            const bool inside = y0 >= 0 && y0 + kSpan <= h && x0 >= 0 && x0 + kSpan <= w;
            for (int ib = 0; ib < in_blocks; ++ib) {
                float* up = r.u + std::ptrdiff_t(t) * r.u_stride + ib * lanes;
                const float* block = x.data + ib * plane;
                if (inside)
                    TransformInput<false>(d, up, r.u_p, block, y0, x0, w, h, rows.get());
                else
                    TransformInput<true>(d, up, r.u_p, block, y0, x0, w, h, rows.get());
            }
            for (int b = 0; b < blocks; ++b)
                TransformGradient(d, r.v + std::ptrdiff_t(t) * r.v_stride + b * lanes, r.v_p,
                                  g.data + b * plane, kTile * ty, kTile * t, w, h, rows.get(),
                                  bias + b * lanes);
        }
        // The next tile row's inputs and gradients, on their way from memory while the sums
        // multiply.
        for (int ib = 0; ib < in_blocks; ++ib)
            PrefetchRows(x.data + ib * plane, w, h, y0 + kTile, y0 + kTile + kSpan, 0, w);
        for (int b = 0; b < blocks; ++b)
            PrefetchRows(g.data + b * plane, w, h, kTile * (ty + 1), kTile * (ty + 2), 0, w);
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

// dW = G' M G for each output o and input i, M the partial's 6×6 sums (in double: the
// transform's sums cancel where the positions' sums do).
void add_to_oihw(float* oihw, const float* partial, int inputs, int outputs) {
    using winograd::kG, winograd::kSpan;
    const int lanes = image_block();
    const int blocks = (outputs + lanes - 1) / lanes;
#pragma omp parallel for schedule(static)
    for (int o = 0; o < outputs; ++o)
        for (int i = 0; i < inputs; ++i) {
            double m[kSpan][kSpan];
            for (int p = 0; p < winograd::kPositions; ++p)
                m[p / kSpan][p % kSpan] =
                    partial[((std::size_t(p) * inputs + i) * blocks + o / lanes) *
                                std::size_t(lanes) +
                            std::size_t(o % lanes)];
            for (int k = 0; k < 3; ++k)
                for (int l = 0; l < 3; ++l) {
                    double sum = 0.0;
                    for (int p = 0; p < kSpan; ++p)
                        for (int q = 0; q < kSpan; ++q) sum += kG[p][k] * m[p][q] * kG[q][l];
                    oihw[(std::size_t(o) * inputs + i) * 9 + std::size_t(k * 3 + l)] += float(sum);
                }
        }
}

void add_to_bias(float* bias, const float* partial, int inputs, int outputs) {
    const float* sums = partial + detail::bias_offset(inputs, outputs, image_block());
    for (int o = 0; o < outputs; ++o) bias[o] += sums[o];
}

}  // namespace sspc
#endif
