// SPDX-License-Identifier: GPL-3.0-or-later
// The 3×3 convolution pass over a blocked image by Winograd's F(4×4, 3×3) (Lavin and Gray,
// "Fast Algorithms for Convolutional Neural Networks", 2016), written once with Highway and
// dispatched per target.
//
// Each 4×4 tile of outputs of the correlation with a 3×3 kernel g is
//   Y = A' [(G g G') ⊙ (B' d B)] A
// over the 6×6 inputs d around it, with the matrices of kBt, kG and kAt below: 36 products
// per input and output channel where the direct sum takes 144, for adds in the transforms.
// A group of up to 6 tiles of one tile row goes through three steps: (1) its inputs'
// transforms B' d B, a vector of channels at a time; (2) for each of the 36 positions, the
// products summed over the input channels, the lanes being output channels (as in
// weight_gradient.cpp): each transformed input broadcast against a vector of the transformed
// kernel, 12 sums in registers (two output blocks × 6 tiles), 2 vector loads and 6
// broadcasts per 12 FMAs; (3) the output transform, the bias and the ReLU. Each output is
// computed in the same order whatever the thread count.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "blocked_convolution.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/aligned_allocator.h>
#include <hwy/highway.h>

#include <algorithm>
#include <bit>
#include <cstddef>

#include "blocked_convolution.hpp"

