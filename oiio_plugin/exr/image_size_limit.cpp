// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/image_size_limit.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <limits>

namespace sspc::exr {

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

}  // namespace

std::string oversized_image(const DataWindow& window, std::string_view filename,
                            std::int64_t max_pixels, std::uint64_t bytes_per_pixel) {
    const std::string file(filename);
    if (window.width < 0 || window.height < 0)
        return file + ": the data window " + window.text() + " has a negative size";
    const std::uint64_t pixels =
        saturating_product(std::uint64_t(window.width), std::uint64_t(window.height));
    const std::string holds = file + ": the data window " + window.text() + " holds " +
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

}  // namespace sspc::exr
