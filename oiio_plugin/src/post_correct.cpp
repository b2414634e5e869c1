// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/oiio/post_correct.hpp"

#include <OpenImageIO/imagebuf.h>

#include <algorithm>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "sspc/oiio/channel_selection.hpp"
#include "sspc/oiio/float_planes.hpp"

namespace sspc::oiio {

namespace {

// One input buffer, named as sspc::correct() names it ("albedo_b").
struct NamedBuffer {
    std::string name;
    const OIIO::ImageBuf* buf;
    Half half;
    BufferKind kind;
};

std::string window_text(const OIIO::ImageSpec& s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height) + (s.x < 0 ? "" : "+") +
           std::to_string(s.x) + (s.y < 0 ? "" : "+") + std::to_string(s.y);
}

bool same_window(const OIIO::ImageSpec& a, const OIIO::ImageSpec& b) {
    return a.x == b.x && a.y == b.y && a.width == b.width && a.height == b.height && a.z == b.z &&
           a.depth == b.depth;
}

// The buffers of both halves, kind by kind (A before B): the order errors are checked in.
std::vector<NamedBuffer> named_buffers(const PassBuffers& a, const PassBuffers& b) {
    std::vector<NamedBuffer> buffers;
    for (BufferKind k : kAllBufferKinds)
        for (Half h : kBothHalves)
            buffers.push_back({buffer_name(h, k), (h == Half::A ? a : b)[k], h, k});
    return buffers;
}

// Checks presence, pairing, readability and data windows; returns an error message or "".
std::string check_buffers(const std::vector<NamedBuffer>& buffers) {
    for (const NamedBuffer& n : buffers)
        if (buffer_kind_required(n.kind) && !n.buf) return n.name + " is missing";
    for (size_t i = 0; i + 1 < buffers.size(); i += 2) {
        const NamedBuffer &first = buffers[i], &second = buffers[i + 1];
        if (bool(first.buf) != bool(second.buf)) {
            const NamedBuffer& given = first.buf ? first : second;
            const NamedBuffer& missing = first.buf ? second : first;
            return given.name + " is given but " + missing.name +
                   " is not: give both halves or neither";
        }
    }
    for (const NamedBuffer& n : buffers) {
        if (!n.buf) continue;
        n.buf->spec();  // a lazily read buffer reads its header here
        if (n.buf->has_error()) return "cannot read " + n.name + ": " + n.buf->geterror(false);
        if (!n.buf->initialized()) return n.name + " is not initialised";
        if (n.buf->deep()) return n.name + " is a deep image";
    }
    const OIIO::ImageSpec& ref = buffers[0].buf->spec();
    for (const NamedBuffer& n : buffers)
        if (n.buf && !same_window(n.buf->spec(), ref))
            return n.name + " is " + window_text(n.buf->spec()) + " but noisy_a is " +
                   window_text(ref);
    return {};
}

// Every input as float planes, in `buffers`' order; "" or the problem.
std::string read_inputs(const std::vector<NamedBuffer>& buffers, std::vector<FloatPlanes>& planes) {
    planes.resize(buffers.size());
    for (size_t i = 0; i < buffers.size(); ++i) {
        const NamedBuffer& n = buffers[i];
        if (!n.buf) continue;
        const ChannelRole role = channel_role(n.kind);
        const std::vector<int> channels = select_channels(n.buf->spec(), role);
        if (channels.empty())
            return n.name + " has channels (" + channel_list(n.buf->spec()) + ") but needs " +
                   std::string(needed_channels(role));
        std::string error;
        if (!read_float_planes(*n.buf, channels, planes[i], error))
            return "cannot read " + n.name + ": " + error;
    }
    return {};
}

// The region and channels written: `roi` (default: the image) clipped to an initialised
// `dst`; "" or the problem.
std::string output_region(const OIIO::ImageBuf& dst, OIIO::ROI roi, const OIIO::ImageSpec& ref,
                          int out_channels, OIIO::ROI& out) {
    const OIIO::ROI image(ref.x, ref.x + ref.width, ref.y, ref.y + ref.height, ref.z, ref.z + 1, 0,
                          out_channels);
    out = roi.defined() ? roi : image;
    out.zbegin = ref.z;
    out.zend = ref.z + 1;
    out.chbegin = 0;
    out.chend = out_channels;
    if (!dst.initialized()) return out.width() > 0 && out.height() > 0 ? "" : "the ROI is empty";
    if (dst.nchannels() < 3)
        return "dst has " + std::to_string(dst.nchannels()) + " channel(s) but needs at least 3";
    out = OIIO::roi_intersection(out, dst.roi());
    out.chbegin = 0;
    out.chend = std::min(out_channels, dst.nchannels());
    return {};
}

// A float buffer covering `region` with the reference's display window and metadata.
OIIO::ImageSpec output_spec(const OIIO::ROI& region, const OIIO::ImageSpec& ref, int channels) {
    OIIO::ImageSpec spec(region.width(), region.height(), channels, OIIO::TypeFloat);
    spec.x = region.xbegin;
    spec.y = region.ybegin;
    spec.z = ref.z;
    spec.full_x = ref.full_x;
    spec.full_y = ref.full_y;
    spec.full_z = ref.full_z;
    spec.full_width = ref.full_width;
    spec.full_height = ref.full_height;
    spec.full_depth = ref.full_depth;
    spec.extra_attribs = ref.extra_attribs;
    spec.channelnames = {"R", "G", "B"};
    if (channels == 4) spec.channelnames.push_back("A");
    spec.alpha_channel = channels == 4 ? 3 : -1;
    return spec;
}

// Interleaved float pixels of `region` from the corrected planes (and alpha); outside the
// image they stay 0.
std::vector<float> region_pixels(const OIIO::ROI& region, const OIIO::ImageSpec& ref,
                                 const FloatPlanes& corrected, const FloatPlanes& alpha) {
    const int nc = region.chend;
    std::vector<float> pixels(size_t(region.width()) * size_t(region.height()) * size_t(nc), 0.0f);
    const size_t plane = size_t(ref.width) * size_t(ref.height);
    const int y0 = std::max(region.ybegin, ref.y), y1 = std::min(region.yend, ref.y + ref.height);
    const int x0 = std::max(region.xbegin, ref.x), x1 = std::min(region.xend, ref.x + ref.width);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            const size_t src = size_t(y - ref.y) * size_t(ref.width) + size_t(x - ref.x);
            float* out = &pixels[(size_t(y - region.ybegin) * size_t(region.width()) +
                                  size_t(x - region.xbegin)) *
                                 size_t(nc)];
            for (int c = 0; c < std::min(nc, 3); ++c)
                out[c] = corrected.data[size_t(c) * plane + src];
            if (nc == 4) out[3] = alpha.data[src];
        }
    return pixels;
}

}  // namespace

