// SPDX-License-Identifier: GPL-3.0-or-later
// sspc::oiio::post_correct, the ImageBufAlgo-style operator: output layout, ROI, pixel types,
// untouched inputs, and errors that name the buffer at fault.
#include "sspc/oiio/post_correct.hpp"

#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/oiio/image_buffers.hpp"
#include "test_support.hpp"

namespace {

using sspc::oiio::PassBuffers;

// The example frame's passes of one seed, loaded once.
struct Seed {
    OIIO::ImageBuf noisy, denoised, albedo, normal;
    explicit Seed(const std::string& file)
        : noisy(sspc::oiio::load_pass(file, "ViewLayer.Combined")),
          denoised(sspc::oiio::load_pass(file, "Composite.Combined")),
          albedo(sspc::oiio::load_pass(file, "ViewLayer.Denoising Albedo")),
          normal(sspc::oiio::load_pass(file, "ViewLayer.Denoising Normal")) {}
    PassBuffers buffers() const { return {&noisy, &denoised, &albedo, &normal}; }
};

// Cheap options: each correction takes well under a second.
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

std::vector<float> pixels_of(const OIIO::ImageBuf& buf, OIIO::ROI roi = {}) {
    if (!roi.defined()) roi = buf.roi();
    std::vector<float> v(roi.npixels() * size_t(roi.nchannels()));
    EXPECT_TRUE(buf.get_pixels(roi, OIIO::TypeFloat, v.data()));
    return v;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

class PostCorrect : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        a_ = std::make_unique<Seed>(sspc::test::example_file("example_A.exr"));
        b_ = std::make_unique<Seed>(sspc::test::example_file("example_B.exr"));
        full_ = std::make_unique<OIIO::ImageBuf>(
            sspc::oiio::post_correct(a_->buffers(), b_->buffers(), cheap_options()));
    }
    static void TearDownTestSuite() {
        a_.reset();
        b_.reset();
        full_.reset();
    }
    static std::unique_ptr<Seed> a_, b_;
    static std::unique_ptr<OIIO::ImageBuf> full_;  // the correction of the whole frame
};
std::unique_ptr<Seed> PostCorrect::a_, PostCorrect::b_;
std::unique_ptr<OIIO::ImageBuf> PostCorrect::full_;

