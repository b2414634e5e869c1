// SPDX-License-Identifier: GPL-3.0-or-later
// The 3×3 convolution pass over a blocked image by Winograd's F(4×4, 3×3) (winograd-inl.h),
// written once with Highway and dispatched per target: 36 products per tile of 4×4 outputs,
// input and output channel, where the direct sum takes 144, for adds in the transforms.
// A group of up to 6 tiles of one tile row goes through three steps: (1) its inputs'
// transforms B' d B, a vector of channels at a time; (2) for each of the 36 positions, the
// products summed over the input channels, the lanes being output channels (as in
// weight_gradient.cpp): each transformed input broadcast against a vector of the transformed
// kernel, 12 sums in registers (two output blocks × 6 tiles), 2 vector loads and 6
// broadcasts per 12 FMAs; (3) the output transform, the bias and the ReLU, or the gate. Each
// output is computed in the same order whatever the thread count.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "blocked_convolution.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/aligned_allocator.h>
#include <hwy/highway.h>

#include <algorithm>
#include <bit>
#include <cstddef>

#include "blocked_convolution.hpp"
#include "winograd-inl.h"

#ifndef SSPC_BLOCKED_CONVOLUTION_SHARED_
#define SSPC_BLOCKED_CONVOLUTION_SHARED_
namespace sspc::detail {
using winograd::kPositions;
constexpr int kGroupTiles = 6;  // tiles of one group (step 2's sums: 2 blocks × 6)
static_assert(winograd::kTile == kImageTileRows);
// Floats of a packed kernel: a vector per position, output block and input channel.
inline std::size_t packed_floats(int inputs, int outputs, int lanes) {
    return std::size_t(kPositions) * std::size_t((outputs + lanes - 1) / lanes) *
           std::size_t(inputs) * std::size_t(lanes);
}
}  // namespace sspc::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace sspc::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;
using detail::kGroupTiles;
using sspc::winograd::kPositions;
using sspc::winograd::kSpan;
using sspc::winograd::kTile;
using winograd::OutputLine;
using winograd::PrefetchRows;
using winograd::TransformInput;

int Lanes() { return int(hn::Lanes(D())); }

// Step 2 for tiles t0 .. t0 + kTiles - 1 of the group and output blocks ob .. ob + kBlocks -
// 1: m[p][t][block] = sum over input channels i of u[p][t][i] k[p][block][i].
template <int kBlocks, int kTiles>
HWY_INLINE void Products(float* m, const float* u, const float* kernel, int inputs, int blocks,
                         int u_stride, int ob, int t0) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    for (int p = 0; p < kPositions; ++p) {
        V s[kBlocks][kTiles];
        for (int b = 0; b < kBlocks; ++b)
            for (int t = 0; t < kTiles; ++t) s[b][t] = hn::Zero(d);
        const float* up = u + (std::ptrdiff_t(p) * kGroupTiles + t0) * u_stride;
        const float* kp = kernel + (std::ptrdiff_t(p) * blocks + ob) * inputs * lanes;
        for (int i = 0; i < inputs; ++i) {
            V kv[kBlocks];
            for (int b = 0; b < kBlocks; ++b)
                kv[b] = hn::LoadU(d, kp + (std::ptrdiff_t(b) * inputs + i) * lanes);
            for (int t = 0; t < kTiles; ++t) {
                const V v = hn::Set(d, up[std::ptrdiff_t(t) * u_stride + i]);
                for (int b = 0; b < kBlocks; ++b) s[b][t] = hn::MulAdd(kv[b], v, s[b][t]);
            }
        }
        float* mp = m + ((std::ptrdiff_t(p) * kGroupTiles + t0) * blocks + ob) * lanes;
        for (int t = 0; t < kTiles; ++t)
            for (int b = 0; b < kBlocks; ++b)
                hn::StoreU(s[b][t], d, mp + (std::ptrdiff_t(t) * blocks + b) * lanes);
    }
}

// Step 2 for the group's `tiles` tiles, in runs of kTiles, kTiles / 2, ... 1 (a power of two).
template <int kBlocks, int kTiles>
HWY_INLINE void ProductsOfRest(float* m, const float* u, const float* kernel, int inputs,
                               int blocks, int u_stride, int ob, int t0, int tiles) {
    for (; t0 + kTiles <= tiles; t0 += kTiles)
        Products<kBlocks, kTiles>(m, u, kernel, inputs, blocks, u_stride, ob, t0);
    if constexpr (kTiles > 1)
        ProductsOfRest<kBlocks, kTiles / 2>(m, u, kernel, inputs, blocks, u_stride, ob, t0, tiles);
}

