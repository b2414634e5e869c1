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

}  // namespace
}  // namespace sspc