TEST_F(PostCorrect, ResultHoldsFiniteRgbAndTheNoisyAlphaOverTheWholeImage) {
    ASSERT_FALSE(full_->has_error()) << full_->geterror();
    const OIIO::ImageSpec& spec = full_->spec();
    EXPECT_EQ(spec.width, 128);
    EXPECT_EQ(spec.height, 128);
    EXPECT_EQ(spec.format, OIIO::TypeFloat);
    EXPECT_EQ(spec.channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_EQ(spec.alpha_channel, 3);
    const std::vector<float> out = pixels_of(*full_);
    for (float v : out) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
    const OIIO::ROI alpha(0, 128, 0, 128, 0, 1, 3, 4);
    EXPECT_TRUE(same_bits(pixels_of(*full_, alpha), pixels_of(a_->noisy, alpha)));
}

TEST_F(PostCorrect, RoiSelectsTheOutputRegionOfTheFullImageCorrection) {
    const OIIO::ROI roi(32, 96, 16, 80);
    const OIIO::ImageBuf part =
        sspc::oiio::post_correct(a_->buffers(), b_->buffers(), cheap_options(), nullptr, {}, roi);
    ASSERT_FALSE(part.has_error()) << part.geterror();
    EXPECT_EQ(part.spec().x, 32);
    EXPECT_EQ(part.spec().y, 16);
    EXPECT_EQ(part.spec().width, 64);
    EXPECT_EQ(part.spec().height, 64);
    OIIO::ROI same = roi;
    same.chbegin = 0;
    same.chend = 4;
    EXPECT_TRUE(same_bits(pixels_of(part), pixels_of(*full_, same)));
}

TEST_F(PostCorrect, RoiPixelsOutsideTheImagesAreZero) {
    const OIIO::ImageBuf part = sspc::oiio::post_correct(
        a_->buffers(), b_->buffers(), cheap_options(), nullptr, {}, OIIO::ROI(120, 136, 0, 4));
    ASSERT_FALSE(part.has_error()) << part.geterror();
    float inside[4], outside[4];
    part.getpixel(127, 2, inside);
    part.getpixel(130, 2, outside);
    EXPECT_GT(inside[0] + inside[1] + inside[2], 0.0f);
    for (float v : outside) EXPECT_EQ(v, 0.0f);
}

TEST_F(PostCorrect, InitialisedDstIsWrittenOnlyInsideTheRoi) {
    OIIO::ImageBuf dst(OIIO::ImageSpec(128, 128, 4, OIIO::TypeFloat));
    const float seven[4] = {7, 7, 7, 7};
    OIIO::ImageBufAlgo::fill(dst, seven);
    ASSERT_TRUE(sspc::oiio::post_correct(dst, a_->buffers(), b_->buffers(), cheap_options(),
                                         nullptr, {}, OIIO::ROI(0, 64, 0, 128)))
        << dst.geterror();
    const OIIO::ROI left(0, 64, 0, 128, 0, 1, 0, 4), right(64, 128, 0, 128, 0, 1, 0, 4);
    EXPECT_TRUE(same_bits(pixels_of(dst, left), pixels_of(*full_, left)));
    for (float v : pixels_of(dst, right)) ASSERT_EQ(v, 7.0f);
}

TEST_F(PostCorrect, InputsAreNeverModified) {
    Seed a(sspc::test::example_file("example_A.exr"));
    const std::vector<float> before = pixels_of(a.noisy);
    const std::vector<float> albedo_before = pixels_of(a.albedo);
    const OIIO::ImageBuf out =
        sspc::oiio::post_correct(a.buffers(), b_->buffers(), cheap_options());
    ASSERT_FALSE(out.has_error()) << out.geterror();
    EXPECT_TRUE(same_bits(pixels_of(a.noisy), before));
    EXPECT_TRUE(same_bits(pixels_of(a.albedo), albedo_before));
}

TEST_F(PostCorrect, ChannelsAreChosenByNameNotByPosition) {
    // The same colours stored A, B, G, R: the operator must read them as R, G, B.
    OIIO::ImageBuf noisy_a, noisy_b;
    ASSERT_TRUE(OIIO::ImageBufAlgo::channels(noisy_a, a_->noisy, 4, {3, 2, 1, 0}));
    ASSERT_TRUE(OIIO::ImageBufAlgo::channels(noisy_b, b_->noisy, 4, {3, 2, 1, 0}));
    ASSERT_EQ(noisy_a.spec().channelnames[0], "A");
    PassBuffers a = a_->buffers(), b = b_->buffers();
    a[sspc::BufferKind::Noisy] = &noisy_a;
    b[sspc::BufferKind::Noisy] = &noisy_b;
    const OIIO::ImageBuf out = sspc::oiio::post_correct(a, b, cheap_options());
    ASSERT_FALSE(out.has_error()) << out.geterror();
    EXPECT_TRUE(same_bits(pixels_of(out), pixels_of(*full_)));
}

TEST_F(PostCorrect, HalfInputsAreReadLikeTheirFloatValues) {
    // Half buffers must give exactly what the same values stored as float give.
    Seed halves[2] = {Seed(sspc::test::example_file("example_A.exr")),
                      Seed(sspc::test::example_file("example_B.exr"))};
    Seed floats[2] = {Seed(sspc::test::example_file("example_A.exr")),
                      Seed(sspc::test::example_file("example_B.exr"))};
    for (int h = 0; h < 2; ++h)
        for (auto member : {&Seed::noisy, &Seed::denoised, &Seed::albedo, &Seed::normal}) {
            halves[h].*member = (halves[h].*member).copy(OIIO::TypeHalf);
            floats[h].*member = (halves[h].*member).copy(OIIO::TypeFloat);
        }
    ASSERT_EQ(halves[0].noisy.spec().format, OIIO::TypeHalf);
    const OIIO::ImageBuf from_half =
        sspc::oiio::post_correct(halves[0].buffers(), halves[1].buffers(), cheap_options());
    const OIIO::ImageBuf from_float =
        sspc::oiio::post_correct(floats[0].buffers(), floats[1].buffers(), cheap_options());
    ASSERT_FALSE(from_half.has_error()) << from_half.geterror();
    EXPECT_TRUE(same_bits(pixels_of(from_half), pixels_of(from_float)));
}

TEST_F(PostCorrect, WrongSizeIsAnErrorNamingTheBuffer) {
    OIIO::ImageBuf small = OIIO::ImageBufAlgo::resize(b_->albedo, "", 0, OIIO::ROI(0, 64, 0, 64));
    PassBuffers b = b_->buffers();
    b[sspc::BufferKind::Albedo] = &small;
    OIIO::ImageBuf dst;
    EXPECT_FALSE(sspc::oiio::post_correct(dst, a_->buffers(), b, cheap_options()));
    EXPECT_EQ(dst.geterror(), "post_correct: albedo_b is 64x64+0+0 but noisy_a is 128x128+0+0");
    EXPECT_FALSE(dst.initialized());
}

TEST_F(PostCorrect, MissingRequiredBufferIsAnErrorNamingIt) {
    PassBuffers b = b_->buffers();
    b[sspc::BufferKind::Denoised] = nullptr;
    const OIIO::ImageBuf out = sspc::oiio::post_correct(a_->buffers(), b, cheap_options());
    ASSERT_TRUE(out.has_error());
    EXPECT_EQ(out.geterror(), "post_correct: denoised_b is missing");
}

TEST_F(PostCorrect, FeatureOfOnlyOneHalfIsAnError) {
    PassBuffers b = b_->buffers();
    b[sspc::BufferKind::Albedo] = nullptr;
    const OIIO::ImageBuf out = sspc::oiio::post_correct(a_->buffers(), b, cheap_options());
    ASSERT_TRUE(out.has_error());
    EXPECT_EQ(out.geterror(),
              "post_correct: albedo_a is given but albedo_b is not: give both halves or neither");
}

TEST_F(PostCorrect, BadOptionsAreReported) {
    sspc::Options o = cheap_options();
    o.window = 4;
    const OIIO::ImageBuf out = sspc::oiio::post_correct(a_->buffers(), b_->buffers(), o);
    ASSERT_TRUE(out.has_error());
    EXPECT_NE(out.geterror().find("window must be odd"), std::string::npos) << out.geterror();
}

TEST_F(PostCorrect, CancellingFromProgressFailsAndLeavesDstUnchanged) {
    OIIO::ImageBuf dst(OIIO::ImageSpec(128, 128, 4, OIIO::TypeFloat));
    const float seven[4] = {7, 7, 7, 7};
    OIIO::ImageBufAlgo::fill(dst, seven);
    int calls = 0;
    EXPECT_FALSE(sspc::oiio::post_correct(dst, a_->buffers(), b_->buffers(), cheap_options(),
                                          nullptr, [&](float, std::string_view) {
                                              ++calls;
                                              return false;
                                          }));
    EXPECT_EQ(dst.geterror(), "post_correct: cancelled");
    EXPECT_GE(calls, 1);
    for (float v : pixels_of(dst)) ASSERT_EQ(v, 7.0f);
}

TEST_F(PostCorrect, ReportDescribesTheRun) {
    sspc::Report report;
    const OIIO::ImageBuf out =
        sspc::oiio::post_correct(a_->buffers(), b_->buffers(), cheap_options(), &report);
    ASSERT_FALSE(out.has_error()) << out.geterror();
    EXPECT_EQ(report.features, (std::vector<std::string>{"albedo", "normal"}));
    EXPECT_EQ(report.threads, 2);
    EXPECT_EQ(report.options.window, 5);
}

}  // namespace
