// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/exr_header_check.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <utility>

#include "sspc/exr/image_size_limit.hpp"

namespace sspc::exr {

namespace {

constexpr char kMagic[4] = {0x76, 0x2f, 0x31, 0x01};
constexpr std::uint32_t kMultiPartFlag = 0x1000;
constexpr std::uint32_t kDeepFlag = 0x800;
constexpr size_t kMaxNameLength = 255;  // with the long-names flag; 31 without

// OpenEXR stores little-endian; so does every machine sspc builds for (x86-64, arm64).
template <class T>
bool read_value(std::ifstream& in, T& value) {
    return bool(in.read(reinterpret_cast<char*>(&value), sizeof value));
}

// A NUL-terminated name of at most kMaxNameLength characters; false when there is none.
bool read_name(std::ifstream& in, std::string& name) {
    name.clear();
    for (char c; in.get(c);) {
        if (c == '\0') return true;
        if (name.size() == kMaxNameLength) return false;
        name += c;
    }
    return false;
}

// Scanlines per chunk of each OpenEXR compression (NONE, RLE, ZIPS, ZIP, PIZ, PXR24, B44, B44A,
// DWAA, DWAB); 0 for a value OpenEXR does not know (it rejects the file itself).
int lines_per_chunk(int compression) {
    static const std::array<int, 10> kLines = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
    return compression >= 0 && compression < int(kLines.size()) ? kLines[size_t(compression)] : 0;
}

// The bytes OpenEXR reads for a value of a fixed-size attribute type, whatever size the header
// declares; 0 for the types it reads by the declared size (string, stringvector, floatvector,
// preview, idmanifest, unknown types) and for chlist, which it reads up to its end marker.
int fixed_value_size(const std::string& type) {
    static const std::pair<const char*, int> kSizes[] = {
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
    for (const auto& [name, size] : kSizes)
        if (type == name) return size;
    return 0;
}

// Skips a channel list as OpenEXR reads it: entries of a name and 16 bytes up to an empty name.
bool skip_channel_list(std::ifstream& in) {
    for (std::string name; read_name(in, name) && !name.empty();)
        if (!in.seekg(16, std::ios::cur)) return false;
    return bool(in);
}

constexpr const char* kDamaged = "; the file is damaged or truncated";

struct PartHeader {
    bool has_window = false;
    std::int32_t window[4] = {};  // xmin, ymin, xmax, ymax (inclusive)
    int compression = -1;
    std::uint32_t tile_width = 0, tile_height = 0;  // 0: scanlines
};

// The fewest chunks (each with an 8-byte offset in the table) the part can have: one level of
// tiles or the scanline blocks. 0 when unknown (OpenEXR then judges the header itself).
std::int64_t fewest_chunks(const PartHeader& h) {
    const std::int64_t width = std::int64_t(h.window[2]) - h.window[0] + 1;
    const std::int64_t height = std::int64_t(h.window[3]) - h.window[1] + 1;
    if (!h.has_window || width <= 0 || height <= 0) return 0;
    if (h.tile_width > 0 && h.tile_height > 0)
        return ((width + h.tile_width - 1) / h.tile_width) *
               ((height + h.tile_height - 1) / h.tile_height);
    const int lines = lines_per_chunk(h.compression);
    return lines > 0 ? (height + lines - 1) / lines : 0;
}

// Reads one part's header up to its end marker. Returns false where the file is odd in a way
// OpenEXR reports itself (`problem` empty), or with `problem` naming the attribute that
// declares more bytes than the file has.
bool read_part_header(std::ifstream& in, std::int64_t file_size, const std::string& filename,
                      PartHeader& part, std::string& problem) {
    std::string name, type;
    while (true) {
        if (!read_name(in, name)) return false;  // truncated or odd: OpenEXR says which
        if (name.empty()) return true;           // the end of this header
        std::int32_t size = 0;
        if (!read_name(in, type) || !read_value(in, size)) return false;
        // Followed as OpenEXR reads it, which for most types is not by `size`: the next
        // attribute is where OpenEXR will look for it.
        const int fixed = fixed_value_size(type);
        const std::int64_t left = file_size - std::int64_t(in.tellg());
        if (type == "chlist") {
            if (!skip_channel_list(in)) return false;
        } else if (fixed == 0 && (size < 0 || size > left)) {  // read (allocated) by `size`
            problem = filename + ": header attribute '" + name + "' (" + type + ") declares " +
                      std::to_string(size) + " bytes but the file has " + std::to_string(left) +
                      " bytes left" + kDamaged;
            return false;
        } else if (name == "dataWindow" && type == "box2i") {
            part.has_window = read_value(in, part.window);
        } else if (name == "compression" && type == "compression") {
            std::uint8_t c = 0;
            if (read_value(in, c)) part.compression = c;
        } else if (name == "tiles" && type == "tiledesc") {
            read_value(in, part.tile_width);
            read_value(in, part.tile_height);
            in.seekg(1, std::ios::cur);  // the level and rounding modes
        } else {
            in.seekg(fixed > 0 ? fixed : size, std::ios::cur);
        }
        if (!in) return false;
    }
}

// The pixel limit's verdict on the part's data window ("" when within it or unknown).
std::string window_problem(const PartHeader& part, const std::string& filename,
                           std::int64_t max_pixels) {
    if (!part.has_window) return {};
    DataWindow window;
    window.x = part.window[0];
    window.y = part.window[1];
    const std::int64_t width = std::int64_t(part.window[2]) - part.window[0] + 1;
    const std::int64_t height = std::int64_t(part.window[3]) - part.window[1] + 1;
    if (width <= 0 || height <= 0 || width > INT32_MAX || height > INT32_MAX) return {};
    window.width = int(width);
    window.height = int(height);
    return oversized_image(window, filename, max_pixels, 0);
}

}  // namespace

std::string exr_header_problem(const std::string& filename, std::int64_t max_pixels) {
    std::ifstream in(filename, std::ios::binary);
    if (!in) return {};
    in.seekg(0, std::ios::end);
    const std::int64_t file_size = in.tellg();
    in.seekg(0);
    char magic[4];
    std::uint32_t version = 0;
    if (!in.read(magic, 4) || std::memcmp(magic, kMagic, 4) != 0 || !read_value(in, version))
        return {};
    const bool multi_part = (version & kMultiPartFlag) != 0;
    std::int64_t chunks = 0;
    for (bool first = true;; first = false) {
        PartHeader part;
        std::string problem;
        if (!read_part_header(in, file_size, filename, part, problem)) return problem;
        if (multi_part && !first && !part.has_window) break;  // the empty header ending the list
        if (std::string m = window_problem(part, filename, max_pixels); !m.empty()) return m;
        // Deep and multi-part files keep other tables; their chunks are OpenEXR's to check.
        if (!multi_part && (version & kDeepFlag) == 0) chunks = fewest_chunks(part);
        if (!multi_part) break;
    }
    const std::int64_t left = file_size - std::int64_t(in.tellg());
    if (chunks > left / 8)
        return filename + ": its data window needs at least " + std::to_string(chunks) +
               " chunks but the file has " + std::to_string(left) +
               " bytes left for their 8-byte offsets" + kDamaged;
    return {};
}

}  // namespace sspc::exr
