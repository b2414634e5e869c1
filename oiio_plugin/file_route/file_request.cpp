// SPDX-License-Identifier: GPL-3.0-or-later
#include "file_request.hpp"

namespace sspc::file_route {

std::vector<std::string> FileRequest::input_files() const {
    std::vector<std::string> files = seeds;
    for (const auto& half : separate)
        for (const std::string& f : half)
            if (!f.empty()) files.push_back(f);
    if (!reference.empty()) files.push_back(reference);
    if (!warm_start.empty()) files.push_back(warm_start);
    return files;
}

std::span<const RequestField> request_fields() {
    using R = FileRequest;
    static const RequestField kFields[] = {
        {"output", FieldType::Path, "General", "FILE", "the output EXR (written atomically)",
         &R::output},
        {"verbose", FieldType::Flag, "General", "", "say which passes are used, and timings",
         &R::verbose},
        {"quiet", FieldType::Flag, "General", "", "no progress, no notes (errors only)", &R::quiet},
        {"max_pixels", FieldType::Count, "General", "N",
         "refuse inputs whose data window holds more pixels", &R::max_pixels},
        {"view_layer", FieldType::Text, "Passes", "NAME|all",
         "the view layer to correct (default: the first; all: every one)", &R::view_layer},
        {"noisy_pass", FieldType::Text, "Passes", "NAME",
         "the noisy image (default: 'Noisy Image' if present, else 'Combined')", &R::noisy_pass},
        {"denoised_pass", FieldType::Text, "Passes", "NAME",
         "the denoised image (default: 'Combined' if 'Noisy Image' is present, else "
         "'Composite.Combined')",
         &R::denoised_pass},
        {"visibility_pass", FieldType::Text, "Passes", "NAME",
         "a visibility feature, e.g. AO (default: none)", &R::visibility_pass},
        {"replace_combined", FieldType::Flag, "Output", "",
         "also write the result into <ViewLayer>.Combined, keeping the original as "
         "<ViewLayer>.Denoised (or as <ViewLayer>.Noisy Image when Combined was the noisy image)",
         &R::replace_combined},
        {"overwrite_input", FieldType::Flag, "Output", "", "allow the output to name an input file",
         &R::overwrite_input},
        {"reference", FieldType::Path, "Output", "REF.exr",
         "print relMSE, PSNR, SMAPE of noisy (yA+yB)/2, denoised (zA+zB)/2 and corrected "
         "against <ViewLayer>.Combined of this file",
         &R::reference},
        {"report", FieldType::Path, "Output", "FILE.json",
         "write the engine's report and the metrics as JSON", &R::report},
        {"colorspace", FieldType::Text, "Output", "NAME",
         "the inputs' OpenColorIO colour space (converted to scene-linear and back; config: "
         "$OCIO or Blender's)",
         &R::colorspace},
        {"preview", FieldType::Path, "Output", "PNG",
         "noisy | denoised | corrected | reference, side by side", &R::preview},
        {"preview_display", FieldType::Text, "Output", "D",
         "the preview's display (default: the config's)", &R::preview_display},
        {"preview_view", FieldType::Text, "Output", "V",
         "the preview's view (default: the display's)", &R::preview_view},
        {"frames", FieldType::Text, "Animation", "FIRST-LAST",
         "correct these frames in order, each starting from the networks of the frame before; "
         "'#' in file names stands for the frame number (shot_####.exr)",
         &R::frames},
        {"warm_start", FieldType::Path, "Animation", "STATE",
         "start from the networks an earlier frame saved with --save-state (resuming an "
         "animation), training warm_start_epochs epochs",
         &R::warm_start},
        {"save_state", FieldType::Path, "Animation", "STATE",
         "save the trained networks (one per view layer) for the next frame's --warm-start",
         &R::save_state},
    };
    return kFields;
}

const RequestField* find_request_field(std::string_view name) {
    for (const RequestField& f : request_fields())
        if (f.name == name) return &f;
    return nullptr;
}

std::string command_line_flag(std::string_view name) {
    std::string flag = "--" + std::string(name);
    for (char& c : flag)
        if (c == '_') c = '-';
    return flag;
}

bool parse_buffer_name(std::string_view name, Half& half, BufferKind& kind) {
    for (BufferKind k : kAllBufferKinds)
        for (Half h : kBothHalves)
            if (name == buffer_name(h, k)) {
                half = h, kind = k;
                return true;
            }
    return false;
}

}  // namespace sspc::file_route
