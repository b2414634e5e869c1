// SPDX-License-Identifier: GPL-3.0-or-later
#include "array_views.hpp"

#include <climits>
#include <cstdint>

#include "errors.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

std::string shape_text(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

const char* expected_shape(ImageKind kind) {
    switch (kind) {
        case ImageKind::Colour:
            return "an H x W x 3 or H x W x 4 array";
        case ImageKind::Scalar:
            return "an H x W or H x W x C array";
        case ImageKind::Metric:
            return "an H x W x C array with C >= 3";
        case ImageKind::Motion:
            return "an H x W x C array with C >= 2";
    }
    return "";
}

bool channels_fit(ImageKind kind, py::ssize_t ndim, py::ssize_t channels) {
    switch (kind) {
        case ImageKind::Colour:
            return ndim == 3 && (channels == 3 || channels == 4);
        case ImageKind::Scalar:
            return ndim == 2 || (ndim == 3 && channels >= 1);
        case ImageKind::Metric:
            return ndim == 3 && channels >= 3;
        case ImageKind::Motion:
            return ndim == 3 && channels >= 2;
    }
    return false;
}

// Whether the core can address `a` (float32) in place: native order, aligned, 4-byte strides.
bool viewable_in_place(const py::array& a) {
    const py::dtype dt = a.dtype();
    const char order = dt.byteorder();
    const bool native = order == '=' || order == '|' || order == (PY_BIG_ENDIAN ? '>' : '<');
    if (dt.kind() != 'f' || dt.itemsize() != 4 || !native) return false;
    if (reinterpret_cast<std::uintptr_t>(a.data()) % alignof(float) != 0) return false;
    for (py::ssize_t d = 0; d < a.ndim(); ++d)
        if (a.strides(d) % py::ssize_t(sizeof(float)) != 0) return false;
    return true;
}

}  // namespace

InputImage::InputImage(py::handle obj, const std::string& name, ImageKind kind) {
    if (obj.is_none()) throw py::type_error(name + " is required (got None)");
    array_ = py::array::ensure(obj);
    if (!array_) throw py::type_error(name + " must be a NumPy array (got " + type_name(obj) + ")");
    const py::dtype dt = array_.dtype();
    if (dt.kind() != 'f' || (dt.itemsize() != 2 && dt.itemsize() != 4 && dt.itemsize() != 8))
        throw py::value_error(name + " has dtype " + std::string(py::str(dt.attr("name"))) +
                              "; expected float32 (float16 and float64 are converted)");
    const py::ssize_t ndim = array_.ndim();
    const py::ssize_t channels = ndim == 3 ? array_.shape(2) : 1;
    if (!channels_fit(kind, ndim, channels))
        throw py::value_error(name + " must be " + expected_shape(kind) + " (got shape " +
                              shape_text(array_) + ")");
    for (py::ssize_t d = 0; d < ndim; ++d) {
        if (array_.shape(d) == 0)
            throw py::value_error(name + " is empty (shape " + shape_text(array_) + ")");
        if (array_.shape(d) > INT_MAX)
            throw py::value_error(name + " is too large (shape " + shape_text(array_) + ")");
    }

    if (!viewable_in_place(array_)) {
        array_ = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array_);
        if (!array_) throw py::error_already_set();
        converted_ = true;
    }
    constexpr py::ssize_t kFloat = sizeof(float);
    view_.data = static_cast<const float*>(array_.data());
    view_.height = int(array_.shape(0));
    view_.width = int(array_.shape(1));
    view_.channels = int(channels);
    view_.row_stride = array_.strides(0) / kFloat;
    view_.pixel_stride = array_.strides(1) / kFloat;
    view_.channel_stride = ndim == 3 ? array_.strides(2) / kFloat : 1;
}

py::array_t<float> new_rgb_image(int height, int width, sspc::MutableImageView& view) {
    py::array_t<float> out({py::ssize_t(height), py::ssize_t(width), py::ssize_t(3)});
    view = sspc::MutableImageView::interleaved(out.mutable_data(), width, height, 3);
    return out;
}

}  // namespace sspc::python
