// SPDX-License-Identifier: GPL-3.0-or-later
// The training patch grid follows METHOD.md's corner rule; where a step's patches share
// their interiors.
#include <gtest/gtest.h>

#include <vector>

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

// Where patches of one step overlap, each pixel is computed once per network context: by
// its patch where the network's padding reaches it (within `margin` of the border), else by
// the first patch that has it at least `margin` inside; the runs tile each patch in order.
TEST(SharedInteriors, EveryPixelIsComputedOrTakenFromTheFirstPatchThatComputedIt) {
    const int margin = 9;
    std::vector<Region> patches = patch_grid(256, 256, 128, 64);
    patches.push_back(patches[5]);  // the warm-up step draws with replacement
    const auto runs = shared_interiors(patches, margin);
    ASSERT_EQ(runs.size(), patches.size());
    auto deep_inside = [&](const Region& r, int x, int y) {
        return x >= r.x + margin && x < r.x + r.width - margin && y >= r.y + margin &&
               y < r.y + r.height - margin;
    };
    long long computed = 0;
    for (size_t i = 0; i < patches.size(); ++i) {
        const Region& p = patches[i];
        int x = p.x, y = p.y;  // the next pixel the runs must cover
        for (const PatchRun& run : runs[i]) {
            if (x == p.x + p.width) x = p.x, ++y;
            ASSERT_EQ(run.y, y) << "patch " << i;
            ASSERT_EQ(run.x, x) << "patch " << i;
            ASSERT_GT(run.count, 0);
            ASSERT_LE(run.x + run.count, p.x + p.width);
            for (int k = run.x; k < run.x + run.count; ++k) {
                int first = -1;  // the first earlier patch with the pixel deep inside
                if (deep_inside(p, k, y))
                    for (size_t j = 0; j < i && first < 0; ++j)
                        if (deep_inside(patches[j], k, y)) first = int(j);
                ASSERT_EQ(run.source, first) << "patch " << i << " pixel " << k << ", " << y;
            }
            if (run.source < 0) computed += run.count;
            x += run.count;
        }
        EXPECT_EQ(y, p.y + p.height - 1);
        EXPECT_EQ(x, p.x + p.width);
    }
    // Each patch's border ring of 128^2 - 110^2 pixels, and the union of the interiors once
    // (9 ... 311 on both axes); the repeated patch computes only its ring.
    EXPECT_EQ(computed, 17LL * (128 * 128 - 110 * 110) + 302LL * 302);
    // With no overlap (stride = size) every pixel is its patch's own.
    for (const auto& r : shared_interiors(patch_grid(256, 256, 128, 128), margin))
        for (const PatchRun& run : r) EXPECT_EQ(run.source, -1);
}

}  // namespace
}  // namespace sspc
