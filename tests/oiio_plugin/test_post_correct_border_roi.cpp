// SPDX-License-Identifier: GPL-3.0-or-later
// sspc::oiio::post_correct with ROIs that touch the image border: every corner, single rows
// and columns along the edges, and ROIs that start outside the image. Training always uses
// the whole image, so the ROI's pixels must be the whole-image correction's bit for bit, and
// the ROI's pixels outside the image 0.
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/oiio/image_buffers.hpp"
#include "sspc/oiio/post_correct.hpp"
#include "test_support.hpp"

namespace {

using sspc::oiio::PassBuffers;

struct Seed {
    OIIO::ImageBuf noisy, denoised, albedo, normal;
    explicit Seed(const std::string& file)
        : noisy(sspc::oiio::load_pass(file, "ViewLayer.Combined")),
          denoised(sspc::oiio::load_pass(file, "Composite.Combined")),
          albedo(sspc::oiio::load_pass(file, "ViewLayer.Denoising Albedo")),
          normal(sspc::oiio::load_pass(file, "ViewLayer.Denoising Normal")) {}
    PassBuffers buffers() const { return {&noisy, &denoised, &albedo, &normal}; }
};

// Well under a second per correction.
sspc::Options cheap_options() {
    sspc::Options o = *sspc::preset("fast");
    o.epochs = 1;
    o.window = 5;
    o.hidden_layers = 2;
    o.patch_size = 64;
    o.patch_stride = 64;
    o.batch_size = 4;
    o.threads = 2;
    return o;
}

class PostCorrectBorderRoi : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        a_ = std::make_unique<Seed>(sspc::test::example_file("example_A.exr"));
        b_ = std::make_unique<Seed>(sspc::test::example_file("example_B.exr"));
        full_ = std::make_unique<OIIO::ImageBuf>(
            sspc::oiio::post_correct(a_->buffers(), b_->buffers(), cheap_options()));
    }
    static void TearDownTestSuite() { a_.reset(), b_.reset(), full_.reset(); }

    // Corrects over `roi` and compares with the whole-image correction: RGB and alpha of
    // pixels inside the image bitwise, pixels outside it 0.
    static void expect_roi_matches_full_correction(const OIIO::ROI& roi) {
        SCOPED_TRACE("ROI x " + std::to_string(roi.xbegin) + ".." + std::to_string(roi.xend) +
                     " y " + std::to_string(roi.ybegin) + ".." + std::to_string(roi.yend));
        const OIIO::ImageBuf part = sspc::oiio::post_correct(a_->buffers(), b_->buffers(),
                                                             cheap_options(), nullptr, {}, roi);
        ASSERT_FALSE(part.has_error()) << part.geterror();
        ASSERT_EQ(part.spec().x, roi.xbegin);
        ASSERT_EQ(part.spec().y, roi.ybegin);
        ASSERT_EQ(part.spec().width, roi.width());
        ASSERT_EQ(part.spec().height, roi.height());
        const OIIO::ROI image = full_->roi();
        int inside = 0;
        for (int y = roi.ybegin; y < roi.yend; ++y)
            for (int x = roi.xbegin; x < roi.xend; ++x) {
                float got[4], want[4] = {0, 0, 0, 0};
                part.getpixel(x, y, got, 4);
                if (image.contains(x, y)) full_->getpixel(x, y, want, 4), ++inside;
                ASSERT_EQ(std::memcmp(got, want, sizeof got), 0)
                    << "pixel (" << x << ", " << y << ") " << got[0] << " vs " << want[0];
            }
        EXPECT_GT(inside, 0);
    }

    static std::unique_ptr<Seed> a_, b_;
    static std::unique_ptr<OIIO::ImageBuf> full_;
};
std::unique_ptr<Seed> PostCorrectBorderRoi::a_, PostCorrectBorderRoi::b_;
std::unique_ptr<OIIO::ImageBuf> PostCorrectBorderRoi::full_;

TEST_F(PostCorrectBorderRoi, CornersMatchTheWholeImageCorrection) {
    ASSERT_FALSE(full_->has_error()) << full_->geterror();
    ASSERT_EQ(full_->spec().width, 128);
    expect_roi_matches_full_correction(OIIO::ROI(0, 13, 0, 11));        // top left
    expect_roi_matches_full_correction(OIIO::ROI(115, 128, 0, 7));      // top right
    expect_roi_matches_full_correction(OIIO::ROI(0, 9, 117, 128));      // bottom left
    expect_roi_matches_full_correction(OIIO::ROI(119, 128, 121, 128));  // bottom right
}

TEST_F(PostCorrectBorderRoi, EdgeRowsAndColumnsMatchTheWholeImageCorrection) {
    expect_roi_matches_full_correction(OIIO::ROI(0, 128, 0, 1));        // first row
    expect_roi_matches_full_correction(OIIO::ROI(0, 128, 127, 128));    // last row
    expect_roi_matches_full_correction(OIIO::ROI(0, 1, 0, 128));        // first column
    expect_roi_matches_full_correction(OIIO::ROI(127, 128, 0, 128));    // last column
    expect_roi_matches_full_correction(OIIO::ROI(127, 128, 127, 128));  // the last pixel
}

TEST_F(PostCorrectBorderRoi, RoisReachingPastTheBorderAreZeroOutside) {
    expect_roi_matches_full_correction(OIIO::ROI(-5, 6, -3, 4));        // past the top left
    expect_roi_matches_full_correction(OIIO::ROI(125, 131, 124, 133));  // past the bottom right
    expect_roi_matches_full_correction(OIIO::ROI(-2, 130, 60, 62));     // wider than the image
}

}  // namespace
