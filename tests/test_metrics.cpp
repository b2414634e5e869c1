// SPDX-License-Identifier: GPL-3.0-or-later
// The metrics every tool reports.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sspc/metrics.hpp"

namespace sspc {
namespace {

TEST(Metrics, RelMseDividesByTheSquaredMeanOfTheReferencePlusEpsilon) {
    // One pixel: ref (1, 2, 3) -> mean 2, denominator 4.01; errors (1, 0, -1).
    const std::vector<float> ref = {1, 2, 3}, x = {2, 2, 2};
    const ImageView r = ImageView::interleaved(ref.data(), 1, 1, 3);
    const ImageView v = ImageView::interleaved(x.data(), 1, 1, 3);
    EXPECT_NEAR(relmse(v, r), (1.0 + 0.0 + 1.0) / 4.01 / 3.0, 1e-12);
    EXPECT_NEAR(mse(v, r), 2.0 / 3.0, 1e-12);
    EXPECT_NEAR(psnr(v, r), -10.0 * std::log10(2.0 / 3.0), 1e-9);
    EXPECT_NEAR(smape(v, r), (1.0 / 3.01 + 0.0 + 1.0 / 5.01) / 3.0, 1e-9);
}

TEST(Metrics, IdenticalImagesHaveZeroErrorAndInfinitePsnr) {
    const std::vector<float> a = {0.5f, 0.1f, 0.2f, 1, 1, 1};
    const ImageView v = ImageView::interleaved(a.data(), 2, 1, 3);
    EXPECT_EQ(relmse(v, v), 0.0);
    EXPECT_TRUE(std::isinf(psnr(v, v)));
}

TEST(Metrics, SizeMismatchGivesNaN) {
    const std::vector<float> a(12, 1.0f);
    EXPECT_TRUE(std::isnan(relmse(ImageView::interleaved(a.data(), 2, 2, 3),
                                  ImageView::interleaved(a.data(), 4, 1, 3))));
}

TEST(Metrics, TemporalRelMseIsRelMseOfTheFrameToFrameChanges) {
    // One pixel: the reference goes from (1, 1, 1) to (2, 3, 4) (change (1, 2, 3), mean 2);
    // the image from (1, 1, 1) to (3, 3, 3) (change (2, 2, 2)): errors (1, 0, -1).
    const std::vector<float> ref_prev = {1, 1, 1}, ref = {2, 3, 4}, x_prev = {1, 1, 1},
                             x = {3, 3, 3};
    auto view = [](const std::vector<float>& v) {
        return ImageView::interleaved(v.data(), 1, 1, 3);
    };
    EXPECT_NEAR(temporal_relmse(view(x), view(x_prev), view(ref), view(ref_prev)),
                (1.0 + 0.0 + 1.0) / 4.01 / 3.0, 1e-12);
    // A constant offset in both frames (a bias that does not flicker) does not count.
    const std::vector<float> biased_prev = {1.5f, 1.5f, 1.5f}, biased = {2.5f, 3.5f, 4.5f};
    EXPECT_NEAR(temporal_relmse(view(biased), view(biased_prev), view(ref), view(ref_prev)), 0.0,
                1e-12);
}

TEST(Metrics, TemporalRelMseOfFramesOfOtherSizesIsNaN) {
    const std::vector<float> a(12, 1.0f);
    const ImageView two = ImageView::interleaved(a.data(), 2, 2, 3),
                    four = ImageView::interleaved(a.data(), 4, 1, 3);
    EXPECT_TRUE(std::isnan(temporal_relmse(two, two, two, four)));
    EXPECT_TRUE(std::isnan(temporal_relmse(two, four, two, two)));
    EXPECT_EQ(temporal_relmse(two, two, two, two), 0.0);
}

}  // namespace
}  // namespace sspc
