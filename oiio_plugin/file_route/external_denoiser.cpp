// SPDX-License-Identifier: GPL-3.0-or-later
#include "external_denoiser.hpp"

#include <new>
#include <vector>

#include "frame_inputs.hpp"
#include "sspc/oiio/channel_selection.hpp"

namespace sspc::file_route {

namespace {

// The three channels `role` selects of `buf`, interleaved.
std::vector<float> interleaved(const OIIO::ImageBuf& buf, oiio::ChannelRole role) {
    const OIIO::ImageSpec& spec = buf.spec();
    const std::vector<int> channels = oiio::select_channels(spec, role);
    const size_t pixels = size_t(spec.width) * size_t(spec.height);
    std::vector<float> out(3 * pixels), plane(pixels);
    for (size_t c = 0; c < 3; ++c) {
        OIIO::ROI roi = buf.roi();
        roi.chbegin = channels[c], roi.chend = channels[c] + 1;
        buf.get_pixels(roi, OIIO::TypeFloat, plane.data());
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
            const OIIO::ImageBuf& noisy = in.buffer(h, BufferKind::Noisy);
            const std::vector<float> colour = interleaved(noisy, oiio::ChannelRole::Colour);
            std::vector<float> albedo, normal;
            if (in.has(h, BufferKind::Albedo))
                albedo = interleaved(in.buffer(h, BufferKind::Albedo), oiio::ChannelRole::Colour);
            if (in.has(h, BufferKind::Normal))
                normal = interleaved(in.buffer(h, BufferKind::Normal), oiio::ChannelRole::Vector);
            OIIO::ImageSpec spec(noisy.spec().width, noisy.spec().height, 3, OIIO::TypeFloat);
            spec.x = noisy.spec().x, spec.y = noisy.spec().y;
            spec.full_x = noisy.spec().full_x, spec.full_y = noisy.spec().full_y;
            spec.full_width = noisy.spec().full_width, spec.full_height = noisy.spec().full_height;
            spec.channelnames = {"R", "G", "B"};
            std::vector<float> output(colour.size());
            DenoiserImages images;
            images.width = spec.width, images.height = spec.height;
            images.noisy = colour.data();
            images.albedo = albedo.empty() ? nullptr : albedo.data();
            images.normal = normal.empty() ? nullptr : normal.data();
            images.output = output.data();
            if (std::string why = denoiser.run(images); !why.empty()) {
                error = denoiser.name + " failed on " + what + ": " + why;
                return false;
            }
            OIIO::ImageBuf denoised(spec);
            denoised.set_pixels(OIIO::ROI::All(), OIIO::TypeFloat, output.data());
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
