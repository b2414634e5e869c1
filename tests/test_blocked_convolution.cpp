// SPDX-License-Identifier: GPL-3.0-or-later
// The 3×3 convolution pass (Winograd's F(4×4, 3×3)) against its definition written out in
// double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "blocked_convolution.hpp"
#include "blocked_test_image.hpp"

namespace sspc {
namespace {

using Image = testing::BlockedTestImage;

struct Layer {
    int inputs, outputs;
    std::vector<float> oihw, bias;
    Layer(int i, int o, unsigned seed) : inputs(i), outputs(o), oihw(size_t(o) * i * 9), bias(o) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        for (float& w : oihw) w = u(rng);
        for (float& b : bias) b = u(rng);
    }
    // out[o](y, x) = bias[o] + sum over i, ky, kx of W[o][i][ky][kx] X[i](y + ky - 1, x + kx - 1),
    // and the sum of the terms' magnitudes (for the tolerance).
    double written_out(const Image& x, int o, int y, int px, double& magnitude) const {
        double sum = bias[size_t(o)];
        magnitude = std::abs(sum);
        for (int i = 0; i < inputs; ++i)
            for (int k = 0; k < 9; ++k) {
                const double t =
                    oihw[(size_t(o) * inputs + i) * 9 + k] * x.at(i, y + k / 3 - 1, px + k % 3 - 1);
                sum += t, magnitude += std::abs(t);
            }
        return sum;
    }
};

// The kernel over `bands` bands of rows (band_first_row()) against the sum written out,
// every channel of the output, its padding channels included; with `gated`, through a gate
// of random values (half of them not > 0).
void expect_matches(int inputs, int outputs, int height, int width, bool relu, int bands = 1,
                    bool gated = false) {
    const Image x(inputs, height, width, 1), gate(outputs, height, width, 3);
    const Layer layer(inputs, outputs, 2);
    const int block = image_block(), blocks = (outputs + block - 1) / block;
    std::vector<float> kernel(convolution_kernel_floats(inputs, outputs), -1.0f);
    pack_convolution_kernel(kernel.data(), layer.oihw.data(), inputs, outputs);
    std::vector<float> bias(size_t(blocks) * block, 0.0f);
    std::copy(layer.bias.begin(), layer.bias.end(), bias.begin());
    std::vector<float> out(size_t(blocks) * block * height * width, -7.0f);
    for (int b = 0; b < bands; ++b)
        convolve(out.data(), x.view(), kernel.data(), outputs, bias.data(), relu,
                 gated ? gate.blocked.data() : nullptr, band_first_row(b, bands, height),
                 band_first_row(b + 1, bands, height));
    for (int o = 0; o < blocks * block; ++o)
        for (int y = 0; y < height; ++y)
            for (int px = 0; px < width; ++px) {
                const float got = out[((size_t(o / block) * height + y) * width + px) * block +
                                      size_t(o % block)];
                double magnitude = 0.0, want = 0.0;
                if (o < outputs) want = layer.written_out(x, o, y, px, magnitude);
                if (relu) want = std::max(want, 0.0);
                if (gated && !(o < outputs && gate.at(o, y, px) > 0.0)) want = 0.0;
                // The transforms (coefficients up to 8 and down to 1/24) add roundings of
                // about 1e-6 of the terms' size.
                ASSERT_NEAR(got, want, 4e-6 * (1.0 + magnitude))
                    << "output " << o << " at (" << px << ", " << y << ") of " << inputs << " -> "
                    << outputs << " on " << width << "x" << height << (relu ? " with" : " without")
                    << " the ReLU, " << bands << " bands" << (gated ? ", gated" : "");
            }
}

TEST(BlockedConvolution, MatchesTheSumWrittenOutForThePapersLayers) {
    expect_matches(16, 16, 10, 14, true);
    expect_matches(13, 16, 10, 14, true);   // the first layer: padding input channels
    expect_matches(16, 15, 10, 14, false);  // the last layer: a padding output channel
}

// Heights and widths not a multiple of 4 leave part tiles at the bottom and the right;
// widths of more than a group of 6 tiles, and group remainders of 4, 2 and 1 tiles; images
// one pixel wide or high.
TEST(BlockedConvolution, MatchesTheSumWrittenOutForOddShapes) {
    expect_matches(5, 3, 7, 9, true);
    expect_matches(16, 16, 3, 29, true);  // 8 tiles a row: 6 + 2
    expect_matches(9, 17, 5, 20, false);  // 5 tiles: 4 + 1
    expect_matches(16, 15, 6, 44, true);  // 11 tiles: 6 + 4 + 1
    expect_matches(2, 40, 1, 7, false);
    expect_matches(3, 9, 8, 1, true);
    expect_matches(1, 1, 1, 1, false);
}

// The backward pass through the ReLU of the layer below: the last layer's and a hidden
// one's, and with part tiles.
TEST(BlockedConvolution, TheGateZeroesWhereItIsNotPositive) {
    expect_matches(15, 16, 10, 14, false, 1, true);
    expect_matches(16, 16, 12, 9, false, 3, true);
    expect_matches(5, 13, 7, 9, false, 1, true);
}

TEST(BlockedConvolution, BandsOfRowsGiveTheWholeImage) {
    expect_matches(16, 16, 12, 9, true, 3);  // a tile row each
    expect_matches(7, 5, 9, 6, false, 5);    // empty bands, and a last one of one row
}

}  // namespace
}  // namespace sspc
