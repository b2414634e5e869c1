#include "native_image.hpp"

#include <algorithm>
#include <cstring>
#include <memory>

namespace sspc::cli {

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

int NativeImage::copy_channel(int from, const std::string& name) {
    const OIIO::TypeDesc format = channel_format(from);
    std::vector<std::byte> plane = planes[size_t(from)];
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

bool read_native_image(const std::string& filename, NativeImage& out, std::string& error) {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(filename);
    if (!in) {
        error = filename + ": cannot read: " + OIIO::geterror();
        return false;
    }
    NativeImage image;
    image.spec = in->spec();
    OIIO::ImageSpec& spec = image.spec;
    if (spec.deep) {
        error = filename + ": deep images are not supported";
        return false;
    }
    if (in->seek_subimage(1, 0)) {
        error = filename + ": multi-part files are not supported (Blender writes one part)";
        return false;
    }
    in->seek_subimage(0, 0);
    if (spec.channelformats.empty())
        spec.channelformats.assign(size_t(spec.nchannels), spec.format);

    const size_t pixels = image.pixel_count();
    std::vector<size_t> offset(size_t(spec.nchannels) + 1, 0);
    for (int c = 0; c < spec.nchannels; ++c)
        offset[size_t(c) + 1] = offset[size_t(c)] + spec.channelformats[size_t(c)].size();
    const size_t pixel_bytes = offset.back();
    std::vector<std::byte> packed(pixels * pixel_bytes);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeUnknown, packed.data())) {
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
    out = std::move(image);
    return true;
}

bool write_native_image(const std::string& filename, const std::string& format_name,
                        const NativeImage& image, std::string& error) {
    const OIIO::ImageSpec& spec = image.spec;
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(format_name);
    if (!out) {
        error = filename + ": no " + format_name + " writer: " + OIIO::geterror();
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
    if (!out->open(filename, spec)) {
        error = filename + ": cannot write: " + out->geterror();
        return false;
    }
    if (!out->write_image(OIIO::TypeUnknown, packed.data())) {
        error = filename + ": cannot write pixels: " + out->geterror();
        out->close();
        return false;
    }
    if (!out->close()) {
        error = filename + ": cannot finish writing: " + out->geterror();
        return false;
    }
    return true;
}

}  // namespace sspc::cli
