// SPDX-License-Identifier: GPL-3.0-or-later
#include "model_selection.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "patch_grid.hpp"

namespace sspc {

namespace {

// The search, greedy and in a fixed order so that a frame always gets the same answer:
// the preset's model first, then a smaller window or, when that did not help, the paper's
// wider one, then each feature left out in turn, then a shallower network; a change is kept
// when it lowers the held-out estimate. The candidates are those the trade study
// (benchmarks/RESULTS.md) found to matter.
constexpr int kSmallWindow = 7;
constexpr int kWideWindow = 19;
constexpr int kShallowLayers = 4;
// A refit whose estimate on the held-out tiles exceeds the chosen network's by this factor
// failed. Not 1: that network's figure is the minimum over its epochs (biased low) and
// estimates are noisy; the factor lies between what good and failed refits gave (RESULTS.md,
// "Figures behind constants of the code").
constexpr double kRefitFailure = 1.5;
constexpr int kRefitAttempts = 2;

enum class Change { None, Window, WideWindow, DropVisibility, DropNormal, DropAlbedo, Shallow };

// The candidate `change` makes from `base`, or false when it does not apply.
bool apply(Change change, const Model& base, Model& out) {
    out = base;
    switch (change) {
        case Change::None:
            return true;
        case Change::Window:
            out.window = kSmallWindow;
            return base.window > kSmallWindow;
        case Change::WideWindow:  // only while the smaller window was not adopted
            out.window = kWideWindow;
            return base.window > kSmallWindow && base.window < kWideWindow;
        case Change::DropVisibility:
            out.features.visibility = false;
            return base.features.visibility;
        case Change::DropNormal:
            out.features.normal = false;
            return base.features.normal;
        case Change::DropAlbedo:
            out.features.albedo = false;
            return base.features.albedo;
        case Change::Shallow:
            out.hidden_layers = kShallowLayers;
            return base.hidden_layers > kShallowLayers;
    }
    return false;
}

const Change kOrder[] = {Change::None,           Change::Window,     Change::WideWindow,
                         Change::DropVisibility, Change::DropNormal, Change::DropAlbedo,
                         Change::Shallow};

CandidateModel describe(const Model& m) {
    CandidateModel c;
    c.model = m.describe();
    c.window = m.window, c.hidden_layers = m.hidden_layers, c.hidden_width = m.hidden_width;
    c.features = m.features.names();
    return c;
}

std::string percent(double better, double worse) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * (worse - better) / std::abs(worse));
    return buf;
}

// The refit: the chosen model trained in sample on every tile of the held-out grid, for
// every epoch (there is no held-out fold left to stop it early); each further attempt
// doubles the batch.
Options refit_options(const Options& options, int attempt) {
    Options o = options;
    o.held_out = false, o.early_stopping_patience = 0, o.patch_stride = o.patch_size;
    o.batch_size <<= attempt;
    return o;
}

}  // namespace

int largest_window(const Options& options) {
    return options.auto_select ? std::max(options.window, kWideWindow) : options.window;
}

int selection_units(const Options& options, int width, int height) {
    // Every candidate's first network, then the refit's attempts and (when they fail, or
    // without a refit) the chosen model's other networks.
    const int per_network = network_units(options, width, height);
    const int networks = training_units(options, width, height) / per_network;
    int refit = 0;
    for (int attempt = 0; options.refit && attempt < kRefitAttempts; ++attempt)
        refit += training_units(refit_options(options, attempt), width, height);
    return int(std::size(kOrder)) * per_network + refit + (networks - 1) * per_network;
}

