// SPDX-License-Identifier: GPL-3.0-or-later
#include "native_image.hpp"

#include <Imath/half.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/exr/image_size_limit.hpp"

namespace sspc::file_route {

namespace {

// Rows read or written between two questions to keep_going.
constexpr int kRowsPerBlock = 64;

// OpenEXR's output stream over a CheckedOutputProxy: a failed write throws, as OpenEXR
// expects, with the proxy's reason.
class ProxyStream final : public Imf::OStream {
  public:
    explicit ProxyStream(CheckedOutputProxy& file) : OStream(file.name().c_str()), file_(file) {}
    void write(const char c[], int n) override {
        if (file_.write(c, size_t(n)) != size_t(n)) throw std::runtime_error(file_.error());
    }
    std::uint64_t tellp() override { return std::uint64_t(file_.tell()); }
    void seekp(std::uint64_t pos) override { file_.seek(std::int64_t(pos)); }

  private:
    CheckedOutputProxy& file_;
};

// A slice over `plane` (samples of `type`, rows of the window's width) for a frame buffer.
Imf::Slice plane_slice(Imf::PixelType type, const std::byte* plane, const Imath::Box2i& box,
                       int width) {
    const size_t size = exr::sample_size(type);
    // Make() offsets the base pointer by the data window's origin.
    return Imf::Slice::Make(type, plane, box, size, size * size_t(width));
}

}  // namespace

int NativeImage::find_channel(std::string_view name) const {
    for (size_t c = 0; c < file.channel_names.size(); ++c)
        if (file.channel_names[c] == name) return int(c);
    return -1;
}

int NativeImage::set_channel(const std::string& name, Imf::PixelType type, const float* values) {
    const size_t n = pixel_count();
    std::vector<std::byte> plane(n * exr::sample_size(type));
    if (type == Imf::HALF) {
        for (size_t i = 0; i < n; ++i) {
            const std::uint16_t bits = Imath::half(values[i]).bits();
            std::memcpy(&plane[2 * i], &bits, 2);
        }
    } else if (type == Imf::UINT) {
        for (size_t i = 0; i < n; ++i) {
            // OpenEXR's own float-to-uint rule: clamped to [0, 2^32 - 1], NaN to 0.
            const float v = values[i];
            const std::uint32_t u = !(v > 0.0f)          ? 0u
                                    : v >= 4294967295.0f ? 4294967295u
                                                         : std::uint32_t(v);
            std::memcpy(&plane[4 * i], &u, 4);
        }
    } else {
        std::memcpy(plane.data(), values, n * sizeof(float));
    }
    return put_channel(name, type, std::move(plane));
}

int NativeImage::copy_channel(int from, const std::string& name) {
    return put_channel(name, channel_type(from), planes[size_t(from)]);
}

int NativeImage::part_for(const std::string& name) {
    if (file.parts.size() <= 1) return 0;
    const std::string pass = exr::split_channel_name(name).full_pass();
    for (size_t c = 0; c < file.channel_names.size(); ++c)
        if (exr::split_channel_name(file.channel_names[c]).full_pass() == pass)
            return file.part_of[c];
    // A new part: part 0's windows and layout, none of its attributes.
    const Imf::Header& first = file.parts[0];
    Imf::Header part(first.displayWindow(), first.dataWindow(), first.pixelAspectRatio(),
                     first.screenWindowCenter(), first.screenWindowWidth(), first.lineOrder(),
                     first.compression());
    part.setName(pass);
    part.setType(Imf::SCANLINEIMAGE);
    file.parts.push_back(std::move(part));
    return int(file.parts.size()) - 1;
}

int NativeImage::put_channel(const std::string& name, Imf::PixelType type,
                             std::vector<std::byte> plane) {
    int c = find_channel(name);
    if (c < 0) {
        c = int(file.channel_names.size());
        const int part = part_for(name);
        file.channel_names.push_back(name);
        file.channels.emplace_back(type);
        file.part_of.push_back(part);
        planes.emplace_back();
    }
    file.channels[size_t(c)].type = type;
    planes[size_t(c)] = std::move(plane);
    return c;
}

bool read_native_image(const std::string& filename, std::int64_t max_pixels, NativeImage& out,
                       std::string& error, const std::function<bool()>& keep_going) {
    NativeImage image;
    if (!exr::read_file_parts(filename, max_pixels, image.file, error)) return false;
    const exr::FileParts& file = image.file;
    size_t pixel_bytes = 0;
    for (const Imf::Channel& c : file.channels) pixel_bytes += exr::sample_size(c.type);
    if (error = exr::oversized_image(file.window, filename, max_pixels, pixel_bytes);
        !error.empty())
        return false;
    const size_t pixels = image.pixel_count();
    // Below the limits a buffer can still be more than the memory left: an error, not an abort.
    try {
        image.planes.resize(file.channels.size());
        for (size_t c = 0; c < file.channels.size(); ++c)
            image.planes[c].resize(pixels * exr::sample_size(file.channels[c].type));
        Imf::MultiPartInputFile in(filename.c_str());
        for (size_t p = 0; p < file.parts.size(); ++p) {
            const Imath::Box2i box = file.parts[p].dataWindow();
            Imf::FrameBuffer frame;
            for (size_t c = 0; c < file.channels.size(); ++c)
                if (file.part_of[c] == int(p))
                    frame.insert(file.channel_names[c],
                                 plane_slice(file.channels[c].type, image.planes[c].data(), box,
                                             file.window.width));
            Imf::InputPart part(in, int(p));
            part.setFrameBuffer(frame);
            for (int y = box.min.y; y <= box.max.y; y += kRowsPerBlock) {
                if (keep_going && !keep_going()) {
                    error = filename + ": cancelled";
                    return false;
                }
                part.readPixels(y, std::min(y + kRowsPerBlock - 1, box.max.y));
            }
        }
    } catch (const std::bad_alloc&) {
        error = filename + ": cannot read pixels: out of memory for " +
                std::to_string(file.window.width) + "x" + std::to_string(file.window.height) +
                " pixels";
        return false;
    } catch (const std::exception& e) {
        error = filename + ": cannot read pixels: " + e.what();
        return false;
    }
    out = std::move(image);
    return true;
}

namespace {

// The header part `p` of `image` is written with: its own, with its channels from image.file,
// as scanlines, without a chunk count (OpenEXR computes it).
Imf::Header output_header(const NativeImage& image, size_t p) {
    Imf::Header header = image.file.parts[p];
    header.erase("tiles");
    header.erase("chunkCount");
    if (header.hasType()) header.setType(Imf::SCANLINEIMAGE);
    if (header.lineOrder() == Imf::RANDOM_Y) header.lineOrder() = Imf::INCREASING_Y;  // tiles only
    Imf::ChannelList channels;
    for (size_t c = 0; c < image.file.channels.size(); ++c)
        if (image.file.part_of[c] == int(p))
            channels.insert(image.file.channel_names[c], image.file.channels[c]);
    header.channels() = channels;
    return header;
}

}  // namespace

bool write_native_image(CheckedOutputProxy& file, const NativeImage& image, std::string& error,
                        const std::function<bool()>& keep_going) {
    if (keep_going && !keep_going()) {
        error = "cancelled";
        return false;
    }
    // The proxy's own record of a failed write says why (e.g. "No space left on device").
    auto failed = [&](const std::string& what, const std::string& writer_error) {
        const std::string why = file.error();
        error = file.name() + ": " + what + ": " + (!why.empty() ? why : writer_error);
        return false;
    };
    try {
        std::vector<Imf::Header> headers;
        for (size_t p = 0; p < image.file.parts.size(); ++p)
            headers.push_back(output_header(image, p));
        ProxyStream stream(file);
        Imf::MultiPartOutputFile out(stream, headers.data(), int(headers.size()));
        for (size_t p = 0; p < headers.size(); ++p) {
            const Imath::Box2i box = headers[p].dataWindow();
            Imf::FrameBuffer frame;
            for (size_t c = 0; c < image.file.channels.size(); ++c)
                if (image.file.part_of[c] == int(p))
                    frame.insert(image.file.channel_names[c],
                                 plane_slice(image.file.channels[c].type, image.planes[c].data(),
                                             box, image.file.window.width));
            Imf::OutputPart part(out, int(p));
            part.setFrameBuffer(frame);
            for (int y = box.min.y; y <= box.max.y; y += kRowsPerBlock) {
                if (keep_going && !keep_going()) {
                    error = "cancelled";
                    return false;
                }
                part.writePixels(std::min(kRowsPerBlock, box.max.y - y + 1));
            }
        }
    } catch (const std::exception& e) {
        return failed("cannot write", e.what());
    }
    if (!file.error().empty()) return failed("cannot write", "");
    return true;
}

}  // namespace sspc::file_route
