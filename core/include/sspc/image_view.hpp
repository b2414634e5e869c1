// SPDX-License-Identifier: GPL-3.0-or-later
// Strided views of float images: how callers hand pixels to sspc without copies.
#pragma once

#include <cstddef>

namespace sspc {

/// A read-only view of a float image owned by the caller. Sample (x, y, c) lives at
/// data[y * row_stride + x * pixel_stride + c * channel_stride]; strides count floats, so
/// interleaved (RGBRGB...), planar (RRR...GGG...) and padded layouts are all views.
/// A default-constructed view is "absent" (used for optional feature buffers).
struct ImageView {
    const float* data = nullptr;
    int width = 0;
    int height = 0;
    int channels = 0;
    std::ptrdiff_t pixel_stride = 0;
    std::ptrdiff_t row_stride = 0;
    std::ptrdiff_t channel_stride = 1;

    /// Interleaved, tightly packed pixels (e.g. a NumPy H×W×C array).
    static ImageView interleaved(const float* data, int width, int height, int channels) {
        return {data, width, height, channels, channels, std::ptrdiff_t(width) * channels, 1};
    }
    /// Planar channels, one width×height plane after the other.
    static ImageView planar(const float* data, int width, int height, int channels) {
        return {data, width, height, channels, 1, width, std::ptrdiff_t(width) * height};
    }

    bool present() const { return data != nullptr; }
    float at(int x, int y, int c) const {
        return data[y * row_stride + x * pixel_stride + c * channel_stride];
    }
};

/// A writable view of a float image owned by the caller; same addressing as ImageView.
struct MutableImageView {
    float* data = nullptr;
    int width = 0;
    int height = 0;
    int channels = 0;
    std::ptrdiff_t pixel_stride = 0;
    std::ptrdiff_t row_stride = 0;
    std::ptrdiff_t channel_stride = 1;

    static MutableImageView interleaved(float* data, int width, int height, int channels) {
        return {data, width, height, channels, channels, std::ptrdiff_t(width) * channels, 1};
    }
    static MutableImageView planar(float* data, int width, int height, int channels) {
        return {data, width, height, channels, 1, width, std::ptrdiff_t(width) * height};
    }

    bool present() const { return data != nullptr; }
    float& at(int x, int y, int c) const {
        return data[y * row_stride + x * pixel_stride + c * channel_stride];
    }
    operator ImageView() const {
        return {data, width, height, channels, pixel_stride, row_stride, channel_stride};
    }
};

}  // namespace sspc