bool select_model(TrainedModel& best, std::vector<CandidateModel>& candidates, std::string& why,
                  const Frame& frame, const Features& given, const Options& options,
                  Clock::time_point started, StageTimer& timer, RunProgress& progress) {
    const Model base = options_model(options, given);
    bool have_best = false;
    size_t chosen = candidates.size();
    double last_seconds = 0.0;
    // Candidates are compared by their first network alone, on the fold it predicts (the
    // same pixels for all): half the training per candidate, and the comparison is as fair.
    // Then the chosen model is refitted on every tile (options.refit) or trains its second
    // network, so that every pixel is corrected.
    for (Change change : kOrder) {
        Model model;
        if (!apply(change, have_best ? best.model : base, model)) continue;
        CandidateModel entry = describe(model);
        const double elapsed = std::chrono::duration<double>(Clock::now() - started).count();
        // The next candidate costs about what the last one did; what follows the search
        // about what the best one did per network (the refit trains on twice its tiles).
        const double finish = best.seconds * (options.refit ? 2 : best.networks() - 1);
        if (have_best && options.time_budget > 0.0 &&
            elapsed + last_seconds + finish > options.time_budget) {
            entry.verdict = "skipped: time budget";  // nothing trained, estimate 0
            candidates.push_back(entry);
            continue;
        }
        TrainedModel trained;
        start_model(trained, frame, model, options);
        if (!train_network(trained, frame, options, timer, progress)) return false;
        last_seconds = trained.seconds;
        entry.epochs_run = trained.epochs_run;
        entry.estimate = trained.estimate;
        entry.estimate_per_epoch = trained.estimate_per_epoch;
        entry.seconds = trained.seconds;
        if (!have_best || trained.estimate < best.estimate) {
            entry.verdict = have_best ? "adopted: " + percent(trained.estimate, best.estimate) +
                                            " below the best so far"
                                      : "adopted: the starting point";
            chosen = candidates.size();
            best = std::move(trained);
            have_best = true;
        } else {
            entry.verdict =
                "rejected: " + percent(best.estimate, trained.estimate) + " above the best so far";
        }
        candidates.push_back(entry);
    }
    candidates[chosen].verdict = "chosen";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", best.estimate);
    int trained = 0;
    for (const CandidateModel& c : candidates) trained += c.verdict.rfind("skipped", 0) != 0;
    why = best.model.describe() + ": the lowest held-out estimated relMSE (" + buf + ") of " +
          std::to_string(trained) + " trained candidates";
    if (options.refit && best.held_out) {  // (a frame of one tile trained in sample already)
        // Trained on every tile, the refit should do about as well on the chosen network's
        // held-out tiles as that network did without seeing them. Where it does far worse,
        // its training went wrong: on a firefly-laden frame (RESULTS.md) the loss stalled
        // with batches of 4 and trained with 8, whose steps are half as noisy. When both
        // fail, the held-out networks are the safer correction.
        const size_t tiles =
            patch_grid(frame.width, frame.height, options.patch_size, options.patch_size).size();
        for (int attempt = 0; attempt < kRefitAttempts; ++attempt) {
            const Options o = refit_options(options, attempt);
            if (attempt > 0 && size_t(o.batch_size / 2) >= tiles) break;  // the same batches
            TrainedModel refit;
            if (!train_model(refit, frame, best.model, o, timer, progress)) return false;
            const double there =
                estimate_over(refit.corrected_a, refit.corrected_b, frame, best.predicted);
            std::snprintf(buf, sizeof buf, "%.4g", there);
            const std::string batches = "batches of " + std::to_string(o.batch_size);
            if (there <= kRefitFailure * best.estimate) {
                why += attempt == 0 ? ", then refitted on every tile"
                                    : ", so it was refitted with " + batches;
                best = std::move(refit);
                return true;
            }
            why += attempt == 0 ? "; refitted on every tile with " + batches +
                                      ", it did far worse there (" + buf + ")"
                                : ", with " + batches + " too (" + buf + ")";
        }
        why += ", so the held-out networks correct the frame";
    }
    while (best.networks_trained < best.networks()) {
        if (!train_network(best, frame, options, timer, progress)) return false;
        candidates[chosen].epochs_run = best.epochs_run;
        candidates[chosen].seconds = best.seconds;
    }
    return true;
}

}  // namespace sspc
