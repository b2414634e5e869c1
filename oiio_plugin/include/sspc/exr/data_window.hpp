// SPDX-License-Identifier: GPL-3.0-or-later
// The rectangle of pixels an OpenEXR part stores (its data window), as sspc compares and
// names it.
#pragma once

#include <OpenEXR/ImfForward.h>

#include <cstddef>
#include <string>

namespace sspc::exr {

/// A data window: `width` x `height` pixels whose top-left pixel is (x, y).
struct DataWindow {
    int x = 0;
    int y = 0;
    int width = 0;
    int height = 0;

    /// Pixels in the window.
    size_t pixels() const { return size_t(width) * size_t(height); }
    /// "64x64+0+0" (negative origins as "64x64-8-8"), as OpenImageIO prints windows.
    std::string text() const;

    friend bool operator==(const DataWindow&, const DataWindow&) = default;
};

/// The data window of an OpenEXR header.
DataWindow data_window(const Imf::Header& header);

/// "b.exr is 64x64+0+0 but a.exr is 128x128+0+0", or "" when the windows agree.
std::string window_mismatch(const DataWindow& window, const std::string& name,
                            const DataWindow& base, const std::string& base_name);

}  // namespace sspc::exr
