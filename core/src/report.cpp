#include <cmath>
#include <cstdio>
#include <string>

#include "sspc/report.hpp"

namespace sspc {

namespace {

std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

std::string number(double v) {
    if (!std::isfinite(v)) return "null";  // JSON has no NaN or Inf
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

}  // namespace

std::string Report::to_json() const {
    const Options& o = options;
    std::string j = "{\n";
    j += "  \"options\": {\"preset\": " + quoted(o.preset) + ", \"setting\": \"" +
         setting_name(o.setting) + "\", \"window\": " + std::to_string(o.window) +
         ", \"epochs\": " + std::to_string(o.epochs) +
         ", \"patch_size\": " + std::to_string(o.patch_size) +
         ", \"patch_stride\": " + std::to_string(o.patch_stride) +
         ", \"batch_size\": " + std::to_string(o.batch_size) +
         ", \"hidden_layers\": " + std::to_string(o.hidden_layers) +
         ", \"hidden_width\": " + std::to_string(o.hidden_width) +
         ", \"warmup_step\": " + (o.warmup_step ? "true" : "false") +
         ", \"learning_rate_scale\": " + number(o.learning_rate_scale) +
         ", \"seed\": " + std::to_string(o.seed) + ", \"threads\": " + std::to_string(o.threads) +
         ", \"deterministic\": " + (o.deterministic ? "true" : "false") + "},\n";
    j += "  \"features\": [";
    for (size_t i = 0; i < features.size(); ++i) j += (i ? ", " : "") + quoted(features[i]);
    j += "],\n  \"timings\": {";
    for (size_t i = 0; i < timings.size(); ++i)
        j += (i ? ", " : "") + quoted(timings[i].first) + ": " + number(timings[i].second);
    j += "},\n  \"total_seconds\": " + number(total_seconds) + ",\n";
    j += "  \"loss_per_epoch\": [";
    for (size_t i = 0; i < loss_per_epoch.size(); ++i)
        j += (i ? ", " : "") + number(loss_per_epoch[i]);
    j += "],\n  \"warmup_loss\": " + number(warmup_loss) + ",\n";
    j += "  \"adam_steps\": " + std::to_string(adam_steps) + ",\n";
    j += "  \"learning_rate\": " + number(learning_rate) + ",\n";
    j += "  \"network_parameters\": " + std::to_string(network_parameters) + ",\n";
    j += "  \"network_inputs\": " + std::to_string(network_inputs) + ",\n";
    j += "  \"network_outputs\": " + std::to_string(network_outputs) + ",\n";
    j += "  \"threads\": " + std::to_string(threads) + ",\n";
    j += "  \"simd_target\": " + quoted(simd_target) + ",\n";
    j += "  \"non_finite\": [";
    for (size_t i = 0; i < non_finite.size(); ++i)
        j += std::string(i ? ", " : "") + "{\"buffer\": " + quoted(non_finite[i].buffer) +
             ", \"nan\": " + std::to_string(non_finite[i].nan) +
             ", \"inf\": " + std::to_string(non_finite[i].inf) + "}";
    j += "]\n}\n";
    return j;
}

}  // namespace sspc
