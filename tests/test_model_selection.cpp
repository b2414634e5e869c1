// SPDX-License-Identifier: GPL-3.0-or-later
// Held-out training, the safety net and the `auto` preset through sspc::correct().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "error_estimate.hpp"
#include "known_frame.hpp"

namespace sspc::testing {
namespace {

// Held-out training on 32^2 tiles of a small frame, a few epochs: well under a second.
Options held_out_options() {
    Options o;
    o.held_out = true;
    o.patch_size = 32;
    o.batch_size = 4;
    o.epochs = 4;
    o.window = 7;
    o.hidden_layers = 2;
    o.hidden_width = 8;
    o.warmup_step = false;
    return o;
}

struct Outcome {
    Status status;
    Report report;
    std::vector<float> out, half_a, half_b;
};

Outcome run(const KnownFrame& f, const Options& o) {
    Outcome r;
    const size_t n = 3 * size_t(f.width) * f.height;
    r.out.assign(n, 0.0f), r.half_a.assign(n, 0.0f), r.half_b.assign(n, 0.0f);
    ExtraOutputs extra;
    extra.corrected_a = MutableImageView::interleaved(r.half_a.data(), f.width, f.height, 3);
    extra.corrected_b = MutableImageView::interleaved(r.half_b.data(), f.width, f.height, 3);
    r.status = correct(MutableImageView::interleaved(r.out.data(), f.width, f.height, 3),
                       f.inputs(), o, &r.report, {}, extra);
    return r;
}

TEST(HeldOut, EstimateOfTheCorrectedHalvesMatchesTheirTrueError) {
    const KnownFrame f(128, 128, 0.5f, 21);
    const Outcome r = run(f, held_out_options());
    ASSERT_TRUE(r.status) << r.status.message;
    const ErrorEstimates& e = r.report.estimates;
    ASSERT_TRUE(e.valid);
    EXPECT_TRUE(e.held_out);
    // Held out, the corrected halves are scored on pixels their network never trained on,
    // so the estimate matches its target (the relMSE with the denoised images standing in
    // for the truth in the denominator) as well as it does for images of one half.
    const Halves h(f);
    const size_t n = size_t(f.width) * f.height;
    std::vector<float> ea(n), eb(n), both(n), expected(n);
    estimate_error(ea.data(), planar(r.half_a).data(), h.a, h.b, h.relative);
    estimate_error(eb.data(), planar(r.half_b).data(), h.b, h.a, h.relative);
    const std::vector<float> ta = expected_error(r.half_a, f), tb = expected_error(r.half_b, f);
    for (size_t i = 0; i < n; ++i)
        both[i] = 0.5f * (ea[i] + eb[i]), expected[i] = 0.5f * (ta[i] + tb[i]);
    const Comparison c = compare(both, expected);
    EXPECT_NEAR(c.estimate, e.corrected, 1e-6 * e.corrected);  // the report's figure
    RecordProperty("estimate", std::to_string(c.estimate));
    RecordProperty("target", std::to_string(c.expected));
    EXPECT_LT(std::abs(c.estimate - c.expected), 4.0 * c.standard_error)
        << "estimate " << c.estimate << ", target " << c.expected << ", standard error "
        << c.standard_error;
    // Ranking: the estimates order the three images as their true relMSE do.
    const double truth = 0.5 * (f.relmse_of(r.half_a) + f.relmse_of(r.half_b));
    const double noisy_truth = 0.5 * (f.relmse_of(f.noisy[0]) + f.relmse_of(f.noisy[1]));
    const double denoised_truth = 0.5 * (f.relmse_of(f.denoised[0]) + f.relmse_of(f.denoised[1]));
    EXPECT_EQ(e.noisy < e.denoised, noisy_truth < denoised_truth);
    EXPECT_EQ(e.corrected < e.denoised, truth < denoised_truth);
    EXPECT_DOUBLE_EQ(e.output, e.corrected);  // no safety net
}

TEST(HeldOut, WithoutItTheEstimateIsFlaggedInSample) {
    const KnownFrame f(64, 64, 0.5f, 22);
    Options o = held_out_options();
    o.held_out = false;
    o.patch_stride = 16;
    const Outcome r = run(f, o);
    ASSERT_TRUE(r.status) << r.status.message;
    EXPECT_TRUE(r.report.estimates.valid);
    EXPECT_FALSE(r.report.estimates.held_out);
    const Record report = r.report.to_record();
    ASSERT_NE(report.find("estimates"), nullptr);
    EXPECT_EQ(*report.find("estimates")->find("held_out"), Record(false));
}

TEST(HeldOut, AFrameOfOneTileFallsBackToInSampleTraining) {
    const KnownFrame f(20, 20, 0.5f, 23);  // one 32^2 tile: nothing to hold out
    const Outcome r = run(f, held_out_options());
    ASSERT_TRUE(r.status) << r.status.message;
    EXPECT_FALSE(r.report.estimates.held_out);
    for (float v : r.out) ASSERT_TRUE(std::isfinite(v));
}

TEST(HeldOut, EarlyStoppingKeepsTheBestEpochAndStopsSooner) {
    const KnownFrame f(96, 96, 0.5f, 24);
    Options o = held_out_options();
    o.epochs = 40;
    o.early_stopping_patience = 2;
    const Outcome r = run(f, o);
    ASSERT_TRUE(r.status) << r.status.message;
    // Two networks, each evaluated after every epoch it ran.
    EXPECT_LT(r.report.loss_per_epoch.size(), size_t(40));
    EXPECT_TRUE(std::isfinite(r.report.estimates.corrected));
}

TEST(HeldOut, EarlyStoppingWithoutHeldOutIsRejected) {
    const KnownFrame f(32, 32, 0.5f, 25);
    Options o = held_out_options();
    o.held_out = false;
    o.early_stopping_patience = 3;
    const Outcome r = run(f, o);
    EXPECT_EQ(r.status.code, Status::Code::InvalidArgument);
    EXPECT_NE(r.status.message.find("early_stopping_patience"), std::string::npos);
}

TEST(SafetyNetOption, OutputIsNeverEstimatedWorseThanTheDenoisedImage) {
    // A frame where the denoiser is good (low noise, blur only at edges): the correction
    // has little to win and the safety net must not lose anything by the estimate.
    const KnownFrame f(96, 96, 0.2f, 26);
    Options o = held_out_options();
    o.safety_net = true;
    o.safety_tile = 16;
    const Outcome r = run(f, o);
    ASSERT_TRUE(r.status) << r.status.message;
    const Report& rep = r.report;
    EXPECT_EQ(rep.safety_net_tiles, 36);
    EXPECT_LE(rep.estimates.output, rep.estimates.denoised + 1e-9);
    EXPECT_LE(rep.estimates.output, rep.estimates.corrected + 1e-9);
    EXPECT_GE(rep.safety_net_denoised_share, 0.0);
    EXPECT_LE(rep.safety_net_denoised_share, 1.0);
}

TEST(Features, LeavingOutAFeatureShrinksTheModel) {
    const KnownFrame f(64, 64, 0.5f, 27);
    Options o = held_out_options();
    o.use_albedo = false;
    const Outcome r = run(f, o);
    ASSERT_TRUE(r.status) << r.status.message;
    EXPECT_EQ(r.report.features, std::vector<std::string>{"normal"});
    EXPECT_EQ(r.report.network_inputs, 3 + 3 + 3);           // y, normal, z
    EXPECT_EQ(r.report.network_outputs, 3 + 3 + 1 + 2 + 1);  // slopes z, n; bands n, y, z; tau
}

Options quick_auto() {
    Options o = *preset("auto");
    o.patch_size = 32;
    o.epochs = 2;
    o.early_stopping_patience = 1;
    o.hidden_width = 8;
    return o;
}

TEST(AutoPreset, ChoosesTheCandidateWithTheLowestHeldOutEstimate) {
    const KnownFrame f(64, 64, 0.5f, 28);
    const Outcome r = run(f, quick_auto());
    ASSERT_TRUE(r.status) << r.status.message;
    const Report& rep = r.report;
    ASSERT_GE(rep.candidates.size(), size_t(3));
    int chosen = 0;
    double lowest = 1e300;
    const CandidateModel* best = nullptr;
    for (const CandidateModel& c : rep.candidates) {
        chosen += c.verdict == "chosen";
        if (c.verdict.rfind("skipped", 0) == 0) continue;
        EXPECT_GT(c.epochs_run, 0) << c.model;
        if (c.estimate < lowest) lowest = c.estimate, best = &c;
    }
    ASSERT_EQ(chosen, 1);
    ASSERT_NE(best, nullptr);
    EXPECT_EQ(best->verdict, "chosen");
    EXPECT_EQ(rep.features, best->features);
    EXPECT_EQ(rep.options.window, best->window);
    EXPECT_EQ(rep.options.hidden_layers, best->hidden_layers);
    EXPECT_EQ(best->estimate_per_epoch.size(), size_t(best->epochs_run));
    EXPECT_DOUBLE_EQ(best->estimate, *std::min_element(best->estimate_per_epoch.begin(),
                                                       best->estimate_per_epoch.end()));
    EXPECT_NE(rep.selection.find(best->model), std::string::npos) << rep.selection;
    EXPECT_NE(rep.selection.find("refitted on every tile"), std::string::npos) << rep.selection;
    EXPECT_FALSE(rep.estimates.held_out);  // the refit's estimates are in sample
    EXPECT_LE(rep.estimates.output, rep.estimates.denoised + 1e-9);  // safety net on in auto
}

// The fixed-model options that train what auto chose in `rep` as `base` says.
Options chosen_model(Options base, const Report& rep) {
    base.auto_select = false, base.refit = false;
    base.window = rep.options.window;
    base.hidden_layers = rep.options.hidden_layers;
    base.use_albedo = rep.options.use_albedo;
    base.use_normal = rep.options.use_normal;
    base.use_visibility = rep.options.use_visibility;
    return base;
}

TEST(AutoPreset, RefitsTheChosenModelInSampleOnEveryTile) {
    const KnownFrame f(64, 64, 0.5f, 31);
    const Outcome chosen = run(f, quick_auto());
    ASSERT_TRUE(chosen.status) << chosen.status.message;
    Options fixed = chosen_model(quick_auto(), chosen.report);
    fixed.held_out = false, fixed.early_stopping_patience = 0;
    fixed.patch_stride = fixed.patch_size;
    const Outcome refit = run(f, fixed);
    ASSERT_TRUE(refit.status) << refit.status.message;
    EXPECT_EQ(chosen.out, refit.out);
    EXPECT_EQ(chosen.report.loss_per_epoch, refit.report.loss_per_epoch);
}

TEST(AutoPreset, WithoutRefitTheHeldOutNetworksOfTheChosenModelCorrectTheFrame) {
    // The search trains only each candidate's first network; the chosen one's second
    // network then trains as it would have from the start.
    const KnownFrame f(64, 64, 0.5f, 32);
    Options o = quick_auto();
    o.refit = false;
    const Outcome chosen = run(f, o);
    ASSERT_TRUE(chosen.status) << chosen.status.message;
    EXPECT_TRUE(chosen.report.estimates.held_out);
    EXPECT_EQ(chosen.report.selection.find("refitted"), std::string::npos);
    const Outcome fixed = run(f, chosen_model(o, chosen.report));
    ASSERT_TRUE(fixed.status) << fixed.status.message;
    EXPECT_EQ(chosen.out, fixed.out);
    EXPECT_DOUBLE_EQ(chosen.report.estimates.corrected, fixed.report.estimates.corrected);
}

TEST(AutoPreset, ARefitThatDoesWorseOnTheHeldOutTilesGivesWayToTheHeldOutNetworks) {
    // A learning rate far too high: the refit's 20 epochs end far from where the held-out
    // network's best epoch was, which the check catches, with either batch.
    const KnownFrame f(128, 128, 0.5f, 37);  // 16 tiles: batches of 4 and of 8 differ
    Options o = quick_auto();
    o.epochs = 20;
    o.learning_rate_scale = 1000.0f;
    const Outcome r = run(f, o);
    ASSERT_TRUE(r.status) << r.status.message;
    // Both attempts, batches of 4 and of 8, fail.
    ASSERT_NE(r.report.selection.find("with batches of 8 too"), std::string::npos)
        << r.report.selection;
    ASSERT_NE(r.report.selection.find("so the held-out networks correct the frame"),
              std::string::npos)
        << r.report.selection;
    EXPECT_TRUE(r.report.estimates.held_out);
    o.refit = false;
    const Outcome held_out = run(f, o);
    ASSERT_TRUE(held_out.status) << held_out.status.message;
    EXPECT_EQ(r.out, held_out.out);
}

TEST(AutoPreset, ARefitIsNotRetriedWithBatchesThatHoldTheSameTiles) {
    const KnownFrame f(64, 64, 0.5f, 37);  // 4 tiles: one batch of 4 holds them all
    Options o = quick_auto();
    o.epochs = 20;
    o.learning_rate_scale = 1000.0f;
    const Outcome r = run(f, o);
    ASSERT_TRUE(r.status) << r.status.message;
    const std::string& why = r.report.selection;
    EXPECT_NE(why.find("with batches of 4, it did far worse there"), std::string::npos) << why;
    EXPECT_EQ(why.find("batches of 8"), std::string::npos) << why;
    EXPECT_NE(why.find("so the held-out networks correct the frame"), std::string::npos) << why;
}

TEST(AutoPreset, TriesThePapersWindowOnlyWhenTheSmallerOneLoses) {
    // The frame is extended for window 19 too (a window reading past it is an error).
    int wide_tried = 0;
    for (unsigned seed : {33u, 34u, 35u}) {
        const KnownFrame f(64, 64, 0.5f, seed);
        const Outcome r = run(f, quick_auto());
        ASSERT_TRUE(r.status) << r.status.message;
        const std::vector<CandidateModel>& c = r.report.candidates;
        ASSERT_GE(c.size(), size_t(3));
        EXPECT_EQ(c[0].window, 13);
        EXPECT_EQ(c[1].window, 7);
        const bool small_lost = c[1].verdict.rfind("rejected", 0) == 0;
        EXPECT_EQ(c[2].window, small_lost ? 19 : 7) << c[1].verdict;
        wide_tried += small_lost;
    }
    EXPECT_GT(wide_tried, 0) << "no frame exercised the wide window; pick other seeds";
}

TEST(AutoPreset, RefitNeedsAutoSelect) {
    const KnownFrame f(32, 32, 0.5f, 36);
    Options o = held_out_options();
    o.refit = true;
    const Outcome r = run(f, o);
    EXPECT_EQ(r.status.code, Status::Code::InvalidArgument);
    EXPECT_NE(r.status.message.find("refit needs auto_select"), std::string::npos);
}

TEST(AutoPreset, ATimeBudgetSkipsTheCandidatesThatDoNotFit) {
    const KnownFrame f(64, 64, 0.5f, 29);
    Options o = quick_auto();
    o.time_budget = 1e-6;  // only the first candidate, which always runs
    const Outcome r = run(f, o);
    ASSERT_TRUE(r.status) << r.status.message;
    ASSERT_GE(r.report.candidates.size(), size_t(2));
    EXPECT_EQ(r.report.candidates[0].verdict, "chosen");
    for (size_t i = 1; i < r.report.candidates.size(); ++i)
        EXPECT_EQ(r.report.candidates[i].verdict, "skipped: time budget");
}

TEST(AutoPreset, IsDeterministic) {
    const KnownFrame f(48, 48, 0.5f, 30);
    const Outcome first = run(f, quick_auto()), second = run(f, quick_auto());
    ASSERT_TRUE(first.status && second.status);
    EXPECT_EQ(first.out, second.out);
}

}  // namespace
}  // namespace sspc::testing
