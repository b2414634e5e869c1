// SPDX-License-Identifier: GPL-3.0-or-later
#include "native_image.hpp"

#include <algorithm>
#include <cstring>
#include <memory>
#include <new>

#include "sspc/oiio/blender_passes.hpp"
#include "sspc/oiio/exr_header_check.hpp"
#include "sspc/oiio/exr_parts.hpp"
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

int NativeImage::part_for(const std::string& name) {
    if (parts.size() <= 1) {
        if (parts.empty()) parts.push_back(spec);
        return 0;
    }
    const std::string pass = oiio::split_channel_name(name).full_pass();
    for (int c = 0; c < spec.nchannels - 1; ++c)
        if (oiio::split_channel_name(spec.channelnames[size_t(c)]).full_pass() == pass)
            return part_of[size_t(c)];
    OIIO::ImageSpec part = parts[0];
    part.extra_attribs.clear();
    part.attribute("oiio:subimagename", pass);
    parts.push_back(std::move(part));
    return int(parts.size()) - 1;
}

int NativeImage::put_channel(const std::string& name, OIIO::TypeDesc format,
                             std::vector<std::byte> plane) {
    int c = find_channel(name);
    if (c < 0) {
        c = spec.nchannels++;
        spec.channelnames.push_back(name);
        spec.channelformats.push_back(format);
        planes.emplace_back();
        part_of.push_back(part_for(name));
    }
    spec.channelformats[size_t(c)] = format;
    planes[size_t(c)] = std::move(plane);
    return c;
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
    oiio::FileParts file;
    if (!oiio::read_file_parts(*in, filename, file, error)) return false;
    NativeImage image;
    image.spec = file.spec;
    image.parts = file.parts;
    image.part_of = file.part_of;
    OIIO::ImageSpec& spec = image.spec;
    if (spec.channelformats.empty())
        spec.channelformats.assign(size_t(spec.nchannels), spec.format);
    // One part's packed pixels and every plane are held at once: at most twice the file's
    // pixel size.
    if (std::string m =
            oiio::oversized_image(spec, filename, max_pixels, 2 * spec.pixel_bytes(true));
        !m.empty()) {
        error = m;
        return false;
    }
    const size_t pixels = image.pixel_count();
    // Below the limits a buffer can still be more than the memory left: an error, not an abort.
    try {
        image.planes.resize(size_t(spec.nchannels));
        int first = 0;  // the merged index of the part's first channel
        for (size_t p = 0; p < file.parts.size(); ++p) {
            const OIIO::ImageSpec& part = file.parts[p];
            std::vector<size_t> offset(size_t(part.nchannels) + 1, 0);
            for (int c = 0; c < part.nchannels; ++c)
                offset[size_t(c) + 1] = offset[size_t(c)] + part.channelformats[size_t(c)].size();
            const size_t pixel_bytes = offset.back();
            std::vector<std::byte> packed(pixels * pixel_bytes);
            oiio::StopAsker asker{keep_going};
            const bool read = in->read_image(int(p), 0, 0, part.nchannels, OIIO::TypeUnknown,
                                             packed.data(), OIIO::AutoStride, OIIO::AutoStride,
                                             OIIO::AutoStride, asker.callback(), &asker);
            if (asker.stopped) {
                error = filename + ": cancelled";
                return false;
            }
            if (!read) {
                const std::string why = in->geterror();
                error = filename + ": cannot read pixels: " + (why.empty() ? "read failed" : why);
                return false;
            }
            for (int c = 0; c < part.nchannels; ++c) {
                const size_t size = part.channelformats[size_t(c)].size();
                std::vector<std::byte>& plane = image.planes[size_t(first + c)];
                plane.resize(pixels * size);
                for (size_t i = 0; i < pixels; ++i)
                    std::memcpy(&plane[i * size], &packed[i * pixel_bytes + offset[size_t(c)]],
                                size);
            }
            first += part.nchannels;
        }
    } catch (const std::bad_alloc&) {
        error = filename + ": cannot read pixels: out of memory for " + std::to_string(spec.width) +
                "x" + std::to_string(spec.height) + " pixels";
        return false;
    }
    out = std::move(image);
    return true;
}