#ifndef SSPC_BLOCKED_CONVOLUTION_SHARED_
#define SSPC_BLOCKED_CONVOLUTION_SHARED_
namespace sspc::detail {
constexpr int kTile = 4;                   // outputs of a tile, each way (kImageTileRows)
constexpr int kSpan = kTile + 2;           // its inputs, each way
constexpr int kPositions = kSpan * kSpan;  // of a transformed tile, row by row
constexpr int kGroupTiles = 6;             // tiles of one group (step 2's sums: 2 blocks × 6)
static_assert(kTile == kImageTileRows);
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
using detail::kPositions;
using detail::kSpan;
using detail::kTile;

int Lanes() { return int(hn::Lanes(D())); }

// r = B' d for one line of 6 values,
//   B' = [4 0 -5 0 1 0; 0 -4 -4 1 1 0; 0 4 -4 -1 1 0; 0 -2 -1 2 1 0; 0 2 -1 -2 1 0;
//         0 4 0 -5 0 1].
HWY_INLINE void InputLine(D d, const V (&x)[kSpan], V (&r)[kSpan]) {
    const V four = hn::Set(d, 4.0f), five = hn::Set(d, 5.0f), two = hn::Set(d, 2.0f);
    const V a = hn::Add(x[1], x[2]), b = hn::Add(x[3], x[4]);  // rows 1, 2
    const V c = hn::Sub(x[1], x[2]), e = hn::Sub(x[4], x[3]);
    const V f = hn::Sub(x[4], x[2]), g = hn::Sub(x[1], x[3]);  // rows 3, 4
    r[0] = hn::MulAdd(four, x[0], hn::NegMulAdd(five, x[2], x[4]));
    r[1] = hn::NegMulAdd(four, a, b);
    r[2] = hn::MulAdd(four, c, e);
    r[3] = hn::NegMulAdd(two, g, f);
    r[4] = hn::MulAdd(two, g, f);
    r[5] = hn::MulAdd(four, x[1], hn::NegMulAdd(five, x[3], x[5]));
}

// y = A' m for one line of 6 values, A' = [1 1 1 1 1 0; 0 1 -1 2 -2 0; 0 1 1 4 4 0;
// 0 1 -1 8 -8 1].
HWY_INLINE void OutputLine(D d, const V (&m)[kSpan], V (&y)[kTile]) {
    const V a = hn::Add(m[1], m[2]), b = hn::Add(m[3], m[4]);
    const V c = hn::Sub(m[1], m[2]), e = hn::Sub(m[3], m[4]);
    y[0] = hn::Add(hn::Add(m[0], a), b);
    y[1] = hn::MulAdd(hn::Set(d, 2.0f), e, c);
    y[2] = hn::MulAdd(hn::Set(d, 4.0f), b, a);
    y[3] = hn::Add(hn::MulAdd(hn::Set(d, 8.0f), e, c), m[5]);
}

// One tile's inputs d, the 6×6 pixels from (y0, x0) of the w × h channel block at `block`
// (with kEdge, those outside the image are 0), transformed to B' d B, position p's vector
// at up[p * p_stride]; `rows` is a scratch of kPositions vectors.
template <bool kEdge>
HWY_INLINE void TransformInput(D d, float* up, std::ptrdiff_t p_stride, const float* block, int y0,
                               int x0, int w, int h, float* rows) {
    const int lanes = int(hn::Lanes(d));
    for (int r = 0; r < kSpan; ++r) {  // d B: each row's columns combined
        V x[kSpan], e[kSpan];
        for (int c = 0; c < kSpan; ++c) {
            const int yy = y0 + r, xx = x0 + c;
            if (kEdge && (yy < 0 || yy >= h || xx < 0 || xx >= w))
                x[c] = hn::Zero(d);
            else
                x[c] = hn::LoadU(d, block + (std::ptrdiff_t(yy) * w + xx) * lanes);
        }
        InputLine(d, x, e);
        for (int c = 0; c < kSpan; ++c) hn::Store(e[c], d, rows + (r * kSpan + c) * lanes);
    }
    for (int c = 0; c < kSpan; ++c) {  // then each column's rows
        V x[kSpan], e[kSpan];
        for (int r = 0; r < kSpan; ++r) x[r] = hn::Load(d, rows + (r * kSpan + c) * lanes);
        InputLine(d, x, e);
        for (int r = 0; r < kSpan; ++r) hn::StoreU(e[r], d, up + (r * kSpan + c) * p_stride);
    }
}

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

// The tiles tx0 .. tx0 + tiles - 1 of tile row ty.
void Group(float* out, const BlockedImage& x, const float* kernel, int outputs, const float* bias,
           bool relu, int ty, int tx0, int tiles, const Scratch& s) {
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
    // (2)
    int ob = 0;
    for (; ob + 2 <= blocks; ob += 2)
        GroupProducts<2>(s.m, s.u, kernel, x.channels, blocks, u_stride, ob, tiles);
    if (ob < blocks) GroupProducts<1>(s.m, s.u, kernel, x.channels, blocks, u_stride, ob, tiles);
    // (3) Y = A' m A, then the bias and the ReLU.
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
            const V bv = bias ? hn::LoadU(d, bias + b * lanes) : zero;
            float* o = out + b * plane;
            for (int a = 0; a < kTile && oy + a < h; ++a) {  // then each row's columns
                V row[kSpan], y[kTile];
                for (int c = 0; c < kSpan; ++c)
                    row[c] = hn::Load(d, s.rows + (a * kSpan + c) * lanes);
                OutputLine(d, row, y);
                for (int c = 0; c < kTile && ox + c < w; ++c) {
                    V v = hn::Add(y[c], bv);
                    if (relu) v = hn::Max(v, zero);
                    hn::StoreU(v, d, o + (std::ptrdiff_t(oy + a) * w + ox + c) * lanes);
                }
            }
        }
    }
}

void Convolve(float* out, const BlockedImage& x, const float* kernel, int outputs,
              const float* bias, bool relu, int row_begin, int row_end) {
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
            Group(out, x, kernel, outputs, bias, relu, ty, tx, std::min(kGroupTiles, tiles_x - tx),
                  s);
}

// K = G g G' for each output o and input i,
//   G = [1/4 0 0; -1/6 -1/6 -1/6; -1/6 1/6 -1/6; 1/24 1/12 1/6; 1/24 -1/12 1/6; 0 0 1],
// in double, then rounded once.
void PackKernel(float* packed, const float* oihw, int inputs, int outputs) {
    constexpr double kG[kSpan][3] = {{1.0 / 4, 0, 0},
                                     {-1.0 / 6, -1.0 / 6, -1.0 / 6},
                                     {-1.0 / 6, 1.0 / 6, -1.0 / 6},
                                     {1.0 / 24, 1.0 / 12, 1.0 / 6},
                                     {1.0 / 24, -1.0 / 12, 1.0 / 6},
                                     {0, 0, 1}};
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
              const float* bias, bool relu, int row_begin, int row_end) {
    HWY_DYNAMIC_DISPATCH(Convolve)(out, x, kernel, outputs, bias, relu, row_begin, row_end);
}

}  // namespace sspc
#endif
