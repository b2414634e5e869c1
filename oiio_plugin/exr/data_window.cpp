// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/data_window.hpp"

#include <OpenEXR/ImfHeader.h>

namespace sspc::exr {

std::string DataWindow::text() const {
    // Appended piece by piece: GCC 12 warns (-Wrestrict, falsely) on "x" + std::string.
    std::string s = std::to_string(width);
    s.append("x").append(std::to_string(height));
    for (int origin : {x, y}) s.append(origin < 0 ? "" : "+").append(std::to_string(origin));
    return s;
}

DataWindow data_window(const Imf::Header& header) {
    const Imath::Box2i& box = header.dataWindow();
    // A header's corners are arbitrary 32-bit values: the sizes are computed in 64 bits and
    // saturated, so that a hostile header gives a huge (refused) window rather than overflow.
    auto extent = [](int lo, int hi) {
        const long long n = (long long)hi - (long long)lo + 1;
        return n < 0 ? -1 : n > 0x7fffffff ? 0x7fffffff : int(n);
    };
    return {box.min.x, box.min.y, extent(box.min.x, box.max.x), extent(box.min.y, box.max.y)};
}

std::string window_mismatch(const DataWindow& window, const std::string& name,
                            const DataWindow& base, const std::string& base_name) {
    if (window == base) return {};
    return name + " is " + window.text() + " but " + base_name + " is " + base.text();
}

}  // namespace sspc::exr
