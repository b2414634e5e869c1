// SPDX-License-Identifier: GPL-3.0-or-later
#include "preview_image.hpp"

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>

namespace sspc::file_route {

bool write_preview(OIIO::Filesystem::IOProxy& file, const std::string& path,
                   const std::string& format_name, const std::vector<LayerOutcome>& layers,
                   const RequestColour& colour, std::string& error) {
    constexpr int kGap = 4;
    if (layers.empty()) {
        error = path + ": nothing to preview";
        return false;
    }
    const int w = layers[0].corrected_linear.width, h = layers[0].corrected_linear.height;
    int columns = 3;
    for (const LayerOutcome& l : layers)
        if (!l.reference.data.empty()) columns = 4;
    const int width = columns * w + (columns - 1) * kGap;
    const int height = int(layers.size()) * h + (int(layers.size()) - 1) * kGap;
    OIIO::ImageBuf canvas(OIIO::ImageSpec(width, height, 3, OIIO::TypeFloat),
                          OIIO::InitializePixels::Yes);
    float* pixels = static_cast<float*>(canvas.localpixels());
    for (size_t row = 0; row < layers.size(); ++row) {
        const LayerOutcome& l = layers[row];
        const oiio::FloatPlanes* cells[] = {&l.noisy_mean, &l.denoised_mean, &l.corrected_linear,
                                            &l.reference};
        for (int col = 0; col < columns; ++col) {
            const oiio::FloatPlanes& img = *cells[col];
            if (img.data.empty() || img.width != w || img.height != h) continue;
            const size_t plane = size_t(w) * size_t(h);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const size_t at = (size_t(int(row) * (h + kGap) + y) * size_t(width) +
                                       size_t(col * (w + kGap) + x)) *
                                      3;
                    for (int c = 0; c < 3; ++c)
                        pixels[at + size_t(c)] =
                            img.data[size_t(std::min(c, img.channels - 1)) * plane +
                                     size_t(y) * size_t(w) + size_t(x)];
                }
        }
    }
    if (error = colour.to_display(canvas); !error.empty()) {
        error = path + ": " + error;
        return false;
    }
    canvas.set_write_ioproxy(&file);
    const bool written = canvas.write(path, OIIO::TypeUInt8, format_name);
    // A failed write the proxy saw is the better reason, and may be the only one (see
    // checked_output_proxy.hpp).
    if (const std::string why = file.error(); !written || !why.empty()) {
        error = path + ": cannot write: " + (why.empty() ? canvas.geterror() : why);
        return false;
    }
    return true;
}

}  // namespace sspc::file_route
