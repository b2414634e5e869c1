// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/oiio/image_size_limit.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <limits>

namespace sspc::oiio {

namespace {

constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

// a * b, or kSaturated when that does not fit: a header's sizes are arbitrary 32-bit values.
std::uint64_t saturating_product(std::uint64_t a, std::uint64_t b) {
    if (a != 0 && b > kSaturated / a) return kSaturated;
    return a * b;
}

std::uint64_t physical_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page_size = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page_size <= 0) return kSaturated;  // unknown: only the pixel limit applies
    return saturating_product(std::uint64_t(pages), std::uint64_t(page_size));
}

std::string gigabytes(std::uint64_t bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f GB", double(bytes) / 1e9);
    return text;
}

std::string window_text(const OIIO::ImageSpec& s) {
    // Appended piece by piece: GCC 12 warns (-Wrestrict, falsely) on "x" + std::string.
    std::string text = std::to_string(s.width);
    text.append("x").append(std::to_string(s.height));
    if (s.depth > 1) text.append("x").append(std::to_string(s.depth));
    for (int origin : {s.x, s.y}) text.append(origin < 0 ? "" : "+").append(std::to_string(origin));
    return text;
}

}  // namespace

std::string oversized_image(const OIIO::ImageSpec& spec, std::string_view filename,
                            std::int64_t max_pixels, std::uint64_t bytes_per_pixel) {
    const std::string file(filename);
    if (spec.width < 0 || spec.height < 0 || spec.depth < 0)
        return file + ": the data window " + window_text(spec) + " has a negative size";
    const std::uint64_t pixels = saturating_product(
        saturating_product(std::uint64_t(spec.width), std::uint64_t(spec.height)),
        std::uint64_t(std::max(spec.depth, 1)));
    const std::string holds = file + ": the data window " + window_text(spec) + " holds " +
                              (pixels == kSaturated ? "more than 2^64" : std::to_string(pixels)) +
                              " pixels";
    if (pixels > std::uint64_t(std::max<std::int64_t>(max_pixels, 0)))
        return holds + ", more than the limit of " + std::to_string(max_pixels) + " (--max-pixels)";
    const std::uint64_t bytes = saturating_product(pixels, bytes_per_pixel);
    const std::uint64_t memory = physical_memory_bytes();
    if (bytes > memory)
        return holds + "; reading them needs " +
               (bytes == kSaturated ? "more than 2^64 bytes" : gigabytes(bytes)) +
               ", more than this machine's " + gigabytes(memory) + " of memory";
    return {};
}

}  // namespace sspc::oiio