template <int kBlocks>
HWY_INLINE void GroupProducts(float* m, const float* u, const float* kernel, int inputs, int blocks,
                              int u_stride, int ob, int tiles) {
    if (tiles == kGroupTiles)
        Products<kBlocks, kGroupTiles>(m, u, kernel, inputs, blocks, u_stride, ob, 0);
    else
        ProductsOfRest<kBlocks, std::bit_floor(unsigned(kGroupTiles))>(m, u, kernel, inputs, blocks,
                                                                       u_stride, ob, 0, tiles);
}

// The scratch of one call: a group's transformed inputs u and products m, and the rows of
// one transform.
struct Scratch {
    float* u;
    float* m;
    float* rows;
};

// Step (3) for the group's `tiles` tiles: Y = A' m A plus `bias` (if given), then
// out = finish(that, b, at) for output block b at offset `at` of its plane (a compile-time
// choice, so that each pass's loop holds only what it needs).
template <class Finish>
HWY_INLINE void OutputTiles(float* out, const Scratch& s, const float* bias, int blocks, int w,
                            int h, std::ptrdiff_t plane, int ty, int tx0, int tiles,
                            const Finish& finish) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    for (int t = 0; t < tiles; ++t) {
        const int oy = kTile * ty, ox = kTile * (tx0 + t);
        for (int b = 0; b < blocks; ++b) {
            const float* mp = s.m + (std::ptrdiff_t(t) * blocks + b) * lanes;
            const std::ptrdiff_t m_stride = std::ptrdiff_t(kGroupTiles) * blocks * lanes;
            for (int c = 0; c < kSpan; ++c) {  // A' m: each column's rows combined
                V col[kSpan], y[kTile];
                for (int r = 0; r < kSpan; ++r)
                    col[r] = hn::LoadU(d, mp + (r * kSpan + c) * m_stride);
                OutputLine(d, col, y);
                for (int a = 0; a < kTile; ++a)
                    hn::Store(y[a], d, s.rows + (a * kSpan + c) * lanes);
            }
            const V bv = bias ? hn::LoadU(d, bias + b * lanes) : hn::Zero(d);
            float* o = out + b * plane;
            for (int a = 0; a < kTile && oy + a < h; ++a) {  // then each row's columns
                V row[kSpan], y[kTile];
                for (int c = 0; c < kSpan; ++c)
                    row[c] = hn::Load(d, s.rows + (a * kSpan + c) * lanes);
                OutputLine(d, row, y);
                for (int c = 0; c < kTile && ox + c < w; ++c) {
                    const std::ptrdiff_t at = (std::ptrdiff_t(oy + a) * w + ox + c) * lanes;
                    hn::StoreU(finish(hn::Add(y[c], bv), b, at), d, o + at);
                }
            }
        }
    }
}

// The tiles tx0 .. tx0 + tiles - 1 of tile row ty.
void Group(float* out, const BlockedImage& x, const float* kernel, int outputs, const float* bias,
           bool relu, const float* gate, int ty, int tx0, int tiles, const Scratch& s) {
    const D d;
    const int lanes = int(hn::Lanes(d)), w = x.width, h = x.height;
    const int in_blocks = (x.channels + lanes - 1) / lanes;
    const int blocks = (outputs + lanes - 1) / lanes;
    const int u_stride = in_blocks * lanes;
    const std::ptrdiff_t plane = std::ptrdiff_t(h) * w * lanes;
    const V zero = hn::Zero(d);
    // (1) u[p][t][channels] = B' d B, d the 6×6 inputs from (4 ty - 1, 4 tx - 1).
    const int y0 = kTile * ty - 1;
    const std::ptrdiff_t p_stride = std::ptrdiff_t(kGroupTiles) * u_stride;
    for (int t = 0; t < tiles; ++t) {
        const int x0 = kTile * (tx0 + t) - 1;
        const bool inside = y0 >= 0 && y0 + kSpan <= h && x0 >= 0 && x0 + kSpan <= w;
        for (int ib = 0; ib < in_blocks; ++ib) {
            const float* block = x.data + ib * plane;
            float* up = s.u + std::ptrdiff_t(t) * u_stride + ib * lanes;
            if (inside)
                TransformInput<false>(d, up, p_stride, block, y0, x0, w, h, s.rows);
            else
                TransformInput<true>(d, up, p_stride, block, y0, x0, w, h, s.rows);
        }
    }
    // The next group's inputs (and gate), on their way from memory while (2) multiplies: the
    // rest of this tile row, or the next one's first group.
    int next_x = kTile * (tx0 + tiles), next_y = kTile * ty;
    if (next_x >= w) next_x = 0, next_y += kTile;
    const int next_columns = kTile * kGroupTiles;
    for (int ib = 0; ib < in_blocks; ++ib)
        PrefetchRows(x.data + ib * plane, w, h, next_y - 1, next_y - 1 + kSpan, next_x - 1,
                     next_x + next_columns + 1);
    if (gate)
        for (int b = 0; b < blocks; ++b)
            PrefetchRows(gate + b * plane, w, h, next_y, next_y + kTile, next_x,
                         next_x + next_columns);
    // (2)
    int ob = 0;
    for (; ob + 2 <= blocks; ob += 2)
        GroupProducts<2>(s.m, s.u, kernel, x.channels, blocks, u_stride, ob, tiles);
    if (ob < blocks) GroupProducts<1>(s.m, s.u, kernel, x.channels, blocks, u_stride, ob, tiles);
    // (3) with the bias, then the ReLU or the gate.
    if (gate)
        OutputTiles(
            out, s, bias, blocks, w, h, plane, ty, tx0, tiles, [&](V v, int b, std::ptrdiff_t at) {
                return hn::IfThenElseZero(hn::Gt(hn::LoadU(d, gate + b * plane + at), zero), v);
            });
    else if (relu)
        OutputTiles(out, s, bias, blocks, w, h, plane, ty, tx0, tiles,
                    [&](V v, int, std::ptrdiff_t) { return hn::Max(v, zero); });
    else
        OutputTiles(out, s, bias, blocks, w, h, plane, ty, tx0, tiles,
                    [](V v, int, std::ptrdiff_t) { return v; });
}

