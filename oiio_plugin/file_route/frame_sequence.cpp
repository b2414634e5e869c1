// SPDX-License-Identifier: GPL-3.0-or-later
#include "frame_sequence.hpp"

#include <charconv>
#include <vector>

namespace sspc::file_route {

namespace {

// Where the run of '#' is: [first, last), or first == npos.
std::pair<size_t, size_t> hash_run(const std::string& s) {
    const size_t first = s.find('#');
    if (first == std::string::npos) return {first, first};
    size_t last = first;
    while (last < s.size() && s[last] == '#') ++last;
    return {first, last};
}

bool parse_frame(std::string_view text, int& frame) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), frame);
    return ec == std::errc() && end == text.data() + text.size() && frame >= 0;
}

// The request's paths that name one file per frame, with the option that names each.
std::vector<std::pair<std::string, std::string*>> per_frame_paths(FileRequest& r) {
    std::vector<std::pair<std::string, std::string*>> paths;
    for (size_t i = 0; i < r.seeds.size(); ++i)
        paths.emplace_back(i == 0 ? "SEED_A" : "SEED_B", &r.seeds[i]);
    for (Half h : kBothHalves)
        for (BufferKind k : kAllBufferKinds)
            if (!r.separate[size_t(h)][size_t(k)].empty())
                paths.emplace_back(command_line_flag(buffer_name(h, k)),
                                   &r.separate[size_t(h)][size_t(k)]);
    for (const char* name : {"output", "reference", "report", "preview", "save_state"}) {
        const RequestField* f = find_request_field(name);
        std::string* value = &(r.*std::get<std::string FileRequest::*>(f->member));
        if (!value->empty()) paths.emplace_back(command_line_flag(name), value);
    }
    return paths;
}

}  // namespace

bool parse_frames(std::string_view text, int& first, int& last, std::string& error) {
    const size_t dash = text.find('-');
    const bool ok =
        dash == std::string_view::npos
            ? parse_frame(text, first) && parse_frame(text, last)
            : parse_frame(text.substr(0, dash), first) && parse_frame(text.substr(dash + 1), last);
    if (!ok || first > last) {
        error = "--frames must be FIRST-LAST or N, whole numbers >= 0 with FIRST <= LAST (got '" +
                std::string(text) + "')";
        return false;
    }
    return true;
}

std::string frame_path(const std::string& pattern, int frame) {
    const auto [first, last] = hash_run(pattern);
    if (first == std::string::npos) return pattern;
    std::string number = std::to_string(frame);
    if (number.size() < last - first) number.insert(0, last - first - number.size(), '0');
    return pattern.substr(0, first) + number + pattern.substr(last);
}

std::string check_sequence(const FileRequest& request) {
    FileRequest r = request;
    for (const auto& [option, path] : per_frame_paths(r)) {
        const auto [first, last] = hash_run(*path);
        if (first == std::string::npos)
            return "with --frames, " + option + " " + *path +
                   " needs a run of '#' for the frame number (e.g. shot_####.exr)";
        if (path->find('#', last) != std::string::npos)
            return option + " " + *path + " has two runs of '#'; give one";
    }
    return {};
}

FileRequest frame_request(const FileRequest& sequence, int frame, bool first) {
    FileRequest r = sequence;
    r.frames.clear();
    for (auto& entry : per_frame_paths(r)) *entry.second = frame_path(*entry.second, frame);
    if (!first) r.warm_start.clear();
    return r;
}

}  // namespace sspc::file_route
