// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/oiio/exr_parts.hpp"

#include <unordered_set>

namespace sspc::oiio {

namespace {

std::string part_label(const OIIO::ImageSpec& part, int index) {
    const std::string name = part.get_string_attribute("oiio:subimagename");
    return "part " + std::to_string(index) + (name.empty() ? "" : " ('" + name + "')");
}

bool same_window(const OIIO::ImageSpec& a, const OIIO::ImageSpec& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z && a.width == b.width && a.height == b.height &&
           a.depth == b.depth;
}

}  // namespace

bool read_file_parts(OIIO::ImageInput& in, const std::string& filename, FileParts& out,
                     std::string& error) {
    FileParts file;
    std::unordered_set<std::string> seen;
    for (int p = 0; in.seek_subimage(p, 0); ++p) {
        OIIO::ImageSpec part = in.spec();
        if (part.deep) {
            error = filename + ": deep images are not supported (" + part_label(part, p) + ")";
            return false;
        }
        if (part.channelformats.empty())
            part.channelformats.assign(size_t(part.nchannels), part.format);
        if (p == 0) {
            file.spec = part;
        } else {
            if (!same_window(part, file.spec)) {
                error = filename + ": " + part_label(part, p) +
                        " has another data window than part 0; sspc reads parts of one size";
                return false;
            }
            file.spec.nchannels += part.nchannels;
            file.spec.channelnames.insert(file.spec.channelnames.end(), part.channelnames.begin(),
                                          part.channelnames.end());
            file.spec.channelformats.insert(file.spec.channelformats.end(),
                                            part.channelformats.begin(), part.channelformats.end());
        }
        for (int c = 0; c < part.nchannels; ++c) {
            if (!seen.insert(part.channelnames[size_t(c)]).second) {
                error = filename + ": channel '" + part.channelnames[size_t(c)] +
                        "' is in two parts (" + part_label(part, p) + ")";
                return false;
            }
            file.part_of.push_back(p);
            file.index_in_part.push_back(c);
        }
        file.parts.push_back(std::move(part));
    }
    if (file.parts.empty()) {
        error = filename + ": no image in the file";
        return false;
    }
    // One pixel format for the merged header only when every channel has it, as OIIO does.
    bool uniform = true;
    for (const OIIO::TypeDesc& f : file.spec.channelformats)
        uniform = uniform && f == file.spec.format;
    if (uniform) file.spec.channelformats.clear();
    // Alpha and depth indices of part 0 stay right: its channels come first.
    out = std::move(file);
    return true;
}

}  // namespace sspc::oiio
