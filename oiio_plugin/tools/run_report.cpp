#include "run_report.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "json_text.hpp"
#include "sspc/sspc.hpp"

namespace sspc::cli {

namespace {

// Adds `members` (",\n  \"key\": value" text) as the last members of the JSON object `object`.
std::string with_members(std::string object, const std::string& members) {
    const size_t close = object.rfind('}');
    if (close == std::string::npos) return object;
    size_t end = close;
    while (end > 0 && (object[end - 1] == '\n' || object[end - 1] == ' ')) --end;
    object.replace(end, close - end, members + "\n");
    while (!object.empty() && object.back() == '\n') object.pop_back();
    return object;
}

std::string indented(const std::string& text, const std::string& prefix) {
    std::string out;
    for (char c : text) {
        out += c;
        if (c == '\n') out += prefix;
    }
    return out;
}

}  // namespace

std::string run_report_json(const std::string& output, const std::vector<LayerOutcome>& layers) {
    std::string j = "{\n  \"sspc_version\": " + json_string(sspc::version()) +
                    ",\n  \"output\": " + json_string(output) + ",\n  \"view_layers\": [";
    for (size_t i = 0; i < layers.size(); ++i) {
        const LayerOutcome& l = layers[i];
        std::string members =
            ",\n  \"view_layer\": " + json_string(l.view_layer) + ",\n  \"inputs\": {";
        for (size_t s = 0; s < l.sources.size(); ++s)
            members += (s ? ", " : "") + json_string(l.sources[s].first) + ": " +
                       json_string(l.sources[s].second);
        members += "}";
        if (l.metrics) members += ",\n  \"metrics\": " + metrics_json(*l.metrics);
        j += (i ? ",\n    " : "\n    ") +
             indented(with_members(l.report.to_json(), members), "    ");
    }
    j += "\n  ]\n}\n";
    return j;
}

bool write_text_file(OIIO::Filesystem::IOProxy& file, const std::string& path,
                     const std::string& text, std::string& error) {
    if (file.write(text.data(), text.size()) != text.size()) {
        const std::string why = file.error();
        error = path + ": cannot write: " + (why.empty() ? "short write" : why);
        return false;
    }
    return true;
}

}  // namespace sspc::cli
