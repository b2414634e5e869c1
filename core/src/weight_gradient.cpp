// SPDX-License-Identifier: GPL-3.0-or-later
// The 3×3 weight gradient, written once with Highway and dispatched per target.
//
// Lanes are output channels: an activation blocked by the vector width holds one pixel's
// block of output gradients in one vector, and each input value is broadcast against it.
// A loop over a row's pixels keeps 12 sums in registers (two output blocks × two input
// channels, or one block × four, × the three columns kx of one kernel row ky): enough
// independent FMAs to hide their latency, with 2 vector loads and 6 broadcasts per 12 FMAs
// (one load and 12 broadcasts with one block). Rows are the outer loop, so that what one
// output row reads (its gradients and three input rows) stays in the caches.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "weight_gradient.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include <algorithm>
#include <cstddef>

#include "weight_gradient.hpp"

#ifndef SSPC_WEIGHT_GRADIENT_SHARED_
#define SSPC_WEIGHT_GRADIENT_SHARED_
namespace sspc::detail {
// Floats of a partial: a vector per output block, input channel and kernel tap.
inline std::size_t partial_floats(int inputs, int outputs, int lanes) {
    return std::size_t((outputs + lanes - 1) / lanes) * std::size_t(inputs) * 9 *
           std::size_t(lanes);
}
}  // namespace sspc::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace sspc::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;

int Block() { return int(hn::Lanes(D())); }

// One kernel row ky of the sums for output blocks ob .. ob + kBlocks - 1 and input channels
// i .. i + kInputs - 1, over the pixels of output row y (input row yy = y + ky - 1).
template <int kBlocks, int kInputs>
HWY_INLINE void RowSums(float* partial, const BlockedImage& x, const BlockedImage& g, int ob, int i,
                        int y, int ky) {
    const D d;
    const int lanes = Block(), w = x.width;
    const std::ptrdiff_t plane = std::ptrdiff_t(x.height) * w * lanes;
    const int yy = y + ky - 1;
    // The partial's vector for (block, input, k).
    auto slot = [&](int b, int c, int k) {
        return partial + ((std::ptrdiff_t(ob + b) * x.channels + (i + c)) * 9 + k) * lanes;
    };
    V s[kBlocks][kInputs][3];
    for (int b = 0; b < kBlocks; ++b)
        for (int c = 0; c < kInputs; ++c)
            for (int kx = 0; kx < 3; ++kx) s[b][c][kx] = hn::LoadU(d, slot(b, c, ky * 3 + kx));
    const float* gp[kBlocks];
    for (int b = 0; b < kBlocks; ++b)
        gp[b] = g.data + (ob + b) * plane + std::ptrdiff_t(y) * w * lanes;
    const float* xp[kInputs];
    for (int c = 0; c < kInputs; ++c)
        xp[c] =
            x.data + ((i + c) / lanes) * plane + std::ptrdiff_t(yy) * w * lanes + (i + c) % lanes;
    // Pixel px of the row; its left (kx = 0) and right (kx = 2) neighbours lie outside the
    // image at the row's ends, where the zero padding adds nothing.
    auto pixel = [&](int px, bool left, bool right) {
        V gv[kBlocks];
        for (int b = 0; b < kBlocks; ++b) gv[b] = hn::LoadU(d, gp[b] + std::ptrdiff_t(px) * lanes);
        for (int c = 0; c < kInputs; ++c) {
            const float* in = xp[c] + std::ptrdiff_t(px) * lanes;
            if (left) {
                const V v = hn::Set(d, in[-lanes]);
                for (int b = 0; b < kBlocks; ++b) s[b][c][0] = hn::MulAdd(gv[b], v, s[b][c][0]);
            }
            const V v = hn::Set(d, in[0]);
            for (int b = 0; b < kBlocks; ++b) s[b][c][1] = hn::MulAdd(gv[b], v, s[b][c][1]);
            if (right) {
                const V vr = hn::Set(d, in[lanes]);
                for (int b = 0; b < kBlocks; ++b) s[b][c][2] = hn::MulAdd(gv[b], vr, s[b][c][2]);
            }
        }
    };
    pixel(0, false, w > 1);
    for (int px = 1; px + 1 < w; ++px) pixel(px, true, true);
    if (w > 1) pixel(w - 1, true, false);
    for (int b = 0; b < kBlocks; ++b)
        for (int c = 0; c < kInputs; ++c)
            for (int kx = 0; kx < 3; ++kx) hn::StoreU(s[b][c][kx], d, slot(b, c, ky * 3 + kx));
}

void WeightGradient(float* partial, const BlockedImage& x, const BlockedImage& g, int row_begin,
                    int row_end) {
    const int lanes = Block();
    const int blocks = (g.channels + lanes - 1) / lanes;
    std::fill(partial, partial + detail::partial_floats(x.channels, g.channels, lanes), 0.0f);
    for (int y = row_begin; y < row_end; ++y)
        for (int ky = 0; ky < 3; ++ky) {
            if (y + ky - 1 < 0 || y + ky - 1 >= x.height) continue;  // zero padding rows
            for (int ob = 0; ob < blocks; ob += 2) {
                if (ob + 1 < blocks) {  // two output blocks, two inputs at a time
                    int i = 0;
                    for (; i + 2 <= x.channels; i += 2) RowSums<2, 2>(partial, x, g, ob, i, y, ky);
                    if (i < x.channels) RowSums<2, 1>(partial, x, g, ob, i, y, ky);
                    continue;
                }
                int i = 0;  // the last (or only) block: four inputs at a time
                for (; i + 4 <= x.channels; i += 4) RowSums<1, 4>(partial, x, g, ob, i, y, ky);
                const int left = x.channels - i;
                if (left == 3) RowSums<1, 3>(partial, x, g, ob, i, y, ky);
                if (left == 2) RowSums<1, 2>(partial, x, g, ob, i, y, ky);
                if (left == 1) RowSums<1, 1>(partial, x, g, ob, i, y, ky);
            }
        }
}

}  // namespace sspc::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sspc {
HWY_EXPORT(Block);
HWY_EXPORT(WeightGradient);

int weight_gradient_block() { return HWY_DYNAMIC_DISPATCH(Block)(); }

std::size_t weight_gradient_floats(int inputs, int outputs) {
    return detail::partial_floats(inputs, outputs, weight_gradient_block());
}

void weight_gradient(float* partial, const BlockedImage& x, const BlockedImage& g, int row_begin,
                     int row_end) {
    HWY_DYNAMIC_DISPATCH(WeightGradient)(partial, x, g, row_begin, row_end);
}

void add_to_oihw(float* oihw, const float* partial, int inputs, int outputs) {
    const int lanes = weight_gradient_block();
    for (int o = 0; o < outputs; ++o)
        for (int i = 0; i < inputs; ++i)
            for (int k = 0; k < 9; ++k)
                oihw[(std::size_t(o) * inputs + i) * 9 + k] +=
                    partial[((std::size_t(o / lanes) * inputs + i) * 9 + k) * lanes + o % lanes];
}

}  // namespace sspc
#endif
