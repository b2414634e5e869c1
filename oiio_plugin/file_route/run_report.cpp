// SPDX-License-Identifier: GPL-3.0-or-later
#include "run_report.hpp"

#include "sspc/sspc.hpp"

namespace sspc::file_route {

sspc::Record run_report(const std::string& output, const std::vector<LayerOutcome>& layers) {
    sspc::Record::List view_layers;
    for (const LayerOutcome& l : layers) {
        sspc::Record inputs = sspc::Record::object();
        for (const auto& [buffer, source] : l.sources) inputs.set(buffer, source);
        sspc::Record layer = l.report.to_record();
        layer.set("view_layer", l.view_layer).set("inputs", inputs);
        if (l.metrics) layer.set("metrics", metrics_record(*l.metrics));
        view_layers.push_back(std::move(layer));
    }
    return sspc::Record::object()
        .set("sspc_version", sspc::version())
        .set("output", output)
        .set("view_layers", view_layers);
}

bool write_text_file(CheckedOutputProxy& file, const std::string& path, const std::string& text,
                     std::string& error) {
    if (file.write(text.data(), text.size()) != text.size()) {
        const std::string why = file.error();
        error = path + ": cannot write: " + (why.empty() ? "short write" : why);
        return false;
    }
    return true;
}

}  // namespace sspc::file_route
