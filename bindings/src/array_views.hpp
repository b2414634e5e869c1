// SPDX-License-Identifier: GPL-3.0-or-later
// NumPy arrays handed to the core as sspc::ImageView, without a copy wherever the core can read
// the array's memory as it is.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "sspc/image_view.hpp"

namespace sspc::python {

/// What an input array holds, which decides the shapes accepted.
enum class ImageKind {
    Colour,  ///< H x W x C, C = 3 or 4 (RGB, alpha ignored): noisy, denoised, albedo, normal
    Scalar,  ///< H x W, or H x W x C with C >= 1 (channel 0 is read): visibility, depth
    Metric,  ///< H x W x C, C >= 3 (the first three channels are compared)
    Motion,  ///< H x W x C, C >= 2 (X and Y are read): the motion pass
};

/// One input image: the array (kept alive) and the view of it the core reads.
///
/// float32 arrays in native byte order, 4-byte aligned and with strides that are multiples of
/// 4 bytes (any slicing, transposing or negative step of an array) are viewed in place;
/// float16 and float64 arrays, and the rare float32 layouts the core cannot address, are
/// converted to a new C-contiguous float32 array (converted() is then true).
class InputImage {
  public:
    /// Reads `obj` (a NumPy array or anything numpy.asarray accepts) as buffer `name`.
    /// Raises TypeError for None and non-arrays, ValueError for other dtypes than float16/32/64
    /// and for shapes `kind` does not accept, naming `name` and the shape or dtype given.
    /// Call with the GIL held.
    InputImage(pybind11::handle obj, const std::string& name, ImageKind kind);

    /// The core's view of the pixels; valid while this object lives.
    const sspc::ImageView& view() const { return view_; }
    /// Whether the pixels had to be copied (converted dtype or layout).
    bool converted() const { return converted_; }
    /// Height and width, as in the array's shape.
    int height() const { return view_.height; }
    int width() const { return view_.width; }

  private:
    pybind11::array array_;
    sspc::ImageView view_;
    bool converted_ = false;
};

/// A new C-contiguous float32 array of shape (height, width, 3) and the core's view of it.
/// Call with the GIL held.
pybind11::array_t<float> new_rgb_image(int height, int width, sspc::MutableImageView& view);

}  // namespace sspc::python
