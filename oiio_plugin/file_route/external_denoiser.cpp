// SPDX-License-Identifier: GPL-3.0-or-later
#include "external_denoiser.hpp"

#include <new>
#include <vector>

#include "frame_inputs.hpp"
#include "sspc/exr/channel_selection.hpp"

namespace sspc::file_route {

namespace {

// The three channels `role` selects of `image`, interleaved.
std::vector<float> interleaved(const exr::PassImage& image, exr::ChannelRole role) {
    const std::vector<int> channels = exr::select_channels(image.channel_names, role);
    const size_t pixels = image.window.pixels();
    std::vector<float> out(3 * pixels);
    for (size_t c = 0; c < 3; ++c) {
        const float* plane = image.plane(channels[c]);
        for (size_t i = 0; i < pixels; ++i) out[3 * i + c] = plane[i];
    }
    return out;
}

}  // namespace

bool run_external_denoiser(const ExternalDenoiser& denoiser, LayerInputs& in, std::string& error) {
    for (Half h : kBothHalves) {
        const std::string what =
            std::string(in.view_layer.empty() ? "" : "'" + in.view_layer + "', ") + "seed " +
            (h == Half::A ? "A" : "B");
        try {
            const exr::PassImage& noisy = in.buffer(h, BufferKind::Noisy);
            const std::vector<float> colour = interleaved(noisy, exr::ChannelRole::Colour);
            std::vector<float> albedo, normal;
            if (in.has(h, BufferKind::Albedo))
                albedo = interleaved(in.buffer(h, BufferKind::Albedo), exr::ChannelRole::Colour);
            if (in.has(h, BufferKind::Normal))
                normal = interleaved(in.buffer(h, BufferKind::Normal), exr::ChannelRole::Vector);
            std::vector<float> output(colour.size());
            DenoiserImages images;
            images.width = noisy.window.width, images.height = noisy.window.height;
            images.noisy = colour.data();
            images.albedo = albedo.empty() ? nullptr : albedo.data();
            images.normal = normal.empty() ? nullptr : normal.data();
            images.output = output.data();
            if (std::string why = denoiser.run(images); !why.empty()) {
                error = denoiser.name + " failed on " + what + ": " + why;
                return false;
            }
            exr::PassImage denoised = exr::PassImage::zeros(noisy.window, {"R", "G", "B"});
            const size_t pixels = noisy.window.pixels();
            for (int c = 0; c < 3; ++c)
                for (size_t i = 0; i < pixels; ++i)
                    denoised.plane(c)[i] = output[3 * i + size_t(c)];
            in.buffer(h, BufferKind::Denoised) = std::move(denoised);
            in.sources[size_t(h)][size_t(BufferKind::Denoised)] =
                denoiser.name + " of " + in.source(h, BufferKind::Noisy);
        } catch (const std::bad_alloc&) {
            error = "out of memory denoising " + what;
            return false;
        }
    }
    return true;
}

}  // namespace sspc::file_route
