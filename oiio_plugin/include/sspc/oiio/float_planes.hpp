// SPDX-License-Identifier: GPL-3.0-or-later
// Chosen channels of an ImageBuf copied to float planes that sspc::ImageView can address.
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <string>
#include <vector>

#include "sspc/image_view.hpp"

namespace sspc::oiio {

/// A width x height image stored plane after plane (RRR... GGG... BBB...), owned.
struct FloatPlanes {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<float> data;

    /// A view of the planes for the sspc core; an absent view when empty.
    ImageView view() const;
    /// A writable view of the planes.
    MutableImageView mutable_view();
    /// Allocates width x height x channels zeros.
    static FloatPlanes zeros(int width, int height, int channels);
};

/// Copies the channels `channels` (indices into buf's spec) of the full data window of `buf`
/// into `out` as float, converting from any pixel type. Returns false and leaves the reason in
/// `error` when the pixels cannot be read (a failed lazy read, a deep image, a bad index).
bool read_float_planes(const OIIO::ImageBuf& buf, const std::vector<int>& channels,
                       FloatPlanes& out, std::string& error);

/// The per-pixel mean of two images of equal size and channel count ((a + b) / 2).
FloatPlanes mean_of(const FloatPlanes& a, const FloatPlanes& b);

}  // namespace sspc::oiio