namespace {

// The header of part `p` of `image` holding `channels` (indices into image.spec): part 0 keeps
// the attributes of image.spec (where the caller adds its own), the others their own headers.
OIIO::ImageSpec part_spec(const NativeImage& image, int p, const std::vector<int>& channels) {
    const OIIO::ImageSpec& source =
        p == 0 || image.parts.empty() ? image.spec : image.parts[size_t(p)];
    auto named = [&](int c) {
        return c >= 0 && c < source.nchannels ? source.channelnames[size_t(c)] : std::string();
    };
    const std::string alpha = named(source.alpha_channel), depth = named(source.z_channel);
    OIIO::ImageSpec spec = source;
    spec.nchannels = int(channels.size());
    spec.channelnames.clear();
    spec.channelformats.clear();
    spec.alpha_channel = spec.z_channel = -1;
    for (int c : channels) {
        const std::string& name = image.spec.channelnames[size_t(c)];
        if (!alpha.empty() && name == alpha) spec.alpha_channel = int(spec.channelnames.size());
        if (!depth.empty() && name == depth) spec.z_channel = int(spec.channelnames.size());
        spec.channelnames.push_back(name);
        spec.channelformats.push_back(image.channel_format(c));
    }
    return spec;
}

// The samples of `channels` of `image`, interleaved pixel by pixel.
std::vector<std::byte> pack(const NativeImage& image, const std::vector<int>& channels) {
    const size_t pixels = image.pixel_count();
    std::vector<size_t> offset(channels.size() + 1, 0);
    for (size_t i = 0; i < channels.size(); ++i)
        offset[i + 1] = offset[i] + image.channel_format(channels[i]).size();
    const size_t pixel_bytes = offset.back();
    std::vector<std::byte> packed(pixels * pixel_bytes);
    for (size_t i = 0; i < channels.size(); ++i) {
        const size_t size = image.channel_format(channels[i]).size();
        const std::vector<std::byte>& plane = image.planes[size_t(channels[i])];
        for (size_t q = 0; q < pixels; ++q)
            std::memcpy(&packed[q * pixel_bytes + offset[i]], &plane[q * size], size);
    }
    return packed;
}

}  // namespace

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
    // The proxy's own record of a failed write says why (e.g. "No space left on device")
    // better than the writer's message; OpenEXR writes its last chunk and the offset table in
    // close() and drops errors there, so a failure may be known only to the proxy.
    auto failed = [&](const std::string& what, const std::string& writer_error) {
        const std::string why = file.error();
        error = filename + ": " + what + ": " + (!why.empty() ? why : writer_error);
        return false;
    };
    const int parts = std::max(int(image.parts.size()), 1);
    std::vector<OIIO::ImageSpec> specs;
    std::vector<std::vector<int>> channels(static_cast<size_t>(parts));
    for (int c = 0; c < spec.nchannels; ++c)
        channels[size_t(parts > 1 ? image.part_of[size_t(c)] : 0)].push_back(c);
    for (int p = 0; p < parts; ++p) specs.push_back(part_spec(image, p, channels[size_t(p)]));
    const bool opened =
        parts > 1 ? out->open(filename, parts, specs.data()) : out->open(filename, specs[0]);
    if (!opened) return failed("cannot write", out->geterror());
    for (int p = 0; p < parts; ++p) {
        if (p > 0 && !out->open(filename, specs[size_t(p)], OIIO::ImageOutput::AppendSubimage))
            return failed("cannot write", out->geterror());
        const std::vector<std::byte> packed = pack(image, channels[size_t(p)]);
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
    }
    if (!out->close()) return failed("cannot finish writing", out->geterror());
    if (!file.error().empty()) return failed("cannot write", "");
    return true;
}

}  // namespace sspc::file_route
