// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/float_planes.hpp"

namespace sspc::exr {

ImageView FloatPlanes::view() const {
    if (data.empty()) return {};
    return ImageView::planar(data.data(), width, height, channels);
}

FloatPlanes FloatPlanes::zeros(int width, int height, int channels) {
    FloatPlanes p;
    p.width = width;
    p.height = height;
    p.channels = channels;
    p.data.assign(size_t(width) * size_t(height) * size_t(channels), 0.0f);
    return p;
}

FloatPlanes mean_of(const FloatPlanes& a, const FloatPlanes& b) {
    FloatPlanes m = a;
    for (size_t i = 0; i < m.data.size() && i < b.data.size(); ++i)
        m.data[i] = 0.5f * (a.data[i] + b.data[i]);
    return m;
}

}  // namespace sspc::exr
