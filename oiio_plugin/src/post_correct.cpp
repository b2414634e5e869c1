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

}  // namespace

bool post_correct(OIIO::ImageBuf& dst, const PassBuffers& a, const PassBuffers& b,
                  const sspc::Options& options, sspc::Report* report,
                  const sspc::ProgressFn& progress, OIIO::ROI roi, int nthreads) {
    const std::vector<NamedBuffer> buffers = named_buffers(a, b);
    if (std::string problem = check_buffers(buffers); !problem.empty()) {
        dst.errorfmt("post_correct: {}", problem);
        return false;
    }

    // Every input as float planes (all are read before dst is touched: dst may be an input).
    std::vector<FloatPlanes> planes(buffers.size());
    for (size_t i = 0; i < buffers.size(); ++i) {
        const NamedBuffer& n = buffers[i];
        if (!n.buf) continue;
        const ChannelRole role = channel_role(n.kind);
        const std::vector<int> channels = select_channels(n.buf->spec(), role);
        if (channels.empty()) {
            dst.errorfmt("post_correct: {} has channels ({}) but needs {}", n.name,
                         channel_list(n.buf->spec()), needed_channels(role));
            return false;
        }
        std::string error;
        if (!read_float_planes(*n.buf, channels, planes[i], error)) {
            dst.errorfmt("post_correct: cannot read {}: {}", n.name, error);
            return false;
        }
    }
    const OIIO::ImageBuf& noisy_a = *a[BufferKind::Noisy];
    const OIIO::ImageSpec& ref = noisy_a.spec();
    const std::vector<int> noisy_rgb = select_channels(ref, ChannelRole::Colour);
    const int alpha_channel = select_alpha_channel(ref, noisy_rgb[0]);
    FloatPlanes alpha;
    if (alpha_channel >= 0) {
        std::string error;
        if (!read_float_planes(noisy_a, {alpha_channel}, alpha, error)) {
            dst.errorfmt("post_correct: cannot read noisy_a's alpha: {}", error);
            return false;
        }
    }
    const int out_channels = alpha_channel >= 0 ? 4 : 3;

    // The output region, checked before the (long) correction runs.
    const OIIO::ROI image(ref.x, ref.x + ref.width, ref.y, ref.y + ref.height, ref.z, ref.z + 1, 0,
                          out_channels);
    OIIO::ROI out_roi = roi.defined() ? roi : image;
    out_roi.zbegin = ref.z;
    out_roi.zend = ref.z + 1;
    out_roi.chbegin = 0;
    out_roi.chend = out_channels;
    if (dst.initialized()) {
        if (dst.nchannels() < 3) {
            dst.errorfmt("post_correct: dst has {} channel(s) but needs at least 3",
                         dst.nchannels());
            return false;
        }
        out_roi = OIIO::roi_intersection(out_roi, dst.roi());
        out_roi.chbegin = 0;
        out_roi.chend = std::min(out_channels, dst.nchannels());
    } else if (out_roi.width() <= 0 || out_roi.height() <= 0) {
        dst.errorfmt("post_correct: the ROI is empty");
        return false;
    }

    sspc::Inputs in;
    for (size_t i = 0; i < buffers.size(); ++i)
        in.view(buffers[i].half, buffers[i].kind) = planes[i].view();
    sspc::Options opt = options;
    if (nthreads > 0) opt.threads = nthreads;
    FloatPlanes corrected = FloatPlanes::zeros(ref.width, ref.height, 3);
    const sspc::Status status = sspc::correct(corrected.mutable_view(), in, opt, report, progress);
    if (!status) {
        if (status.code == sspc::Status::Code::Cancelled)
            dst.errorfmt("post_correct: cancelled");
        else
            dst.errorfmt("post_correct: {}", status.message);
        return false;
    }

    if (!dst.initialized()) {
        OIIO::ImageSpec spec(out_roi.width(), out_roi.height(), out_channels, OIIO::TypeFloat);
        spec.x = out_roi.xbegin;
        spec.y = out_roi.ybegin;
        spec.z = ref.z;
        spec.full_x = ref.full_x;
        spec.full_y = ref.full_y;
        spec.full_z = ref.full_z;
        spec.full_width = ref.full_width;
        spec.full_height = ref.full_height;
        spec.full_depth = ref.full_depth;
        spec.extra_attribs = ref.extra_attribs;
        spec.channelnames = {"R", "G", "B"};
        if (out_channels == 4) spec.channelnames.push_back("A");
        spec.alpha_channel = out_channels == 4 ? 3 : -1;
        dst.reset(spec, OIIO::InitializePixels::Yes);
    }
    if (out_roi.width() <= 0 || out_roi.height() <= 0) return true;

    // Interleaved float pixels of out_roi; outside the images they stay 0.
    const int nc = out_roi.chend;
    std::vector<float> pixels(size_t(out_roi.width()) * size_t(out_roi.height()) * size_t(nc),
                              0.0f);
    const size_t plane = size_t(ref.width) * size_t(ref.height);
    for (int y = out_roi.ybegin; y < out_roi.yend; ++y) {
        if (y < ref.y || y >= ref.y + ref.height) continue;
        for (int x = out_roi.xbegin; x < out_roi.xend; ++x) {
            if (x < ref.x || x >= ref.x + ref.width) continue;
            const size_t src = size_t(y - ref.y) * size_t(ref.width) + size_t(x - ref.x);
            float* out = &pixels[(size_t(y - out_roi.ybegin) * size_t(out_roi.width()) +
                                  size_t(x - out_roi.xbegin)) *
                                 size_t(nc)];
            for (int c = 0; c < std::min(nc, 3); ++c)
                out[c] = corrected.data[size_t(c) * plane + src];
            if (nc == 4) out[3] = alpha.data[src];
        }
    }
    if (!dst.set_pixels(out_roi, OIIO::TypeFloat, pixels.data())) {
        if (!dst.has_error()) dst.errorfmt("post_correct: cannot write dst");
        return false;
    }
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