void Convolve(float* out, const BlockedImage& x, const float* kernel, int outputs,
              const float* bias, bool relu, const float* gate, int row_begin, int row_end) {
    const int lanes = Lanes();
    const int in_blocks = (x.channels + lanes - 1) / lanes;
    const int blocks = (outputs + lanes - 1) / lanes;
    const auto u =
        hwy::AllocateAligned<float>(size_t(kPositions) * kGroupTiles * in_blocks * lanes);
    const auto m = hwy::AllocateAligned<float>(size_t(kGroupTiles) * kPositions * blocks * lanes);
    const auto rows = hwy::AllocateAligned<float>(size_t(kPositions) * lanes);
    const Scratch s{u.get(), m.get(), rows.get()};
    const int tiles_x = (x.width + kTile - 1) / kTile;
    for (int ty = row_begin / kTile; ty < (row_end + kTile - 1) / kTile; ++ty)
        for (int tx = 0; tx < tiles_x; tx += kGroupTiles)
            Group(out, x, kernel, outputs, bias, relu, gate, ty, tx,
                  std::min(kGroupTiles, tiles_x - tx), s);
}

// K = G g G' for each output o and input i, in double, then rounded once.
void PackKernel(float* packed, const float* oihw, int inputs, int outputs) {
    constexpr auto& kG = sspc::winograd::kG;
    const int lanes = Lanes();
    const int blocks = (outputs + lanes - 1) / lanes;
    std::fill(packed, packed + detail::packed_floats(inputs, outputs, lanes), 0.0f);
    for (int o = 0; o < outputs; ++o)
        for (int i = 0; i < inputs; ++i) {
            const float* g = oihw + (std::size_t(o) * inputs + i) * 9;
            for (int r = 0; r < kSpan; ++r)
                for (int c = 0; c < kSpan; ++c) {
                    double k = 0.0;
                    for (int a = 0; a < 3; ++a)
                        for (int b = 0; b < 3; ++b) k += kG[r][a] * double(g[a * 3 + b]) * kG[c][b];
                    const int p = r * kSpan + c;
                    packed[((std::size_t(p) * blocks + o / lanes) * inputs + i) * lanes +
                           o % lanes] = float(k);
                }
        }
}

}  // namespace sspc::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sspc {
HWY_EXPORT(Convolve);
HWY_EXPORT(Lanes);
HWY_EXPORT(PackKernel);

int image_block() { return HWY_DYNAMIC_DISPATCH(Lanes)(); }

std::size_t convolution_kernel_floats(int inputs, int outputs) {
    return detail::packed_floats(inputs, outputs, image_block());
}

void pack_convolution_kernel(float* packed, const float* oihw, int inputs, int outputs) {
    HWY_DYNAMIC_DISPATCH(PackKernel)(packed, oihw, inputs, outputs);
}

void convolve(float* out, const BlockedImage& x, const float* kernel, int outputs,
              const float* bias, bool relu, const float* gate, int row_begin, int row_end) {
    HWY_DYNAMIC_DISPATCH(Convolve)(out, x, kernel, outputs, bias, relu, gate, row_begin, row_end);
}

}  // namespace sspc
#endif
