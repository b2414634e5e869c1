// SPDX-License-Identifier: GPL-3.0-or-later
// Winograd's F(4×4, 3×3) (Lavin and Gray, "Fast Algorithms for Convolutional Neural
// Networks", 2016), the matrices both of our network kernels use: the convolution pass
// (blocked_convolution.cpp) and the weight gradient (weight_gradient.cpp). A 4×4 tile of
// outputs of the correlation with a 3×3 kernel g is
//   Y = A' [(G g G') ⊙ (B' d B)] A
// over the 6×6 inputs d around it, with
//   B' = [4 0 -5 0 1 0; 0 -4 -4 1 1 0; 0 4 -4 -1 1 0; 0 -2 -1 2 1 0; 0 2 -1 -2 1 0;
//         0 4 0 -5 0 1],
//   A' = [1 1 1 1 1 0; 0 1 -1 2 -2 0; 0 1 1 4 4 0; 0 1 -1 8 -8 1],
//   G  = kG below.
// Included once per Highway target (the -inl.h convention: its guard toggles with
// HWY_TARGET_TOGGLE), after a file's own includes.

#ifndef SSPC_WINOGRAD_SHARED_
#define SSPC_WINOGRAD_SHARED_
namespace sspc::winograd {
constexpr int kTile = 4;                   // outputs of a tile, each way
constexpr int kSpan = kTile + 2;           // its inputs, each way
constexpr int kPositions = kSpan * kSpan;  // of a transformed tile, row by row
// G, applied in double where a kernel's weights are transformed (G g G') or a weight
// gradient is taken back from the transformed domain (G' M G).
constexpr double kG[kSpan][3] = {{1.0 / 4, 0, 0},
                                 {-1.0 / 6, -1.0 / 6, -1.0 / 6},
                                 {-1.0 / 6, 1.0 / 6, -1.0 / 6},
                                 {1.0 / 24, 1.0 / 12, 1.0 / 6},
                                 {1.0 / 24, -1.0 / 12, 1.0 / 6},
                                 {0, 0, 1}};
}  // namespace sspc::winograd
#endif

#if defined(SSPC_WINOGRAD_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SSPC_WINOGRAD_INL_H_
#undef SSPC_WINOGRAD_INL_H_
#else
#define SSPC_WINOGRAD_INL_H_
#endif

#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include <algorithm>
#include <cstddef>

HWY_BEFORE_NAMESPACE();
namespace sspc::HWY_NAMESPACE::winograd {
namespace hn = hwy::HWY_NAMESPACE;
using sspc::winograd::kSpan;
using sspc::winograd::kTile;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;

// r = B' x for one line of 6 values.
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

// y = A' m for one line of 6 values.
HWY_INLINE void OutputLine(D d, const V (&m)[kSpan], V (&y)[kTile]) {
    const V a = hn::Add(m[1], m[2]), b = hn::Add(m[3], m[4]);
    const V c = hn::Sub(m[1], m[2]), e = hn::Sub(m[3], m[4]);
    y[0] = hn::Add(hn::Add(m[0], a), b);
    y[1] = hn::MulAdd(hn::Set(d, 2.0f), e, c);
    y[2] = hn::MulAdd(hn::Set(d, 4.0f), b, a);
    y[3] = hn::Add(hn::MulAdd(hn::Set(d, 8.0f), e, c), m[5]);
}

// m = A y for one line of 4 values (OutputLine's transpose): the outputs' gradients taken
// to the transformed domain.
HWY_INLINE void GradientLine(D d, const V (&y)[kTile], V (&m)[kSpan]) {
    const V a = hn::Add(y[0], y[2]), b = hn::Add(y[1], y[3]);
    const V c = hn::MulAdd(hn::Set(d, 4.0f), y[2], y[0]);
    const V e = hn::Mul(hn::Set(d, 2.0f), hn::MulAdd(hn::Set(d, 4.0f), y[3], y[1]));
    m[0] = y[0];
    m[1] = hn::Add(a, b);
    m[2] = hn::Sub(a, b);
    m[3] = hn::Add(c, e);
    m[4] = hn::Sub(c, e);
    m[5] = y[3];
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

// Asks for rows [y_begin, y_end) × columns [x_begin, x_end) of the w × h channel block at
// `block` (clipped to the image) to be brought into the cache: the transforms read a few
// pixels of 6 rows at a time, which in the network's passes come from memory, and without
// this their loads stalled (benchmarks/RESULTS.md, "Sixth round").
HWY_INLINE void PrefetchRows(const float* block, int w, int h, int y_begin, int y_end, int x_begin,
                             int x_end) {
    const int lanes = int(hn::Lanes(D()));
    constexpr int kLine = 64;  // bytes
    x_begin = std::max(x_begin, 0), x_end = std::min(x_end, w);
    if (x_begin >= x_end) return;
    const std::ptrdiff_t bytes =
        std::ptrdiff_t(x_end - x_begin) * lanes * std::ptrdiff_t(sizeof(float));
    for (int y = std::max(y_begin, 0); y < std::min(y_end, h); ++y) {
        const char* p =
            reinterpret_cast<const char*>(block + (std::ptrdiff_t(y) * w + x_begin) * lanes);
        for (std::ptrdiff_t at = 0; at < bytes; at += kLine) hwy::Prefetch(p + at);
    }
}

}  // namespace sspc::HWY_NAMESPACE::winograd
HWY_AFTER_NAMESPACE();

#endif  // SSPC_WINOGRAD_INL_H_
