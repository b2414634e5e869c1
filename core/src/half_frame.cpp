// SPDX-License-Identifier: GPL-3.0-or-later
#include "half_frame.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace sspc {

std::vector<std::string> Features::names() const {
    std::vector<std::string> n;
    for (auto [kind, present] :
         {std::pair{BufferKind::Albedo, albedo}, std::pair{BufferKind::Normal, normal},
          std::pair{BufferKind::Visibility, visibility}, std::pair{BufferKind::Depth, depth}})
        if (present) n.emplace_back(buffer_kind_name(kind));
    return n;
}

Plane first_plane(BufferKind kind) {
    static constexpr std::array<Plane, kBufferKinds> kFirst = {kNoisyR,  kDenoisedR,  kAlbedoR,
                                                               kNormalX, kVisibility, kDepth};
    return kFirst[size_t(kind)];
}

BufferKind plane_source(Plane p) {
    int k = kBufferKinds - 1;
    while (first_plane(BufferKind(k)) > p) --k;
    return BufferKind(k);
}

HalfFrame::HalfFrame(const std::array<ImageView, kBufferKinds>& views, const Region& domain)
    : width_(views[size_t(BufferKind::Noisy)].width),
      height_(views[size_t(BufferKind::Noisy)].height),
      domain_(domain) {
    auto view_of = [&](BufferKind k) -> const ImageView& { return views[size_t(k)]; };
    features_.albedo = view_of(BufferKind::Albedo).present();
    features_.normal = view_of(BufferKind::Normal).present();
    features_.visibility = view_of(BufferKind::Visibility).present();
    features_.depth = view_of(BufferKind::Depth).present();

    stride_ = std::ptrdiff_t(domain.width) + kRowSlack;
    const std::ptrdiff_t plane_size = stride_ * domain.height;
    std::ptrdiff_t next = 0;
    for (int p = 0; p < kPlaneCount; ++p) {
        offset_[p] = view_of(plane_source(Plane(p))).present() ? next : -1;
        if (offset_[p] >= 0) next += plane_size;
    }
    data_.assign(size_t(next), 0.0f);  // the zeroed row slack keeps discarded lanes finite

    // The image's own samples, sanitised once; the mirrored domain then copies them.
    std::vector<float> clean(size_t(width_) * height_);
    for (int p = 0; p < kPlaneCount; ++p) {
        if (offset_[p] < 0) continue;
        const BufferKind kind = plane_source(Plane(p));
        const ImageView& view = view_of(kind);
        const int channel = p - first_plane(kind);
        // Colours are clamped to >= 0, features to +-kMaxMagnitude.
        const bool colour = kind == BufferKind::Noisy || kind == BufferKind::Denoised;
        for (int y = 0; y < height_; ++y) {
            for (int x = 0; x < width_; ++x) {
                float v = view.at(x, y, channel);
                if (std::isnan(v)) {
                    ++nan_[p];
                    v = 0.0f;
                } else if (std::isinf(v)) {
                    ++inf_[p];
                    v = 0.0f;
                }
                v = std::min(v, kMaxMagnitude);
                v = colour ? std::max(v, 0.0f) : std::max(v, -kMaxMagnitude);
                clean[size_t(y) * width_ + x] = v;
            }
        }
        float* plane = data_.data() + offset_[p];
        for (int j = 0; j < domain.height; ++j) {
            const float* src = clean.data() + size_t(mirror_index(domain.y + j, height_)) * width_;
            float* dst = plane + j * stride_;
            for (int i = 0; i < domain.width; ++i) dst[i] = src[mirror_index(domain.x + i, width_)];
        }
    }
}

}  // namespace sspc
