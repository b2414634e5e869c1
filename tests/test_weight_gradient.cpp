// SPDX-License-Identifier: GPL-3.0-or-later
// The 3×3 weight and bias gradient kernel against its definition written out in double.
#include <gtest/gtest.h>

#include <vector>

#include "blocked_test_image.hpp"
#include "weight_gradient.hpp"

namespace sspc {
namespace {

using Image = testing::BlockedTestImage;

// dW[o][i][ky][kx] = sum over pixels of G[o](y, x) X[i](y + ky - 1, x + kx - 1), OIHW, then
// db[o] = sum over pixels of G[o](y, x).
std::vector<double> written_out(const Image& x, const Image& g) {
    std::vector<double> dw(size_t(g.channels) * x.channels * 9, 0.0);
    for (int o = 0; o < g.channels; ++o) {
        double db = 0.0;
        for (int y = 0; y < g.height; ++y)
            for (int px = 0; px < g.width; ++px) db += g.at(o, y, px);
        dw.push_back(db);
    }
    for (int o = 0; o < g.channels; ++o)
        for (int i = 0; i < x.channels; ++i)
            for (int k = 0; k < 9; ++k)
                for (int y = 0; y < g.height; ++y)
                    for (int px = 0; px < g.width; ++px)
                        dw[(size_t(o) * x.channels + i) * 9 + size_t(k)] +=
                            g.at(o, y, px) * x.at(i, y + k / 3 - 1, px + k % 3 - 1);
    return dw;
}

// The kernel over `pieces` bands of rows, their partials summed, then in OIHW and the bias.
std::vector<float> kernel(const Image& x, const Image& g, int pieces) {
    const size_t floats = weight_gradient_floats(x.channels, g.channels);
    std::vector<float> sum(floats, 0.0f), partial(floats);
    for (int p = 0; p < pieces; ++p) {
        weight_gradient(partial.data(), x.view(), g.view(), band_first_row(p, pieces, g.height),
                        band_first_row(p + 1, pieces, g.height));
        for (size_t i = 0; i < floats; ++i) sum[i] += partial[i];
    }
    const size_t weights = size_t(g.channels) * x.channels * 9;
    std::vector<float> oihw(weights + size_t(g.channels), 0.0f);
    add_to_oihw(oihw.data(), sum.data(), x.channels, g.channels);
    add_to_bias(oihw.data() + weights, sum.data(), x.channels, g.channels);
    return oihw;
}

void expect_matches(int inputs, int outputs, int height, int width, int pieces) {
    const Image x(inputs, height, width, 1), g(outputs, height, width, 2);
    const std::vector<double> want = written_out(x, g);
    const std::vector<float> got = kernel(x, g, pieces);
    ASSERT_EQ(got.size(), want.size());
    // Each sum has height × width products of values in [-1, 1].
    const double tolerance = 1e-6 * height * width;
    for (size_t k = 0; k < want.size(); ++k)
        ASSERT_NEAR(got[k], want[k], tolerance)
            << "gradient " << k << " (OIHW, then the bias) of " << outputs << "x" << inputs
            << " on " << width << "x" << height << ", " << pieces << " pieces";
}

TEST(WeightGradient, MatchesTheSumWrittenOutForThePapersLayers) {
    expect_matches(16, 16, 9, 11, 1);
    expect_matches(16, 15, 9, 11, 1);  // the last layer: a padding output channel
}

// Channel counts that leave a block part-filled or odd (the kernel pairs inputs and output
// blocks), and images one pixel wide or high, where both neighbours of a pixel are padding.
TEST(WeightGradient, MatchesTheSumWrittenOutForOddShapes) {
    expect_matches(13, 3, 6, 5, 1);
    expect_matches(1, 40, 4, 3, 1);
    expect_matches(5, 17, 1, 7, 1);
    expect_matches(3, 9, 7, 1, 1);
    expect_matches(2, 2, 1, 1, 1);
}

// Bands of rows summed give the whole image's gradient: each band reads the rows above
// and below it.
TEST(WeightGradient, BandsOfRowsSumToTheWholeImage) {
    expect_matches(16, 16, 13, 8, 4);
    expect_matches(7, 5, 5, 6, 5);  // bands of a pair of rows, of one row, and empty ones
}

TEST(WeightGradient, AnEmptyBandGivesZeros) {
    const Image x(4, 9, 3, 1), g(4, 9, 3, 2);
    std::vector<float> partial(weight_gradient_floats(4, 4), 1.0f);
    weight_gradient(partial.data(), x.view(), g.view(), kImageTileRows, kImageTileRows);
    for (float v : partial) ASSERT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace sspc
