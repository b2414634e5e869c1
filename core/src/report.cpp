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

const char* flag(bool b) { return b ? "true" : "false"; }

std::string numbers(const std::vector<double>& list) {
    std::string j = "[";
    for (size_t i = 0; i < list.size(); ++i) j += (i ? ", " : "") + number(list[i]);
    return j + "]";
}

std::string names(const std::vector<std::string>& list) {
    std::string j = "[";
    for (size_t i = 0; i < list.size(); ++i) j += (i ? ", " : "") + quoted(list[i]);
    return j + "]";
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
         ", \"deterministic\": " + (o.deterministic ? "true" : "false") +
         ", \"use_albedo\": " + flag(o.use_albedo) + ", \"use_normal\": " + flag(o.use_normal) +
         ", \"use_visibility\": " + flag(o.use_visibility) +
         ", \"use_depth\": " + flag(o.use_depth) + ", \"held_out\": " + flag(o.held_out) +
         ", \"early_stopping_patience\": " + std::to_string(o.early_stopping_patience) +
         ", \"safety_net\": " + flag(o.safety_net) +
         ", \"safety_tile\": " + std::to_string(o.safety_tile) +
         ", \"auto_select\": " + flag(o.auto_select) + ", \"refit\": " + flag(o.refit) +
         ", \"time_budget\": " + number(o.time_budget) + "},\n";
    j += "  \"features\": " + names(features) + ",\n  \"timings\": {";
    for (size_t i = 0; i < timings.size(); ++i)
        j += (i ? ", " : "") + quoted(timings[i].first) + ": " + number(timings[i].second);
    j += "},\n  \"total_seconds\": " + number(total_seconds) + ",\n";
    j += "  \"loss_per_epoch\": " + numbers(loss_per_epoch);
    j += ",\n  \"warmup_loss\": " + number(warmup_loss) + ",\n";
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
    j += "],\n";
    const ErrorEstimates& e = estimates;
    j += std::string(
             "  \"estimates\": {\"what\": \"reference-free estimated relMSE of half-budget images "
             "(each half against the other half's noisy image)\", \"valid\": ") +
         flag(e.valid) + ", \"noisy\": " + number(e.noisy) +
         ", \"denoised\": " + number(e.denoised) + ", \"corrected\": " + number(e.corrected) +
         ", \"output\": " + number(e.output) + ", \"held_out\": " + flag(e.held_out) + "},\n";
    j += "  \"safety_net\": {\"tiles\": " + std::to_string(safety_net_tiles) +
         ", \"corrected\": " + std::to_string(safety_net_corrected) +
         ", \"denoised\": " + std::to_string(safety_net_denoised) +
         ", \"mean_weight\": " + number(safety_net_weight) + "},\n";
    j += "  \"selection\": " + quoted(selection) + ",\n";
    j += "  \"candidates\": [";
    for (size_t i = 0; i < candidates.size(); ++i) {
        const CandidateModel& c = candidates[i];
        j += std::string(i ? ",\n    " : "\n    ") + "{\"model\": " + quoted(c.model) +
             ", \"window\": " + std::to_string(c.window) +
             ", \"hidden_layers\": " + std::to_string(c.hidden_layers) +
             ", \"hidden_width\": " + std::to_string(c.hidden_width) +
             ", \"features\": " + names(c.features) +
             ", \"epochs_run\": " + std::to_string(c.epochs_run) +
             ", \"estimate\": " + number(c.estimate) +
             ", \"estimate_per_epoch\": " + numbers(c.estimate_per_epoch) +
             ", \"seconds\": " + number(c.seconds) + ", \"verdict\": " + quoted(c.verdict) + "}";
    }
    j += "]\n}\n";
    return j;
}

}  // namespace sspc
