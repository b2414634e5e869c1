// SPDX-License-Identifier: GPL-3.0-or-later
#include "native_image.hpp"

#include <algorithm>
#include <cstring>
#include <memory>
#include <new>

#include "sspc/oiio/exr_header_check.hpp"
#include "sspc/oiio/image_size_limit.hpp"
#include "sspc/oiio/stop_asker.hpp"

namespace sspc::file_route {

size_t NativeImage::pixel_count() const {
    return size_t(spec.width) * size_t(spec.height) * size_t(std::max(spec.depth, 1));
}

int NativeImage::find_channel(std::string_view name) const {
    for (int c = 0; c < spec.nchannels; ++c)
        if (spec.channelnames[size_t(c)] == name) return c;
    return -1;
}

OIIO::TypeDesc NativeImage::channel_format(int c) const {
    return spec.channelformats.empty() ? spec.format : spec.channelformats[size_t(c)];
}

int NativeImage::set_channel(const std::string& name, OIIO::TypeDesc format, const float* values) {
    std::vector<std::byte> plane(pixel_count() * format.size());
    OIIO::convert_pixel_values(OIIO::TypeFloat, values, format, plane.data(), int(pixel_count()));
    return put_channel(name, format, std::move(plane));
}

int NativeImage::copy_channel(int from, const std::string& name) {
    return put_channel(name, channel_format(from), planes[size_t(from)]);
}

int NativeImage::put_channel(const std::string& name, OIIO::TypeDesc format,
                             std::vector<std::byte> plane) {
    int c = find_channel(name);
    if (c < 0) {
        c = spec.nchannels++;
        spec.channelnames.push_back(name);
        spec.channelformats.push_back(format);
        planes.emplace_back();
    }
    spec.channelformats[size_t(c)] = format;
    planes[size_t(c)] = std::move(plane);
    return c;
}

std::string unsupported_layout(OIIO::ImageInput& in, const std::string& filename) {
    if (in.spec().deep) return filename + ": deep images are not supported";
    if (in.seek_subimage(1, 0))
        return filename + ": multi-part files are not supported (Blender writes one part)";
    return {};
}

bool read_native_image(const std::string& filename, std::int64_t max_pixels, NativeImage& out,
                       std::string& error, const std::function<bool()>& keep_going) {
    error = oiio::exr_header_problem(filename, max_pixels);
    if (!error.empty()) return false;
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(filename);
    if (!in) {
        error = filename + ": cannot read: " + OIIO::geterror();
        return false;
    }
    NativeImage image;
    image.spec = in->spec();
    OIIO::ImageSpec& spec = image.spec;
    if (error = unsupported_layout(*in, filename); !error.empty()) return false;
    in->seek_subimage(0, 0);
    if (spec.channelformats.empty())
        spec.channelformats.assign(size_t(spec.nchannels), spec.format);

    std::vector<size_t> offset(size_t(spec.nchannels) + 1, 0);
    for (int c = 0; c < spec.nchannels; ++c)
        offset[size_t(c) + 1] = offset[size_t(c)] + spec.channelformats[size_t(c)].size();
    const size_t pixel_bytes = offset.back();
    // The packed pixels and the planes are held at once: twice the file's pixel size.
    if (std::string m = oiio::oversized_image(spec, filename, max_pixels, 2 * pixel_bytes);
        !m.empty()) {
        error = m;
        return false;
    }
    const size_t pixels = image.pixel_count();
    // Below the limits a buffer can still be more than the memory left: an error, not an abort.
    try {
        std::vector<std::byte> packed(pixels * pixel_bytes);
        oiio::StopAsker asker{keep_going};
        const bool read = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeUnknown, packed.data(),
                                         OIIO::AutoStride, OIIO::AutoStride, OIIO::AutoStride,
                                         asker.callback(), &asker);
        if (asker.stopped) {
            error = filename + ": cancelled";
            return false;
        }
        if (!read) {
            const std::string why = in->geterror();
            error = filename + ": cannot read pixels: " + (why.empty() ? "read failed" : why);
            return false;
        }
        image.planes.resize(size_t(spec.nchannels));
        for (int c = 0; c < spec.nchannels; ++c) {
            const size_t size = spec.channelformats[size_t(c)].size();
            std::vector<std::byte>& plane = image.planes[size_t(c)];
            plane.resize(pixels * size);
            for (size_t p = 0; p < pixels; ++p)
                std::memcpy(&plane[p * size], &packed[p * pixel_bytes + offset[size_t(c)]], size);
        }
    } catch (const std::bad_alloc&) {
        error = filename + ": cannot read pixels: out of memory for " + std::to_string(spec.width) +
                "x" + std::to_string(spec.height) + " pixels";
        return false;
    }
    out = std::move(image);
    return true;
}

bool write_native_image(OIIO::Filesystem::IOProxy& file, const std::string& filename,
                        const std::string& format_name, const NativeImage& image,
                        std::string& error, const std::function<bool()>& keep_going) {
    const OIIO::ImageSpec& spec = image.spec;
    if (keep_going && !keep_going()) {
        error = "cancelled";
        return false;
    }
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(format_name);
    if (!out) {
        error = filename + ": no " + format_name + " writer: " + OIIO::geterror();
        return false;
    }
    if (!out->supports("ioproxy") || !out->set_ioproxy(&file)) {
        error = filename + ": the " + format_name + " writer cannot write through a proxy";
        return false;
    }
    const size_t pixels = image.pixel_count();
    std::vector<size_t> offset(size_t(spec.nchannels) + 1, 0);
    for (int c = 0; c < spec.nchannels; ++c)
        offset[size_t(c) + 1] = offset[size_t(c)] + image.channel_format(c).size();
    const size_t pixel_bytes = offset.back();
    std::vector<std::byte> packed(pixels * pixel_bytes);
    for (int c = 0; c < spec.nchannels; ++c) {
        const size_t size = image.channel_format(c).size();
        const std::vector<std::byte>& plane = image.planes[size_t(c)];
        for (size_t p = 0; p < pixels; ++p)
            std::memcpy(&packed[p * pixel_bytes + offset[size_t(c)]], &plane[p * size], size);
    }
    // The proxy's own record of a failed write says why (e.g. "No space left on device")
    // better than the writer's message; OpenEXR writes its last chunk and the offset table in
    // close() and drops errors there, so a failure may be known only to the proxy.
    auto failed = [&](const std::string& what, const std::string& writer_error) {
        const std::string why = file.error();
        error = filename + ": " + what + ": " + (!why.empty() ? why : writer_error);
        return false;
    };
    if (!out->open(filename, spec)) return failed("cannot write", out->geterror());
    oiio::StopAsker asker{keep_going};
    const bool written =
        out->write_image(OIIO::TypeUnknown, packed.data(), OIIO::AutoStride, OIIO::AutoStride,
                         OIIO::AutoStride, asker.callback(), &asker);
    if (asker.stopped) {
        out->close();
        error = "cancelled";
        return false;
    }
    if (!written) {
        const std::string writer_error = out->geterror();
        out->close();
        return failed("cannot write pixels", writer_error);
    }
    if (!out->close()) return failed("cannot finish writing", out->geterror());
    if (!file.error().empty()) return failed("cannot write", "");
    return true;
}

}  // namespace sspc::file_route
