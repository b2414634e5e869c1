// SPDX-License-Identifier: GPL-3.0-or-later
// The file route's request: which files, passes, options and outputs one run uses. The
// command line (command_line.hpp), sspc.correct_files() and the fuzzer all fill one; no
// surface goes through another's spelling.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "external_denoiser.hpp"
#include "sspc/buffer_kind.hpp"
#include "sspc/exr/image_size_limit.hpp"
#include "sspc/options.hpp"

namespace sspc::file_route {

/// Everything one run of the file route needs.
struct FileRequest {
    /// SEED_A.exr SEED_B.exr: Blender multilayer EXRs of the two halves (none when every
    /// buffer comes from a separate file).
    std::vector<std::string> seeds;
    /// A buffer of one seed from its own single-layer file, [half][kind] ("": from the seed
    /// file, by Blender's rules).
    std::array<std::array<std::string, kBufferKinds>, 2> separate;
    sspc::Options options;  ///< the preset with every override applied
    /// When set, the denoised images are made by it from the noisy ones, not read (the
    /// Python module's correct_files(denoiser=...); the command line has none).
    ExternalDenoiser denoiser;

    // The fields of request_fields(), by section.
    std::string output;  ///< General
    bool verbose = false, quiet = false;
    std::int64_t max_pixels = exr::kDefaultMaxPixels;
    std::string view_layer, noisy_pass, denoised_pass, visibility_pass;  ///< Passes
    bool replace_combined = false, overwrite_input = false;              ///< Output
    std::string reference, report, colorspace, preview, preview_display, preview_view;
    std::string frames, warm_start, save_state;  ///< Animation

    /// The separate file of one buffer ("" when none).
    const std::string& separate_file(Half half, BufferKind kind) const {
        return separate[size_t(half)][size_t(kind)];
    }
    /// Every input file named (seeds, separate files, reference), for the overwrite check.
    std::vector<std::string> input_files() const;
};

/// How a request field's value is spelled.
enum class FieldType {
    Path,   ///< a file name (Python: str or os.PathLike)
    Text,   ///< a name
    Flag,   ///< true / false
    Count,  ///< a whole number >= 1
};

/// One field of FileRequest besides the seeds, the separate files and the options: its one
/// name (Python keyword; the command line spells it with dashes), type, section and doc.
struct RequestField {
    std::string_view name;  ///< "visibility_pass"
    FieldType type;
    std::string_view section;  ///< "General", "Passes", "Output" or "Animation"
    std::string_view metavar;  ///< what the value is in --help: "NAME", "FILE"
    std::string_view doc;      ///< one line
    std::variant<std::string FileRequest::*, bool FileRequest::*, std::int64_t FileRequest::*>
        member;
};

/// Every request field, by section.
std::span<const RequestField> request_fields();

/// The field named `name`, or nullptr.
const RequestField* find_request_field(std::string_view name);

/// How the command line spells a name: "visibility_pass" -> "--visibility-pass".
std::string command_line_flag(std::string_view name);

/// The buffer a separate-file name stands for ("depth_b" -> B, Depth); false for any other.
bool parse_buffer_name(std::string_view name, Half& half, BufferKind& kind);

}  // namespace sspc::file_route