bool post_correct(OIIO::ImageBuf& dst, const PassBuffers& a, const PassBuffers& b,
                  const sspc::Options& options, sspc::Report* report,
                  const sspc::ProgressFn& progress, OIIO::ROI roi, int nthreads) {
    auto fail = [&](const std::string& problem) {
        dst.errorfmt("post_correct: {}", problem);
        return false;
    };
    const std::vector<NamedBuffer> buffers = named_buffers(a, b);
    if (std::string problem = check_buffers(buffers); !problem.empty()) return fail(problem);
    // All inputs are read before dst is touched: dst may be one of them.
    std::vector<FloatPlanes> planes;
    if (std::string problem = read_inputs(buffers, planes); !problem.empty()) return fail(problem);
    const OIIO::ImageBuf& noisy_a = *a[BufferKind::Noisy];
    const OIIO::ImageSpec& ref = noisy_a.spec();
    const int alpha_channel =
        select_alpha_channel(ref, select_channels(ref, ChannelRole::Colour)[0]);
    FloatPlanes alpha;
    std::string error;
    if (alpha_channel >= 0 && !read_float_planes(noisy_a, {alpha_channel}, alpha, error))
        return fail("cannot read noisy_a's alpha: " + error);
    const int out_channels = alpha_channel >= 0 ? 4 : 3;
    // The output region, checked before the (long) correction runs.
    OIIO::ROI region;
    if (std::string problem = output_region(dst, roi, ref, out_channels, region); !problem.empty())
        return fail(problem);

    sspc::Inputs in;
    for (size_t i = 0; i < buffers.size(); ++i)
        in.view(buffers[i].half, buffers[i].kind) = planes[i].view();
    sspc::Options opt = options;
    if (nthreads > 0) opt.threads = nthreads;
    FloatPlanes corrected = FloatPlanes::zeros(ref.width, ref.height, 3);
    const sspc::Status status = sspc::correct(corrected.mutable_view(), in, opt, report, progress);
    if (!status)
        return fail(status.code == sspc::Status::Code::Cancelled ? "cancelled" : status.message);

    if (!dst.initialized())
        dst.reset(output_spec(region, ref, out_channels), OIIO::InitializePixels::Yes);
    if (region.width() <= 0 || region.height() <= 0) return true;
    const std::vector<float> pixels = region_pixels(region, ref, corrected, alpha);
    if (!dst.set_pixels(region, OIIO::TypeFloat, pixels.data()))
        return dst.has_error() ? false : fail("cannot write dst");
    return true;
}

OIIO::ImageBuf post_correct(const PassBuffers& a, const PassBuffers& b,
                            const sspc::Options& options, sspc::Report* report,
                            const sspc::ProgressFn& progress, OIIO::ROI roi, int nthreads) {
    OIIO::ImageBuf result;
    if (!post_correct(result, a, b, options, report, progress, roi, nthreads) &&
        !result.has_error())
        result.errorfmt("post_correct: failed");
    return result;
}

}  // namespace sspc::oiio
