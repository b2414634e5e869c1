// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/oiio/float_planes.hpp"

#include <OpenImageIO/imagebuf.h>

namespace sspc::oiio {

ImageView FloatPlanes::view() const {
    if (data.empty()) return {};
    return ImageView::planar(data.data(), width, height, channels);
}

MutableImageView FloatPlanes::mutable_view() {
    if (data.empty()) return {};
    return MutableImageView::planar(data.data(), width, height, channels);
}

FloatPlanes FloatPlanes::zeros(int width, int height, int channels) {
    FloatPlanes p;
    p.width = width;
    p.height = height;
    p.channels = channels;
    p.data.assign(size_t(width) * size_t(height) * size_t(channels), 0.0f);
    return p;
}

bool read_float_planes(const OIIO::ImageBuf& buf, const std::vector<int>& channels,
                       FloatPlanes& out, std::string& error) {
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
    FloatPlanes p = FloatPlanes::zeros(spec.width, spec.height, int(channels.size()));
    const size_t plane = size_t(spec.width) * size_t(spec.height);
    for (size_t c = 0; c < channels.size(); ++c) {
        const int ch = channels[c];
        if (ch < 0 || ch >= spec.nchannels) {
            error = "has no channel " + std::to_string(ch);
            return false;
        }
        const OIIO::ROI roi(spec.x, spec.x + spec.width, spec.y, spec.y + spec.height, spec.z,
                            spec.z + 1, ch, ch + 1);
        if (!buf.get_pixels(roi, OIIO::TypeFloat, p.data.data() + c * plane)) {
            error = buf.has_error() ? buf.geterror(false) : "cannot read its pixels";
            return false;
        }
    }
    out = std::move(p);
    return true;
}

FloatPlanes mean_of(const FloatPlanes& a, const FloatPlanes& b) {
    FloatPlanes m = a;
    for (size_t i = 0; i < m.data.size() && i < b.data.size(); ++i)
        m.data[i] = 0.5f * (a.data[i] + b.data[i]);
    return m;
}

}  // namespace sspc::oiio
