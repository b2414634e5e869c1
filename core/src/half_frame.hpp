// SPDX-License-Identifier: GPL-3.0-or-later
// One half (A or B) of a frame, stored the way the combination kernel wants to read it.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "sspc/buffer_kind.hpp"
#include "sspc/image_view.hpp"

namespace sspc {

/// The symmetric ("mirror with edge repeat") border rule of METHOD.md:
/// -1 -> 0, -2 -> 1, n -> n-1, n+1 -> n-2, periodic with period 2n beyond that.
inline int mirror_index(int i, int n) {
    const int period = 2 * n;
    i %= period;
    if (i < 0) i += period;
    return i < n ? i : period - 1 - i;
}

/// Which optional feature buffers a frame provides (the same for both halves).
struct Features {
    bool albedo = false;
    bool normal = false;
    bool visibility = false;
    bool depth = false;

    /// Names of the present features, in a fixed order ("albedo", "normal", ...).
    std::vector<std::string> names() const;
};

/// The planes of one half, in a fixed order. Absent features have no plane.
enum Plane : int {
    kNoisyR,
    kNoisyG,
    kNoisyB,
    kDenoisedR,
    kDenoisedG,
    kDenoisedB,
    kAlbedoR,
    kAlbedoG,
    kAlbedoB,
    kNormalX,
    kNormalY,
    kNormalZ,
    kVisibility,
    kDepth,
    kPlaneCount
};

/// The first plane of a kind (its channels' planes follow in order).
Plane first_plane(BufferKind kind);
/// The buffer a plane is copied from (channel p - first_plane() of it).
BufferKind plane_source(Plane p);

/// A rectangle of pixels in image coordinates; x and y may be negative and the rectangle may
/// extend past the image (training patches do; they read through the mirror rule).
struct Region {
    int x = 0, y = 0, width = 0, height = 0;
};

/// The buffers of one half as planar float32, extended beyond the image by the mirror rule
/// over a `domain` rectangle, so that any window read inside the domain is a plain
/// contiguous load. Non-finite samples become 0 (counted); then colours are clamped to
/// [0, kMaxMagnitude] and features to [-kMaxMagnitude, kMaxMagnitude].
class HalfFrame {
  public:
    /// The largest magnitude a sample keeps: 1e10, a hundred times the brightest firefly a
    /// renderer plausibly writes, and small enough for float32 training. Without a clamp a
    /// sample of FLT_MAX/4 makes the window sums, the loss and squared feature differences
    /// Inf even without training. In training magnitudes compound: the loss gradient grows
    /// with M, the centre weight's gradient with M^2 (it multiplies y_c - g) and the first
    /// layer's weight gradient with M^3 (times the input). 1e10 keeps two orders of magnitude
    /// below the largest clamp that still trains (RESULTS.md, "Figures behind constants of the
    /// code").
    static constexpr float kMaxMagnitude = 1e10f;

    /// Extra floats after each plane row so that a SIMD vector started at the last valid
    /// column stays inside the allocation (the kernel discards those lanes).
    static constexpr int kRowSlack = 64;

    HalfFrame() = default;

    /// Copies the views of one half, by kind (all of the image's size; absent optional views
    /// are skipped) over `domain`, which must contain the image. Each view needs
    /// buffer_kind_channels() channels; of visibility and depth the first is used.
    HalfFrame(const std::array<ImageView, kBufferKinds>& views, const Region& domain);

    int width() const { return width_; }    ///< image width
    int height() const { return height_; }  ///< image height
    const Region& domain() const { return domain_; }
    const Features& features() const { return features_; }
    std::ptrdiff_t stride() const { return stride_; }  ///< floats per plane row

    /// Pointer to plane `p` at image coordinate (x, y), which must lie inside the domain;
    /// nullptr for an absent plane.
    const float* at(Plane p, int x, int y) const {
        if (offset_[p] < 0) return nullptr;
        return data_.data() + offset_[p] + (y - domain_.y) * stride_ + (x - domain_.x);
    }
    bool has(Plane p) const { return offset_[p] >= 0; }

    /// Non-finite samples replaced on load, per plane.
    long long nan_count(Plane p) const { return nan_[p]; }
    long long inf_count(Plane p) const { return inf_[p]; }

  private:
    int width_ = 0, height_ = 0;
    Region domain_;
    std::ptrdiff_t stride_ = 0;
    Features features_;
    std::array<std::ptrdiff_t, kPlaneCount> offset_{};
    std::array<long long, kPlaneCount> nan_{}, inf_{};
    std::vector<float> data_;
};

}  // namespace sspc
