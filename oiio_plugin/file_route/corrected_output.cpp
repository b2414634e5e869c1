// SPDX-License-Identifier: GPL-3.0-or-later
#include "corrected_output.hpp"

#include "sspc/oiio/blender_passes.hpp"
#include "sspc/oiio/float_planes.hpp"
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
    if (!oiio::pass_channels(base.spec, kept).empty())
        return std::string(filename) + ": already has a pass '" + kept +
               "'; --replace-combined would overwrite it";
    return {};
}

bool add_corrected_passes(NativeImage& base, const std::vector<LayerOutcome>& layers,
                          bool replace_combined, std::string& error) {
    static const char* const kSuffix[] = {"R", "G", "B", "A"};
    for (const LayerOutcome& layer : layers) {
        const int channels = layer.corrected.nchannels();
        std::vector<int> all;
        for (int c = 0; c < channels && c < 4; ++c) all.push_back(c);
        oiio::FloatPlanes values;
        if (!oiio::read_float_planes(layer.corrected, all, values, error)) {
            error = "the corrected image of '" + layer.view_layer + "': " + error;
            return false;
        }
        if (values.width * values.height != int(base.pixel_count())) {
            error = "the corrected image of '" + layer.view_layer + "' has the wrong size";
            return false;
        }
        const size_t plane = base.pixel_count();
        const std::string pass = sspc_pass_name(layer.view_layer);
        for (int c = 0; c < values.channels; ++c) {
            OIIO::TypeDesc format = OIIO::TypeFloat;
            if (!layer.noisy_pass_in_base.empty()) {
                const int noisy = base.find_channel(layer.noisy_pass_in_base + "." + kSuffix[c]);
                if (noisy >= 0) format = base.channel_format(noisy);
            }
            base.set_channel(pass + "." + kSuffix[c], format, values.data.data() + c * plane);
        }
        if (!replace_combined) continue;
        const std::string combined = in_layer(layer.view_layer, "Combined");
        const std::string kept = kept_combined_pass(layer.view_layer, layer.noisy_pass_in_base);
        for (int c : oiio::pass_channels(base.spec, combined))
            base.copy_channel(
                c,
                kept + "." + oiio::split_channel_name(base.spec.channelnames[size_t(c)]).channel);
        for (int c = 0; c < 3; ++c) {
            const int target = base.find_channel(combined + "." + kSuffix[c]);
            if (target < 0) {
                error = "no channel '" + combined + "." + kSuffix[c] + "' to replace";
                return false;
            }
            base.set_channel(combined + "." + kSuffix[c], base.channel_format(target),
                             values.data.data() + c * plane);
        }
    }
    return true;
}

void add_sspc_metadata(OIIO::ImageSpec& spec, const sspc::Options& o,
                       const std::vector<LayerOutcome>& layers, const std::string& colorspace,
                       bool replace_combined) {
    spec.attribute("sspc:version", sspc::version());
    spec.attribute("sspc:preset", o.preset);
    // One attribute per option; EXR has no 64-bit integers, so the seed is text.
    for (const sspc::OptionInfo& info : sspc::option_table()) {
        const std::string name = "sspc:" + std::string(info.name);
        const sspc::OptionValue v = sspc::get_option(o, info);
        switch (info.type) {
            case sspc::OptionType::Bool:
                spec.attribute(name, int(std::get<bool>(v)));
                break;
            case sspc::OptionType::Int:
                spec.attribute(name, int(std::get<long long>(v)));
                break;
            case sspc::OptionType::Real:
                spec.attribute(name, float(std::get<double>(v)));
                break;
            case sspc::OptionType::Seed:
            case sspc::OptionType::Setting:
                spec.attribute(name, sspc::option_value_text(v));
                break;
        }
    }
    spec.attribute("sspc:replace_combined", int(replace_combined));
    if (!colorspace.empty()) spec.attribute("sspc:colorspace", colorspace);
    std::vector<std::string> names;
    for (const LayerOutcome& l : layers) {
        names.push_back(l.view_layer);
        std::vector<std::string> inputs;
        for (const auto& [buffer, source] : l.sources) inputs.push_back(buffer + "=" + source);
        spec.attribute(layer_attribute(l.view_layer, "inputs"), join(inputs, "; "));
        spec.attribute(layer_attribute(l.view_layer, "features"), join(l.report.features, ", "));
    }
    spec.attribute("sspc:view_layers", join(names, ", "));
}

}  // namespace sspc::file_route
