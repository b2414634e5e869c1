// SPDX-License-Identifier: GPL-3.0-or-later
// The training patch grid follows METHOD.md's corner rule.
#include <gtest/gtest.h>

#include "patch_grid.hpp"

namespace sspc {
namespace {

TEST(PatchGrid, A256FrameHasSixteenPatchesFromTheOrigin) {
    const auto p = patch_grid(256, 256, 128, 64);
    ASSERT_EQ(p.size(), 16u);
    EXPECT_EQ(p[0].x, 0);
    EXPECT_EQ(p[0].y, 0);
    EXPECT_EQ(p[15].x, 192);  // reaches 64 pixels past the right edge
    EXPECT_EQ(p[15].y, 192);
    EXPECT_EQ(p[5].width, 128);
}

TEST(PatchGrid, OffsetsAreHalfTheOverhangTruncatedTowardZero) {
    // W = 100: nX = 2, sx = (100 - 128) / 2 = -14; H = 130: nY = 3, sy = (130 - 192) / 2 = -31.
    const auto p = patch_grid(100, 130, 128, 64);
    ASSERT_EQ(p.size(), 6u);
    EXPECT_EQ(p[0].x, -14);
    EXPECT_EQ(p[0].y, -31);
    EXPECT_EQ(p[1].x, 50);
    EXPECT_EQ(p[5].y, -31 + 128);
    // 65 - 128 = -63 is odd: C division truncates -31.5 to -31.
    EXPECT_EQ(patch_grid(65, 65, 128, 64)[0].x, -31);
}

TEST(PatchGrid, DomainCoversEveryPatchAndTheWindow) {
    const Region d = patch_domain(100, 130, 128, 64, 9);
    EXPECT_EQ(d.x, -14 - 9);
    EXPECT_EQ(d.y, -31 - 9);
    EXPECT_EQ(d.x + d.width, 50 + 128 + 9);
    EXPECT_EQ(d.y + d.height, -31 + 128 + 128 + 9);
}

}  // namespace
}  // namespace sspc
