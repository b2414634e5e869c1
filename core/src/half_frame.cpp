#include "sspc/half_frame.hpp"

#include <algorithm>
#include <cmath>

namespace sspc {

std::vector<std::string> Features::names() const {
    std::vector<std::string> n;
    if (albedo) n.push_back("albedo");
    if (normal) n.push_back("normal");
    if (visibility) n.push_back("visibility");
    if (depth) n.push_back("depth");
    return n;
}

HalfFrame::HalfFrame(const ImageView& noisy, const ImageView& denoised, const ImageView& albedo,
                     const ImageView& normal, const ImageView& visibility, const ImageView& depth,
                     const Region& domain)
    : width_(noisy.width), height_(noisy.height), domain_(domain) {
    features_.albedo = albedo.present();
    features_.normal = normal.present();
    features_.visibility = visibility.present();
    features_.depth = depth.present();

    // Which source view and channel feeds each plane; colours are clamped to >= 0.
    struct Source {
        const ImageView* view;
        int channel;
        bool clamp;
    };
    const std::array<Source, kPlaneCount> sources = {{
        {&noisy, 0, true},
        {&noisy, 1, true},
        {&noisy, 2, true},
        {&denoised, 0, true},
        {&denoised, 1, true},
        {&denoised, 2, true},
        {&albedo, 0, false},
        {&albedo, 1, false},
        {&albedo, 2, false},
        {&normal, 0, false},
        {&normal, 1, false},
        {&normal, 2, false},
        {&visibility, 0, false},
        {&depth, 0, false},
    }};

    stride_ = std::ptrdiff_t(domain.width) + kRowSlack;
    const std::ptrdiff_t plane_size = stride_ * domain.height;
    std::ptrdiff_t next = 0;
    for (int p = 0; p < kPlaneCount; ++p) {
        offset_[p] = sources[p].view->present() ? next : -1;
        if (offset_[p] >= 0) next += plane_size;
    }
    data_.assign(size_t(next), 0.0f);  // the zeroed row slack keeps discarded lanes finite

    // The image's own samples, sanitised once; the mirrored domain then copies them.
    std::vector<float> clean(size_t(width_) * height_);
    for (int p = 0; p < kPlaneCount; ++p) {
        if (offset_[p] < 0) continue;
        const Source& s = sources[p];
        for (int y = 0; y < height_; ++y) {
            for (int x = 0; x < width_; ++x) {
                float v = s.view->at(x, y, s.channel);
                if (std::isnan(v)) {
                    ++nan_[p];
                    v = 0.0f;
                } else if (std::isinf(v)) {
                    ++inf_[p];
                    v = 0.0f;
                }
                v = std::min(v, kMaxMagnitude);
                v = s.clamp ? std::max(v, 0.0f) : std::max(v, -kMaxMagnitude);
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
