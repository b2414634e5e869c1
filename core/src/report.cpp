// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/report.hpp"

#include "sspc/option_table.hpp"

namespace sspc {

Record Report::to_record() const {
    Record timing = Record::object();
    for (const auto& [stage, seconds] : timings) timing.set(stage, seconds);
    Record::List non_finite_list;
    for (const NonFiniteCount& c : non_finite)
        non_finite_list.push_back(
            Record::object().set("buffer", c.buffer).set("nan", c.nan).set("inf", c.inf));
    const ErrorEstimates& e = estimates;
    Record::List candidate_list;
    for (const CandidateModel& c : candidates)
        candidate_list.push_back(Record::object()
                                     .set("model", c.model)
                                     .set("window", c.window)
                                     .set("hidden_layers", c.hidden_layers)
                                     .set("hidden_width", c.hidden_width)
                                     .set("features", c.features)
                                     .set("epochs_run", c.epochs_run)
                                     .set("estimate", c.estimate)
                                     .set("estimate_per_epoch", c.estimate_per_epoch)
                                     .set("seconds", c.seconds)
                                     .set("verdict", c.verdict));
    return Record::object()
        .set("options", options_record(options))
        .set("features", features)
        .set("timings", timing)
        .set("total_seconds", total_seconds)
        .set("loss_per_epoch", loss_per_epoch)
        .set("warmup_loss", warmup_loss)
        .set("adam_steps", adam_steps)
        .set("learning_rate", learning_rate)
        .set("halves_difference", halves_difference)
        .set("network_parameters", network_parameters)
        .set("network_inputs", network_inputs)
        .set("network_outputs", network_outputs)
        .set("threads", threads)
        .set("simd_target", simd_target)
        .set("non_finite", non_finite_list)
        .set("estimates", Record::object()
                              .set("what",
                                   "reference-free estimated relMSE of half-budget images (each "
                                   "half against the other half's noisy image)")
                              .set("valid", e.valid)
                              .set("noisy", e.noisy)
                              .set("denoised", e.denoised)
                              .set("corrected", e.corrected)
                              .set("output", e.output)
                              .set("held_out", e.held_out))
        .set("safety_net", Record::object()
                               .set("tiles", safety_net_tiles)
                               .set("corrected", safety_net_corrected)
                               .set("denoised", safety_net_denoised)
                               .set("denoised_share", safety_net_denoised_share)
                               .set("whole_frame_denoised", safety_net_whole_frame))
        .set("warm_start_frames", warm_start_frames)
        .set("temporal_history", Record::object()
                                     .set("used", temporal_history_used)
                                     .set("share", temporal_history_share))
        .set("inference_slabs", inference_slabs)
        .set("peak_memory_bytes", peak_memory_bytes)
        .set("selection", selection)
        .set("candidates", candidate_list);
}

}  // namespace sspc
