// SPDX-License-Identifier: GPL-3.0-or-later
// End to end on real Cycles renders: the corrected image is closer to the reference than the
// denoiser's output. Runs on a crop of the bundled example frame; with SSPC_DATA set at
// configure time, also on every scene of that data folder.
#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "sspc/oiio/image_buffers.hpp"
#include "sspc/sspc.hpp"

namespace sspc {
namespace {

// One pass of a file, cropped to `roi`, as interleaved float.
struct Pass {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;
    ImageView view() const {
        return ImageView::interleaved(pixels.data(), width, height, channels);
    }
};

Pass load(const std::string& file, const std::string& pass, OIIO::ROI roi, int channels) {
    OIIO::ImageBuf buf = oiio::load_pass(file, pass);
    EXPECT_FALSE(buf.has_error()) << buf.geterror();
    if (!roi.defined()) roi = buf.roi();
    roi.chbegin = 0, roi.chend = channels;
    Pass p{roi.width(), roi.height(), channels, {}};
    p.pixels.resize(size_t(p.width) * p.height * channels);
    buf.get_pixels(roi, OIIO::TypeFloat, p.pixels.data());
    return p;
}

struct Result {
    double noisy, denoised, corrected;
};

Result correct_files(const std::string& seed_a, const std::string& seed_b,
                     const std::string& denoised_a, const std::string& denoised_b,
                     const std::string& reference, OIIO::ROI roi, const Options& options) {
    const Pass ya = load(seed_a, "ViewLayer.Combined", roi, 3);
    const Pass yb = load(seed_b, "ViewLayer.Combined", roi, 3);
    const Pass za = load(denoised_a, "Composite.Combined", roi, 3);
    const Pass zb = load(denoised_b, "Composite.Combined", roi, 3);
    const Pass aa = load(seed_a, "ViewLayer.Denoising Albedo", roi, 3);
    const Pass ab = load(seed_b, "ViewLayer.Denoising Albedo", roi, 3);
    const Pass na = load(seed_a, "ViewLayer.Denoising Normal", roi, 3);
    const Pass nb = load(seed_b, "ViewLayer.Denoising Normal", roi, 3);
    const Pass va = load(seed_a, "ViewLayer.AO", roi, 1);
    const Pass vb = load(seed_b, "ViewLayer.AO", roi, 1);
    const Pass ref = load(reference, "ViewLayer.Combined", roi, 3);
    Inputs in;
    in.view(Half::A, BufferKind::Noisy) = ya.view();
    in.view(Half::B, BufferKind::Noisy) = yb.view();
    in.view(Half::A, BufferKind::Denoised) = za.view();
    in.view(Half::B, BufferKind::Denoised) = zb.view();
    in.view(Half::A, BufferKind::Albedo) = aa.view();
    in.view(Half::B, BufferKind::Albedo) = ab.view();
    in.view(Half::A, BufferKind::Normal) = na.view();
    in.view(Half::B, BufferKind::Normal) = nb.view();
    in.view(Half::A, BufferKind::Visibility) = va.view();
    in.view(Half::B, BufferKind::Visibility) = vb.view();
    std::vector<float> out(ya.pixels.size()), noisy(out.size()), denoised(out.size());
    for (size_t i = 0; i < out.size(); ++i) {
        noisy[i] = 0.5f * (ya.pixels[i] + yb.pixels[i]);
        denoised[i] = 0.5f * (za.pixels[i] + zb.pixels[i]);
    }
    const Status s =
        correct(MutableImageView::interleaved(out.data(), ya.width, ya.height, 3), in, options);
    EXPECT_TRUE(s) << s.message;
    auto view = [&](const std::vector<float>& v) {
        return ImageView::interleaved(v.data(), ya.width, ya.height, 3);
    };
    return {relmse(view(noisy), ref.view()), relmse(view(denoised), ref.view()),
            relmse(view(out), ref.view())};
}

TEST(ExampleFrame, PaperPresetOnACropBeatsTheDenoiser) {
    const std::string dir = SSPC_EXAMPLE_DATA;
    const OIIO::ROI crop(16, 112, 24, 120);  // 96x96, off-centre: the patches cross the crop
    const Result r =
        correct_files(dir + "/example_A.exr", dir + "/example_B.exr", dir + "/example_A.exr",
                      dir + "/example_B.exr", dir + "/example_ref.exr", crop, *preset("paper"));
    std::printf("example crop relMSE: noisy %.5f denoised %.5f corrected %.5f\n", r.noisy,
                r.denoised, r.corrected);
    EXPECT_LT(r.denoised, r.noisy);
    EXPECT_LT(r.corrected, 0.8 * r.denoised);
}

#ifdef SSPC_DATA
// Every scene and budget of the data folder, bilateral denoiser, paper preset, seed 0.
TEST(SharedData, PaperPresetBeatsTheBilateralDenoiserOnEveryScene) {
    const std::string dir = SSPC_DATA;
    for (const char* scene : {"cornell", "dof_monkeys", "glossy_interior", "volume"})
        for (const char* spp : {"32", "128"}) {
            const std::string base = dir + "/" + scene + "/" + scene + "_" + spp + "spp_";
            const Result r = correct_files(
                base + "A.exr", base + "B.exr", base + "A.exr", base + "B.exr",
                dir + "/" + scene + "/" + scene + "_ref.exr", OIIO::ROI(), *preset("paper"));
            std::printf("%s %s spp: noisy %.5f denoised %.5f corrected %.5f\n", scene, spp, r.noisy,
                        r.denoised, r.corrected);
            EXPECT_LT(r.corrected, r.denoised) << scene << " " << spp;
        }
}
#endif

}  // namespace
}  // namespace sspc
