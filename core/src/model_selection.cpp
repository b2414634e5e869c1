#include "model_selection.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace sspc {

namespace {

// The search, greedy and in a fixed order so that a frame always gets the same answer:
// the preset's model first, then a smaller window, then each feature left out in turn,
// then a shallower network; a change is kept when it lowers the held-out estimate.
// The candidates are those the trade study (benchmarks/RESULTS.md) found to matter.
constexpr int kSmallWindow = 7;
constexpr int kShallowLayers = 4;

enum class Change { None, Window, DropVisibility, DropNormal, DropAlbedo, Shallow };

// The candidate `change` makes from `base`, or false when it does not apply.
bool apply(Change change, const Model& base, Model& out) {
    out = base;
    switch (change) {
        case Change::None:
            return true;
        case Change::Window:
            out.window = kSmallWindow;
            return base.window > kSmallWindow;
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

const Change kOrder[] = {Change::None,       Change::Window,     Change::DropVisibility,
                         Change::DropNormal, Change::DropAlbedo, Change::Shallow};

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

}  // namespace

int selection_ticks(const Options& options, const Features& given, int width, int height) {
    (void)given;
    return int(std::size(kOrder)) * training_ticks(options, width, height);
}

bool select_model(TrainedModel& best, std::vector<CandidateModel>& candidates, std::string& why,
                  const Frame& frame, const Features& given, const Options& options,
                  Clock::time_point started, StageTimer& timer, const TickFn& tick) {
    Model base;
    base.window = options.window;
    base.hidden_layers = options.hidden_layers;
    base.hidden_width = options.hidden_width;
    base.features = given;
    bool have_best = false;
    size_t chosen = candidates.size();
    double last_seconds = 0.0;
    for (Change change : kOrder) {
        Model model;
        if (!apply(change, have_best ? best.model : base, model)) continue;
        CandidateModel entry = describe(model);
        const double elapsed = std::chrono::duration<double>(Clock::now() - started).count();
        // The next candidate costs about what the last one did.
        if (have_best && options.time_budget > 0.0 &&
            elapsed + last_seconds > options.time_budget) {
            entry.verdict = "skipped: time budget";  // nothing trained, estimate 0
            candidates.push_back(entry);
            continue;
        }
        TrainedModel trained;
        if (!train_model(trained, frame, model, options, timer, tick)) return false;
        last_seconds = trained.seconds;
        entry.epochs_run = trained.epochs_run;
        entry.estimate = trained.estimate;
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
    return true;
}

}  // namespace sspc
