// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/oiio/post_correct.hpp"

#include <OpenImageIO/imagebuf.h>

#include <algorithm>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "sspc/exr/channel_selection.hpp"
#include "sspc/exr/pass_correction.hpp"
#include "sspc/oiio/image_buffers.hpp"

namespace sspc::oiio {

namespace {

// One input buffer, named as sspc::correct() names it ("albedo_b").
struct NamedBuffer {
    std::string name;
    const OIIO::ImageBuf* buf;
    Half half;
    BufferKind kind;
};

// The buffers of both halves, kind by kind (A before B).
std::vector<NamedBuffer> named_buffers(const PassBuffers& a, const PassBuffers& b) {
    std::vector<NamedBuffer> buffers;
    for (BufferKind k : kAllBufferKinds)
        for (Half h : kBothHalves)
            buffers.push_back({buffer_name(h, k), (h == Half::A ? a : b)[k], h, k});
    return buffers;
}

// The channels of `spec` a buffer of `kind` is read with: those its role selects, once each
// (and the alpha channel beside noisy_a's colours); all of them when the role finds none, so
// that exr::correct_passes() names what the buffer has.
std::vector<int> channels_to_read(const OIIO::ImageSpec& spec, Half half, BufferKind kind) {
    std::vector<int> channels = exr::select_channels(spec.channelnames, exr::channel_role(kind));
    if (channels.empty()) {
        for (int c = 0; c < spec.nchannels; ++c) channels.push_back(c);
        return channels;
    }
    channels.erase(std::unique(channels.begin(), channels.end()), channels.end());
    if (half == Half::A && kind == BufferKind::Noisy)
        if (int alpha = exr::select_alpha_channel(spec.channelnames, channels[0]); alpha >= 0)
            channels.push_back(alpha);
    return channels;
}

// Every input as a PassImage, in `buffers`' order; "" or the problem.
std::string read_inputs(const std::vector<NamedBuffer>& buffers,
                        std::vector<exr::PassImage>& images) {
    images.resize(buffers.size());
    for (size_t i = 0; i < buffers.size(); ++i) {
        const NamedBuffer& n = buffers[i];
        if (!n.buf) continue;
        n.buf->spec();  // a lazily read buffer reads its header here
        if (n.buf->has_error()) return "cannot read " + n.name + ": " + n.buf->geterror(false);
        if (!n.buf->initialized()) return n.name + " is not initialised";
        if (n.buf->deep()) return n.name + " is a deep image";
        std::string error;
        if (!to_pass_image(*n.buf, channels_to_read(n.buf->spec(), n.half, n.kind), images[i],
                           error))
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

// Interleaved float pixels of `region` from the corrected image; outside it they stay 0.
std::vector<float> region_pixels(const OIIO::ROI& region, const exr::PassImage& corrected) {
    const int nc = region.chend;
    const exr::DataWindow& w = corrected.window;
    std::vector<float> pixels(size_t(region.width()) * size_t(region.height()) * size_t(nc), 0.0f);
    const int y0 = std::max(region.ybegin, w.y), y1 = std::min(region.yend, w.y + w.height);
    const int x0 = std::max(region.xbegin, w.x), x1 = std::min(region.xend, w.x + w.width);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            const size_t src = size_t(y - w.y) * size_t(w.width) + size_t(x - w.x);
            float* out = &pixels[(size_t(y - region.ybegin) * size_t(region.width()) +
                                  size_t(x - region.xbegin)) *
                                 size_t(nc)];
            for (int c = 0; c < nc; ++c) out[c] = corrected.plane(c)[src];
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
    // All inputs are read before dst is touched: dst may be one of them.
    std::vector<exr::PassImage> images;
    if (std::string problem = read_inputs(buffers, images); !problem.empty()) return fail(problem);
    exr::PassImages half_a, half_b;
    for (size_t i = 0; i < buffers.size(); ++i)
        if (buffers[i].buf)
            (buffers[i].half == Half::A ? half_a : half_b)[buffers[i].kind] = &images[i];
    // The output region, checked before the (long) correction runs.
    OIIO::ROI region;
    if (const OIIO::ImageBuf* noisy_a = a[BufferKind::Noisy]) {
        const std::vector<std::string>& names = half_a[BufferKind::Noisy]->channel_names;
        const std::vector<int> colour = exr::select_channels(names, exr::ChannelRole::Colour);
        const bool alpha = !colour.empty() && exr::select_alpha_channel(names, colour[0]) >= 0;
        if (std::string problem = output_region(dst, roi, noisy_a->spec(), alpha ? 4 : 3, region);
            !problem.empty())
            return fail(problem);
    }
    sspc::Options opt = options;
    if (nthreads > 0) opt.threads = nthreads;
    exr::PassImage corrected;
    std::string error;
    if (!exr::correct_passes(half_a, half_b, opt, report, progress, corrected, error))
        return fail(error);
    const OIIO::ImageSpec& ref = a[BufferKind::Noisy]->spec();
    const int out_channels = int(corrected.channel_names.size());
    if (!dst.initialized())
        dst.reset(output_spec(region, ref, out_channels), OIIO::InitializePixels::Yes);
    if (region.width() <= 0 || region.height() <= 0) return true;
    const std::vector<float> pixels = region_pixels(region, corrected);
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
