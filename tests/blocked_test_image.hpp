// SPDX-License-Identifier: GPL-3.0-or-later
// A random image in the blocked layout of our network kernels (blocked_image.hpp), and the
// same values plain in double, for tests against sums written out.
#pragma once

#include <random>
#include <vector>

#include "blocked_image.hpp"

namespace sspc::testing {

struct BlockedTestImage {
    int channels, height, width;
    std::vector<float> blocked;
    std::vector<double> plain;  // [channel][y][x]
    BlockedTestImage(int c, int h, int w, unsigned seed) : channels(c), height(h), width(w) {
        const int block = image_block();
        blocked.assign(size_t(blocks()) * block * h * w, 0.0f);  // padding channels stay 0
        plain.assign(size_t(c) * h * w, 0.0);
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        for (int ch = 0; ch < c; ++ch)
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const float v = u(rng);
                    blocked[((size_t(ch / block) * h + y) * w + x) * block + ch % block] = v;
                    plain[(size_t(ch) * h + y) * w + x] = v;
                }
    }
    int blocks() const { return (channels + image_block() - 1) / image_block(); }
    BlockedImage view() const { return {blocked.data(), channels, height, width}; }
    // The value of channel c at (y, x); 0 outside the image (the zero padding).
    double at(int c, int y, int x) const {
        if (y < 0 || y >= height || x < 0 || x >= width) return 0.0;
        return plain[(size_t(c) * height + y) * width + x];
    }
};

}  // namespace sspc::testing
