// SPDX-License-Identifier: GPL-3.0-or-later
#include "corrected_output.hpp"

#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/option_table.hpp"
#include "sspc/sspc.hpp"

namespace sspc::file_route {

namespace {

std::string in_layer(std::string_view layer, std::string_view pass) {
    return layer.empty() ? std::string(pass) : std::string(layer) + "." + std::string(pass);
}

std::string join(const std::vector<std::string>& parts, const char* separator) {
    std::string s;
    for (const std::string& p : parts) s += (s.empty() ? "" : separator) + p;
    return s;
}

// Attribute names carry the view layer: "sspc:ViewLayer:inputs" ("sspc:inputs" without one).
std::string layer_attribute(std::string_view layer, std::string_view what) {
    return "sspc:" + (layer.empty() ? std::string() : std::string(layer) + ":") + std::string(what);
}

}  // namespace

std::string sspc_pass_name(std::string_view view_layer) { return in_layer(view_layer, "SSPC"); }

std::string kept_combined_pass(std::string_view view_layer, std::string_view noisy_pass) {
    const std::string combined = in_layer(view_layer, "Combined");
    return in_layer(view_layer, noisy_pass == combined ? "Noisy Image" : "Denoised");
}

std::string check_replace_combined(const NativeImage& base, std::string_view filename,
                                   std::string_view view_layer, std::string_view noisy_pass) {
    const std::string combined = in_layer(view_layer, "Combined");
    for (const char* ch : {"R", "G", "B"})
        if (base.find_channel(combined + "." + ch) < 0)
            return std::string(filename) + ": --replace-combined needs the channel '" + combined +
                   "." + ch + "'";
    const std::string kept = kept_combined_pass(view_layer, noisy_pass);
    if (!exr::pass_channels(base.file.channel_names, kept).empty())
        return std::string(filename) + ": already has a pass '" + kept +
               "'; --replace-combined would overwrite it";
    return {};
}

bool add_corrected_passes(NativeImage& base, const std::vector<LayerOutcome>& layers,
                          bool replace_combined, std::string& error) {
    static const char* const kSuffix[] = {"R", "G", "B", "A"};
    for (const LayerOutcome& layer : layers) {
        const exr::PassImage& values = layer.corrected;
        if (values.window.pixels() != base.pixel_count()) {
            error = "the corrected image of '" + layer.view_layer + "' has the wrong size";
            return false;
        }
        const std::string pass = sspc_pass_name(layer.view_layer);
        for (int c = 0; c < int(values.channel_names.size()) && c < 4; ++c) {
            Imf::PixelType type = Imf::FLOAT;
            if (!layer.noisy_pass_in_base.empty()) {
                const int noisy = base.find_channel(layer.noisy_pass_in_base + "." + kSuffix[c]);
                if (noisy >= 0) type = base.channel_type(noisy);
            }
            base.set_channel(pass + "." + kSuffix[c], type, values.plane(c));
        }
        if (!replace_combined) continue;
        const std::string combined = in_layer(layer.view_layer, "Combined");
        const std::string kept = kept_combined_pass(layer.view_layer, layer.noisy_pass_in_base);
        for (int c : exr::pass_channels(base.file.channel_names, combined))
            base.copy_channel(
                c,
                kept + "." + exr::split_channel_name(base.file.channel_names[size_t(c)]).channel);
        for (int c = 0; c < 3; ++c) {
            const int target = base.find_channel(combined + "." + kSuffix[c]);
            if (target < 0) {
                error = "no channel '" + combined + "." + kSuffix[c] + "' to replace";
                return false;
            }
            base.set_channel(combined + "." + kSuffix[c], base.channel_type(target),
                             values.plane(c));
        }
    }
    return true;
}

void add_sspc_metadata(Imf::Header& header, const sspc::Options& o,
                       const std::vector<LayerOutcome>& layers, const std::string& colorspace,
                       bool replace_combined) {
    // Erased first: OpenEXR refuses to give an attribute a value of another type, and seed A
    // may be the output of an older sspc.
    auto set = [&](const std::string& name, const Imf::Attribute& value) {
        header.erase(name);
        header.insert(name, value);
    };
    auto text = [&](const std::string& name, const std::string& value) {
        set(name, Imf::StringAttribute(value));
    };
    auto number = [&](const std::string& name, int value) { set(name, Imf::IntAttribute(value)); };
    text("sspc:version", sspc::version());
    text("sspc:preset", o.preset);
    // One attribute per option; EXR has no 64-bit integers, so the seed is text.
    for (const sspc::OptionInfo& info : sspc::option_table()) {
        const std::string name = "sspc:" + std::string(info.name);
        const sspc::OptionValue v = sspc::get_option(o, info);
        switch (info.type) {
            case sspc::OptionType::Bool:
                number(name, int(std::get<bool>(v)));
                break;
            case sspc::OptionType::Int:
                number(name, int(std::get<long long>(v)));
                break;
            case sspc::OptionType::Real:
                set(name, Imf::FloatAttribute(float(std::get<double>(v))));
                break;
            case sspc::OptionType::Seed:
            case sspc::OptionType::Setting:
                text(name, sspc::option_value_text(v));
                break;
        }
    }
    number("sspc:replace_combined", int(replace_combined));
    if (!colorspace.empty()) text("sspc:colorspace", colorspace);
    std::vector<std::string> names;
    for (const LayerOutcome& l : layers) {
        names.push_back(l.view_layer);
        std::vector<std::string> inputs;
        for (const auto& [buffer, source] : l.sources) inputs.push_back(buffer + "=" + source);
        text(layer_attribute(l.view_layer, "inputs"), join(inputs, "; "));
        text(layer_attribute(l.view_layer, "features"), join(l.report.features, ", "));
    }
    text("sspc:view_layers", join(names, ", "));
}

}  // namespace sspc::file_route
