// SPDX-License-Identifier: GPL-3.0-or-later
#include "scene_loader.hpp"

#include <cstdlib>
#include <filesystem>

#include "sspc/oiio/image_buffers.hpp"

namespace sspc::bench {

std::string scene_data_dir() {
    if (const char* env = std::getenv("SSPC_DATA")) return env;
    return std::string(SSPC_SOURCE_DIR) + "/../shared/data";
}

namespace {

bool read(const std::string& file, const std::string& pass, int channels, SceneFrame& f,
          std::vector<float>& out, std::string& error) {
    OIIO::ImageBuf buf = oiio::load_pass(file, pass);
    if (buf.has_error()) {
        error = buf.geterror();
        return false;
    }
    OIIO::ROI roi = buf.roi();
    roi.chbegin = 0, roi.chend = channels;
    if (f.width == 0) f.width = roi.width(), f.height = roi.height();
    if (roi.width() != f.width || roi.height() != f.height) {
        error = file + ": pass '" + pass + "' has another size than the first file";
        return false;
    }
    out.resize(size_t(f.width) * f.height * channels);
    buf.get_pixels(roi, OIIO::TypeFloat, out.data());
    return true;
}

double mean_relmse(const SceneFrame& f, const std::vector<float>& a, const std::vector<float>& b) {
    std::vector<float> mean(a.size());
    for (size_t i = 0; i < a.size(); ++i) mean[i] = 0.5f * (a[i] + b[i]);
    return relmse(ImageView::interleaved(mean.data(), f.width, f.height, 3), f.reference_view());
}

}  // namespace

bool load_scene(const std::string& dir, const std::string& scene, const std::string& spp,
                SceneFrame& f, std::string& error, bool nfor) {
    const std::string base = dir + "/" + scene + "/" + scene + "_" + spp + "spp_";
    const std::string a = base + "A.exr", b = base + "B.exr";
    const std::string da = nfor ? base + "A_nfor.exr" : a, db = nfor ? base + "B_nfor.exr" : b;
    return read(a, "ViewLayer.Combined", 3, f, f.noisy_a, error) &&
           read(b, "ViewLayer.Combined", 3, f, f.noisy_b, error) &&
           read(da, "Composite.Combined", 3, f, f.denoised_a, error) &&
           read(db, "Composite.Combined", 3, f, f.denoised_b, error) &&
           read(a, "ViewLayer.Denoising Albedo", 3, f, f.albedo_a, error) &&
           read(b, "ViewLayer.Denoising Albedo", 3, f, f.albedo_b, error) &&
           read(a, "ViewLayer.Denoising Normal", 3, f, f.normal_a, error) &&
           read(b, "ViewLayer.Denoising Normal", 3, f, f.normal_b, error) &&
           read(a, "ViewLayer.AO", 1, f, f.visibility_a, error) &&
           read(b, "ViewLayer.AO", 1, f, f.visibility_b, error) &&
           read(dir + "/" + scene + "/" + scene + "_ref.exr", "ViewLayer.Combined", 3, f,
                f.reference, error);
}

Inputs SceneFrame::inputs() const {
    auto v = [&](const std::vector<float>& p, int c) {
        return ImageView::interleaved(p.data(), width, height, c);
    };
    Inputs in;
    in.view(Half::A, BufferKind::Noisy) = v(noisy_a, 3);
    in.view(Half::B, BufferKind::Noisy) = v(noisy_b, 3);
    in.view(Half::A, BufferKind::Denoised) = v(denoised_a, 3);
    in.view(Half::B, BufferKind::Denoised) = v(denoised_b, 3);
    in.view(Half::A, BufferKind::Albedo) = v(albedo_a, 3);
    in.view(Half::B, BufferKind::Albedo) = v(albedo_b, 3);
    in.view(Half::A, BufferKind::Normal) = v(normal_a, 3);
    in.view(Half::B, BufferKind::Normal) = v(normal_b, 3);
    in.view(Half::A, BufferKind::Visibility) = v(visibility_a, 1);
    in.view(Half::B, BufferKind::Visibility) = v(visibility_b, 1);
    return in;
}

ImageView SceneFrame::reference_view() const {
    return ImageView::interleaved(reference.data(), width, height, 3);
}

double SceneFrame::denoised_relmse() const { return mean_relmse(*this, denoised_a, denoised_b); }
double SceneFrame::noisy_relmse() const { return mean_relmse(*this, noisy_a, noisy_b); }

}  // namespace sspc::bench
