// SPDX-License-Identifier: GPL-3.0-or-later
// correct() on degenerate and extreme image sizes: 1x1, a single row or column, images
// smaller than the window, odd sizes, and one dimension past 8192. Each runs with the `fast`
// and `paper` presets in setting D on random content (expect_sane_correction()'s checks) and
// on a constant frame, whose correction must be that constant.
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "extreme_checks.hpp"

namespace sspc::testing {
namespace {

// ((width, height), preset)
using Case = std::tuple<std::tuple<int, int>, std::string>;

// One dimension past 8192 (SIMD rows, patch grids and row strides in int arithmetic).
constexpr int kLong = 8193;

Options options_for(int w, int h, const std::string& preset_name) {
    Options o = preset_on_small_frame(preset_name, Setting::D);
    if (w == kLong || h == kLong) {
        // Memory- and time-light: the preset's network and window, trained by the warm-up
        // step alone (16 of the 513 patches of 16x16). The stride stays 16: a larger one
        // would move the grid's offset (H - ceil(H / stride) stride) / 2 hundreds of pixels
        // out across the short side, and the buffers (mirrored over the patches' domain) with it.
        o.epochs = 0;
    }
    return o;
}

void make_constant(ExtremeFrame& f) {
    for (Buffer b : {Buffer::NoisyA, Buffer::DenoisedA})
        for (size_t i = 0; i < f[b].size(); ++i) f[b][i] = 0.2f + 0.3f * float(i % 3);
    f.fill(Buffer::AlbedoA, 0.6f);
    f.fill(Buffer::NormalA, 0.5f);
    f.fill(Buffer::VisibilityA, 1.0f);
    f.fill(Buffer::DepthA, 7.0f);
    for (int i = 0; i < int(Buffer::Count); i += 2) f[Buffer(i + 1)] = f[Buffer(i)];
}

class SizeExtreme : public ::testing::TestWithParam<Case> {};

TEST_P(SizeExtreme, RandomContentIsCorrectedSanely) {
    const auto& [size, preset_name] = GetParam();
    const auto [w, h] = size;
    const ExtremeFrame f(w, h);
    const Options o = options_for(w, h, preset_name);
    const Outcome r = expect_sane_correction(f, o, {});
    EXPECT_EQ(r.out.size(), 3 * size_t(w) * h);
}

TEST_P(SizeExtreme, ConstantFrameStaysConstant) {
    const auto& [size, preset_name] = GetParam();
    const auto [w, h] = size;
    ExtremeFrame f(w, h);
    make_constant(f);
    const Outcome r = expect_sane_correction(f, options_for(w, h, preset_name), {});
    ASSERT_TRUE(r.status);
    for (size_t i = 0; i < r.out.size(); ++i) {
        const float expected = 0.2f + 0.3f * float(i % 3);
        ASSERT_NEAR(r.out[i], expected, 1e-5f * expected) << "pixel " << i / 3;
    }
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
    const auto& [size, preset_name] = info.param;
    return std::to_string(std::get<0>(size)) + "x" + std::to_string(std::get<1>(size)) + "_" +
           preset_name;
}

INSTANTIATE_TEST_SUITE_P(
    FastAndPaper, SizeExtreme,
    ::testing::Combine(::testing::Values(std::tuple{1, 1}, std::tuple{1, 9}, std::tuple{9, 1},
                                         std::tuple{3, 5}, std::tuple{10, 18}, std::tuple{13, 17},
                                         std::tuple{kLong, 2}, std::tuple{2, kLong}),
                       ::testing::Values(std::string("fast"), std::string("paper"))),
    case_name);

}  // namespace
}  // namespace sspc::testing
