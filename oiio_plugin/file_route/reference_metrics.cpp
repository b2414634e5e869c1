// SPDX-License-Identifier: GPL-3.0-or-later
#include "reference_metrics.hpp"

#include <cmath>
#include <cstdio>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/metrics.hpp"

namespace sspc::file_route {

ImageMetrics measure(const exr::FloatPlanes& image, const exr::FloatPlanes& reference) {
    const ImageView x = image.view(), ref = reference.view();
    return {sspc::relmse(x, ref), sspc::psnr(x, ref), sspc::smape(x, ref)};
}

TemporalMetrics measure_change(const LayerImages& now, const LayerImages& before, int frame,
                               int previous) {
    auto change = [&](const exr::FloatPlanes& x, const exr::FloatPlanes& x_prev) {
        return sspc::temporal_relmse(x.view(), x_prev.view(), now.reference.view(),
                                     before.reference.view());
    };
    return {now.view_layer,
            frame,
            previous,
            change(now.noisy, before.noisy),
            change(now.denoised, before.denoised),
            change(now.corrected, before.corrected)};
}

std::string temporal_line(const TemporalMetrics& m) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "%stemporal relMSE from frame %d to %d (the change vs the reference's): "
                  "noisy %.6g, denoised %.6g, corrected %.6g\n",
                  m.view_layer.empty() ? "" : (m.view_layer + ": ").c_str(), m.previous, m.frame,
                  m.noisy, m.denoised, m.corrected);
    return line;
}

sspc::Record temporal_record(const TemporalMetrics& m) {
    return sspc::Record::object()
        .set("from_frame", m.previous)
        .set("noisy", m.noisy)
        .set("denoised", m.denoised)
        .set("corrected", m.corrected);
}

std::string reference_pass(const std::vector<std::string>& channels, std::string_view filename,
                           std::string_view view_layer, std::string& error) {
    const std::string combined =
        view_layer.empty() ? std::string("Combined") : std::string(view_layer) + ".Combined";
    if (!exr::pass_channels(channels, combined).empty()) return combined;
    for (const std::string& pass : exr::pass_names(channels)) {
        bool r = false, g = false, b = false;
        for (int c : exr::pass_channels(channels, pass)) {
            const std::string ch = exr::split_channel_name(channels[size_t(c)]).channel;
            r |= ch == "R";
            g |= ch == "G";
            b |= ch == "B";
        }
        if (r && g && b) return pass;
    }
    error = std::string(filename) + ": no pass '" + combined + "' and no R, G, B channels to " +
            "compare against";
    return {};
}

std::string metrics_table(const LayerMetrics& m) {
    std::string out = (m.view_layer.empty() ? std::string() : m.view_layer + ": ") +
                      "the final images (both halves, all the samples) vs " + m.reference_file +
                      " (" + (m.reference_pass.empty() ? "R, G, B" : m.reference_pass) + "):\n";
    char line[160];
    std::snprintf(line, sizeof line, "  %-22s %12s %10s %9s\n", "", "relMSE", "PSNR", "SMAPE");
    out += line;
    const std::pair<const char*, const ImageMetrics*> rows[] = {
        {"noisy     (yA+yB)/2", &m.noisy},
        {"denoised  (zA+zB)/2", &m.denoised},
        {"corrected (sspc)", &m.corrected}};
    for (const auto& [name, v] : rows) {
        std::snprintf(line, sizeof line, "  %-22s %12.6g %7.3f dB %9.6f\n", name, v->relmse,
                      v->psnr, v->smape);
        out += line;
    }
    // Why the columns can disagree (README, "PSNR and relMSE").
    return out +
           "  (relMSE counts a dark pixel as much as a bright one; PSNR follows the "
           "brightest pixels)\n";
}

sspc::Record metrics_record(const LayerMetrics& m) {
    auto image = [](const ImageMetrics& v) {
        return sspc::Record::object()
            .set("relmse", v.relmse)
            .set("psnr", v.psnr)
            .set("smape", v.smape);
    };
    return sspc::Record::object()
        .set("reference", m.reference_file)
        .set("reference_pass", m.reference_pass)
        .set("noisy", image(m.noisy))
        .set("denoised", image(m.denoised))
        .set("corrected", image(m.corrected));
}

}  // namespace sspc::file_route
