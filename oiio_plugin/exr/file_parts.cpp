// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/file_parts.hpp"

#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfPartType.h>

#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <unordered_set>

#include "sspc/exr/exr_header_check.hpp"
#include "sspc/exr/image_size_limit.hpp"

namespace sspc::exr {

namespace {

std::string part_label(const Imf::Header& part, int index) {
    const std::string name = part.hasName() ? part.name() : std::string();
    return "part " + std::to_string(index) + (name.empty() ? "" : " ('" + name + "')");
}

// Why `filename` cannot be an OpenEXR file before OpenEXR opens it, or "".
std::string not_openexr(const std::string& filename) {
    std::error_code ec;
    if (!std::filesystem::exists(filename, ec)) return filename + ": cannot read: no such file";
    // An empty file is an interrupted copy or render, usually: say so, not "not OpenEXR".
    if (std::filesystem::is_regular_file(filename, ec) &&
        std::filesystem::file_size(filename, ec) == 0)
        return filename + ": the file is empty (0 bytes)";
    std::ifstream in(filename, std::ios::binary);
    char magic[4] = {};
    if (!in) return filename + ": cannot read: cannot open the file";
    if (!in.read(magic, 4) || std::memcmp(magic, "\x76\x2f\x31\x01", 4) != 0)
        return filename +
               ": cannot read: not an OpenEXR file (no OpenEXR magic number); sspc reads "
               "OpenEXR, e.g. Blender multilayer EXRs (convert others: oiiotool IN -o OUT.exr)";
    return {};
}

}  // namespace

size_t sample_size(Imf::PixelType type) { return type == Imf::HALF ? 2 : 4; }

bool read_file_parts(const std::string& filename, std::int64_t max_pixels, FileParts& out,
                     std::string& error) {
    if (error = not_openexr(filename); !error.empty()) return false;
    if (error = exr_header_problem(filename, max_pixels); !error.empty()) return false;
    FileParts file;
    try {
        Imf::MultiPartInputFile in(filename.c_str());
        std::unordered_set<std::string> seen;
        for (int p = 0; p < in.parts(); ++p) {
            const Imf::Header& part = in.header(p);
            if (part.hasType() && Imf::isDeepData(part.type())) {
                error = filename + ": deep images are not supported (" + part_label(part, p) + ")";
                return false;
            }
            const DataWindow window = data_window(part);
            if (p == 0) {
                file.window = window;
            } else if (window != file.window) {
                error = filename + ": " + part_label(part, p) +
                        " has another data window than part 0; sspc reads parts of one size";
                return false;
            }
            for (auto c = part.channels().begin(); c != part.channels().end(); ++c) {
                if (c.channel().xSampling != 1 || c.channel().ySampling != 1) {
                    error = filename + ": channel '" + c.name() +
                            "' is subsampled; sspc reads full-resolution channels";
                    return false;
                }
                if (!seen.insert(c.name()).second) {
                    error = filename + ": channel '" + c.name() + "' is in two parts (" +
                            part_label(part, p) + ")";
                    return false;
                }
                file.channel_names.push_back(c.name());
                file.channels.push_back(c.channel());
                file.part_of.push_back(p);
            }
            file.parts.push_back(part);
        }
    } catch (const std::exception& e) {
        error = filename + ": cannot read: " + e.what();
        return false;
    }
    if (file.parts.empty()) {
        error = filename + ": no image in the file";
        return false;
    }
    if (error = oversized_image(file.window, filename, max_pixels, 0); !error.empty()) return false;
    out = std::move(file);
    return true;
}

}  // namespace sspc::exr
