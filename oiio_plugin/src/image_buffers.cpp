// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/oiio/image_buffers.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <new>

#include "sspc/exr/exr_header_check.hpp"

namespace sspc::oiio {

OIIO::ImageBuf to_image_buf(const exr::PassImage& image) {
    const int channels = int(image.channel_names.size());
    OIIO::ImageSpec spec(image.window.width, image.window.height, channels, OIIO::TypeFloat);
    spec.x = spec.full_x = image.window.x;
    spec.y = spec.full_y = image.window.y;
    spec.channelnames = image.channel_names;
    for (int c = 0; c < channels; ++c) {
        if (spec.channelnames[size_t(c)] == "A") spec.alpha_channel = c;
        if (spec.channelnames[size_t(c)] == "Z" && channels == 1) spec.z_channel = c;
    }
    OIIO::ImageBuf buf(spec);
    for (int c = 0; c < channels; ++c) {
        OIIO::ROI roi = buf.roi();
        roi.chbegin = c, roi.chend = c + 1;
        buf.set_pixels(roi, OIIO::TypeFloat, image.plane(c));
    }
    return buf;
}

bool to_pass_image(const OIIO::ImageBuf& buf, const std::vector<int>& channels, exr::PassImage& out,
                   std::string& error) {
    const OIIO::ImageSpec& spec = buf.spec();  // triggers a lazy header read
    if (buf.has_error()) {
        error = buf.geterror(false);
        return false;
    }
    if (!buf.initialized()) {
        error = "not initialised";
        return false;
    }
    if (buf.deep()) {
        error = "is a deep image";
        return false;
    }
    if (spec.depth > 1) {
        error = "is a volume (depth " + std::to_string(spec.depth) + ")";
        return false;
    }
    std::vector<std::string> names;
    for (int ch : channels) {
        if (ch < 0 || ch >= spec.nchannels) {
            error = "has no channel " + std::to_string(ch);
            return false;
        }
        names.push_back(spec.channelnames[size_t(ch)]);
    }
    exr::PassImage image =
        exr::PassImage::zeros({spec.x, spec.y, spec.width, spec.height}, std::move(names));
    for (size_t c = 0; c < channels.size(); ++c) {
        const OIIO::ROI roi(spec.x, spec.x + spec.width, spec.y, spec.y + spec.height, spec.z,
                            spec.z + 1, channels[c], channels[c] + 1);
        if (!buf.get_pixels(roi, OIIO::TypeFloat, image.plane(int(c)))) {
            error = buf.has_error() ? buf.geterror(false) : "cannot read its pixels";
            return false;
        }
    }
    out = std::move(image);
    return true;
}

OIIO::ImageBuf load_pass(const std::string& filename, std::string_view full_pass,
                         std::int64_t max_pixels, const std::function<bool()>& keep_going) {
    exr::PassImage pass;
    std::string error;
    if (!exr::load_pass(filename, full_pass, max_pixels, pass, error, keep_going)) {
        OIIO::ImageBuf failed;
        failed.errorfmt("{}", error);
        return failed;
    }
    try {
        return to_image_buf(pass);
    } catch (const std::bad_alloc&) {
        OIIO::ImageBuf failed;
        failed.errorfmt("{}: cannot read pass '{}': out of memory", filename, full_pass);
        return failed;
    }
}

OIIO::ImageBuf load_image(const std::string& filename, std::int64_t max_pixels) {
    auto failed = [&](const std::string& why) {
        OIIO::ImageBuf buf;
        buf.errorfmt("{}", why);
        return buf;
    };
    if (std::string m = exr::exr_header_problem(filename, max_pixels); !m.empty()) return failed(m);
    OIIO::ImageBuf buf;
    if (!buf.init_spec(filename, 0, 0)) {  // the header only, to check the size first
        const std::string why = buf.geterror();
        return failed(filename + ": cannot read: " + (why.empty() ? "read failed" : why));
    }
    if (buf.deep()) return failed(filename + ": deep images are not supported");
    const OIIO::ImageSpec& spec = buf.spec();
    if (spec.depth > 1)
        return failed(filename + ": volumes are not supported (depth " +
                      std::to_string(spec.depth) + ")");
    if (std::string m =
            exr::oversized_image({spec.x, spec.y, spec.width, spec.height}, filename, max_pixels,
                                 sizeof(float) * std::uint64_t(std::max(spec.nchannels, 0)));
        !m.empty())
        return failed(m);
    try {
        if (!buf.read(0, 0, true, OIIO::TypeFloat)) {
            const std::string why = buf.geterror();
            return failed(filename + ": cannot read: " + (why.empty() ? "read failed" : why));
        }
    } catch (const std::bad_alloc&) {
        return failed(filename + ": cannot read: out of memory for " + std::to_string(spec.width) +
                      "x" + std::to_string(spec.height) + " pixels");
    }
    return buf;
}

}  // namespace sspc::oiio
