// SPDX-License-Identifier: GPL-3.0-or-later
// --frames: one run corrects a range of frames in order, each file name's run of '#' standing
// for the frame number, and each frame starting from the networks the frame before trained.
#pragma once

#include <string>
#include <string_view>

#include "file_request.hpp"

namespace sspc::file_route {

/// The range of --frames: "FIRST-LAST" or "N", frames >= 0, FIRST <= LAST. Returns false
/// with `error` saying what is wrong.
bool parse_frames(std::string_view text, int& first, int& last, std::string& error);

/// `pattern` with its run of '#' replaced by `frame`, zero-padded to the run's length
/// (Blender's rule: "shot_####.exr", 7 -> "shot_0007.exr"); unchanged without '#'.
std::string frame_path(const std::string& pattern, int frame);

/// "" or what keeps `r` from being a sequence: every file that differs per frame (the seeds,
/// separate files, output, reference, report, preview, saved state) needs one run of '#'.
std::string check_sequence(const FileRequest& r);

/// The request of one frame: every path with its '#' run replaced, no frames field, and
/// warm_start only for the sequence's first frame (later frames start from the frame before).
FileRequest frame_request(const FileRequest& sequence, int frame, bool first);

}  // namespace sspc::file_route
