// SPDX-License-Identifier: GPL-3.0-or-later
#include "preview_image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdint>

namespace sspc::file_route {

namespace {

// The canvas of all cells, scene-linear R G B planes; cells without an image stay black.
exr::PassImage preview_canvas(const std::vector<LayerOutcome>& layers) {
    constexpr int kGap = 4;
    const int w = layers[0].corrected_linear.width, h = layers[0].corrected_linear.height;
    int columns = 3;
    for (const LayerOutcome& l : layers)
        if (!l.reference.data.empty()) columns = 4;
    const int width = columns * w + (columns - 1) * kGap;
    const int height = int(layers.size()) * h + (int(layers.size()) - 1) * kGap;
    exr::PassImage canvas = exr::PassImage::zeros({0, 0, width, height}, {"R", "G", "B"});
    for (size_t row = 0; row < layers.size(); ++row) {
        const LayerOutcome& l = layers[row];
        const exr::FloatPlanes* cells[] = {&l.noisy_mean, &l.denoised_mean, &l.corrected_linear,
                                           &l.reference};
        for (int col = 0; col < columns; ++col) {
            const exr::FloatPlanes& img = *cells[col];
            if (img.data.empty() || img.width != w || img.height != h) continue;
            const size_t plane = size_t(w) * size_t(h);
            for (int c = 0; c < 3; ++c)
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x)
                        canvas.plane(c)[size_t(int(row) * (h + kGap) + y) * size_t(width) +
                                        size_t(col * (w + kGap) + x)] =
                            img.data[size_t(std::min(c, img.channels - 1)) * plane +
                                     size_t(y) * size_t(w) + size_t(x)];
        }
    }
    return canvas;
}

// Display values to 8 bits: clamped to [0, 1], rounded (NaN to 0).
std::uint8_t to_byte(float v) {
    return std::uint8_t(std::lround(std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) * 255.0f));
}

// libpng's write callback: every byte through the checked proxy (a failure is seen there).
void write_bytes(png_structp png, png_bytep data, png_size_t size) {
    auto* file = static_cast<CheckedOutputProxy*>(png_get_io_ptr(png));
    if (file->write(data, size) != size) png_error(png, "write failed");
}

void no_flush(png_structp) {}

// Writes `canvas` (display-referred) as PNG; "" or libpng's message.
std::string write_png(CheckedOutputProxy& file, const exr::PassImage& canvas) {
    const int width = canvas.window.width, height = canvas.window.height;
    std::vector<png_byte> rgb(size_t(width) * size_t(height) * 3);
    for (size_t i = 0; i < canvas.window.pixels(); ++i)
        for (int c = 0; c < 3; ++c) rgb[3 * i + size_t(c)] = to_byte(canvas.plane(c)[i]);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        return "out of memory";
    }
    // libpng reports errors by longjmp: nothing with a destructor may live between here and
    // the calls below.
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return "libpng failed";
    }
    png_set_write_fn(png, &file, write_bytes, no_flush);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < height; ++y) png_write_row(png, &rgb[size_t(y) * size_t(width) * 3]);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return {};
}

}  // namespace

bool write_preview(CheckedOutputProxy& file, const std::vector<LayerOutcome>& layers,
                   const RequestColour& colour, std::string& error) {
    if (layers.empty()) {
        error = file.name() + ": nothing to preview";
        return false;
    }
    exr::PassImage canvas = preview_canvas(layers);
    if (error = colour.to_display(canvas); !error.empty()) {
        error = file.name() + ": " + error;
        return false;
    }
    const std::string failure = write_png(file, canvas);
    // A failed write the proxy saw is the better reason.
    if (const std::string why = file.error(); !failure.empty() || !why.empty()) {
        error = file.name() + ": cannot write: " + (why.empty() ? failure : why);
        return false;
    }
    return true;
}

}  // namespace sspc::file_route
