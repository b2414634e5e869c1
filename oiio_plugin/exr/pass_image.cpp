// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/pass_image.hpp"

#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <new>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/exr/file_parts.hpp"

namespace sspc::exr {

namespace {

// Rows read between two questions to keep_going: a few milliseconds of decoding.
constexpr int kRowsPerBlock = 64;

std::string out_of_memory(const DataWindow& window) {
    return "out of memory for " + std::to_string(window.width) + "x" +
           std::to_string(window.height) + " pixels";
}

// Reads channels `channels` (indices into `file`, the headers of `filename`) of `filename` as
// float into `out` (its channel names: `names`), `keep_going` asked between blocks of
// scanlines. Returns false with `error` ("cancelled" when stopped, else the reason, without
// the file's name).
bool read_float_channels(const std::string& filename, const FileParts& file,
                         const std::vector<int>& channels, std::vector<std::string> names,
                         PassImage& out, std::string& error,
                         const std::function<bool()>& keep_going) {
    try {
        PassImage image = PassImage::zeros(file.window, std::move(names));
        Imf::MultiPartInputFile in(filename.c_str());
        const Imath::Box2i box = file.parts[0].dataWindow();
        const size_t x_stride = sizeof(float), y_stride = x_stride * size_t(file.window.width);
        for (size_t p = 0; p < file.parts.size(); ++p) {
            Imf::FrameBuffer frame;
            for (size_t i = 0; i < channels.size(); ++i) {
                const int c = channels[i];
                if (file.part_of[size_t(c)] != int(p)) continue;
                // Make() offsets the base pointer by the data window's origin.
                frame.insert(
                    file.channel_names[size_t(c)],
                    Imf::Slice::Make(Imf::FLOAT, image.plane(int(i)), box, x_stride, y_stride));
            }
            if (frame.begin() == frame.end()) continue;
            Imf::InputPart part(in, int(p));
            part.setFrameBuffer(frame);
            for (int y = box.min.y; y <= box.max.y; y += kRowsPerBlock) {
                if (keep_going && !keep_going()) {
                    error = "cancelled";
                    return false;
                }
                part.readPixels(y, std::min(y + kRowsPerBlock - 1, box.max.y));
            }
        }
        out = std::move(image);
        return true;
    } catch (const std::bad_alloc&) {
        error = out_of_memory(file.window);
    } catch (const std::exception& e) {
        error = e.what();
    }
    return false;
}

}  // namespace

FloatPlanes PassImage::select(const std::vector<int>& channels) const {
    FloatPlanes p = FloatPlanes::zeros(window.width, window.height, int(channels.size()));
    const size_t n = window.pixels();
    for (size_t i = 0; i < channels.size(); ++i)
        std::memcpy(p.data.data() + i * n, plane(channels[i]), n * sizeof(float));
    return p;
}

PassImage PassImage::zeros(const DataWindow& window, std::vector<std::string> names) {
    PassImage image;
    image.window = window;
    image.planes = FloatPlanes::zeros(window.width, window.height, int(names.size()));
    image.channel_names = std::move(names);
    return image;
}

bool load_pass(const std::string& filename, std::string_view full_pass, std::int64_t max_pixels,
               PassImage& out, std::string& error, const std::function<bool()>& keep_going) {
    const std::string pass_text = " (pass '" + std::string(full_pass) + "')";
    FileParts file;
    if (!read_file_parts(filename, max_pixels, file, error)) {
        error += pass_text;
        return false;
    }
    const std::vector<int> channels = pass_channels(file.channel_names, full_pass);
    if (channels.empty()) {
        std::string have;
        for (const std::string& p : pass_names(file.channel_names))
            have += (have.empty() ? "" : ", ") + (p.empty() ? "(unlayered)" : p);
        error = filename + ": no pass '" + std::string(full_pass) +
                "' (have: " + (have.empty() ? "no channels" : have) + ")";
        return false;
    }
    if (error = oversized_image(file.window, filename, max_pixels, sizeof(float) * channels.size());
        !error.empty()) {
        error += pass_text;
        return false;
    }
    std::vector<std::string> names;
    for (int c : channels)
        names.push_back(split_channel_name(file.channel_names[size_t(c)]).channel);
    if (!read_float_channels(filename, file, channels, std::move(names), out, error, keep_going)) {
        error = filename + ": cannot read pass '" + std::string(full_pass) + "': " + error;
        return false;
    }
    return true;
}

bool load_image(const std::string& filename, std::int64_t max_pixels, PassImage& out,
                std::string& error) {
    FileParts file;
    if (!read_file_parts(filename, max_pixels, file, error)) return false;
    if (error = oversized_image(file.window, filename, max_pixels,
                                sizeof(float) * file.channel_names.size());
        !error.empty())
        return false;
    std::vector<int> all(file.channel_names.size());
    for (size_t c = 0; c < all.size(); ++c) all[c] = int(c);
    if (!read_float_channels(filename, file, all, file.channel_names, out, error, {})) {
        error = filename + ": cannot read: " + error;
        return false;
    }
    return true;
}

}  // namespace sspc::exr
