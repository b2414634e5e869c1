// SPDX-License-Identifier: GPL-3.0-or-later
// Images as float planes, the layout sspc::ImageView addresses.
#pragma once

#include <vector>

#include "sspc/image_view.hpp"

namespace sspc::exr {

/// A width x height image stored plane after plane (RRR... GGG... BBB...), owned.
struct FloatPlanes {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<float> data;

    /// A view of the planes for the sspc core; an absent view when empty.
    ImageView view() const;
    /// Allocates width x height x channels zeros.
    static FloatPlanes zeros(int width, int height, int channels);
};

/// The per-pixel mean of two images of equal size and channel count ((a + b) / 2).
FloatPlanes mean_of(const FloatPlanes& a, const FloatPlanes& b);

}  // namespace sspc::exr
