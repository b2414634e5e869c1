// SPDX-License-Identifier: GPL-3.0-or-later
// sspc::correct(): argument checking, progress and cancellation, determinism, features.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "quick_options.hpp"
#include "random_frame.hpp"
#include "sspc/sspc.hpp"

namespace sspc::testing {
namespace {

constexpr float kSentinel = -12345.0f;

// Two random halves with every feature, and a destination prefilled with a sentinel.
struct Frame {
    RandomFrame a, b;
    std::vector<float> out;
    Inputs inputs;

    Frame(int w, int h, Features f = {true, true, true, false})
        : a(w, h, f, 1),
          b(w, h, f, 2),
          out(3 * size_t(w) * h, kSentinel),
          inputs(inputs_of(a, b)) {}
    MutableImageView dst() {
        return MutableImageView::interleaved(out.data(), a.width, a.height, 3);
    }
    bool untouched() const {
        for (float v : out)
            if (v != kSentinel) return false;
        return true;
    }
};

TEST(CorrectArguments, MissingNoisyImageIsNamed) {
    Frame f(20, 20);
    f.inputs.view(Half::B, BufferKind::Noisy) = {};
    const Status s = correct(f.dst(), f.inputs, quick_options());
    EXPECT_EQ(s.code, Status::Code::InvalidArgument);
    EXPECT_NE(s.message.find("noisy_b"), std::string::npos) << s.message;
    EXPECT_TRUE(f.untouched());
}

// The method's premise is two independent halves: the same noisy image twice (one file given
// twice, a copy, one seed rendered twice) is refused unless allowed for an experiment.
TEST(CorrectArguments, TheSameNoisyImageTwiceIsRefusedUnlessAllowed) {
    Frame f(20, 20);
    f.inputs.view(Half::B, BufferKind::Noisy) = f.inputs.view(Half::A, BufferKind::Noisy);
    const Status s = correct(f.dst(), f.inputs, quick_options());
    EXPECT_EQ(s.code, Status::Code::InvalidArgument);
    EXPECT_NE(s.message.find("noisy_a and noisy_b are the same image"), std::string::npos)
        << s.message;
    EXPECT_NE(s.message.find("allow_dependent_halves"), std::string::npos) << s.message;
    EXPECT_TRUE(f.untouched());

    Options allowed = quick_options();
    allowed.allow_dependent_halves = true;
    Report report;
    EXPECT_TRUE(correct(f.dst(), f.inputs, allowed, &report));
    EXPECT_EQ(report.halves_difference, 0.0);
}

TEST(CorrectArguments, IndependentHalvesAndABlackFrameAreAccepted) {
    Frame f(20, 20);
    Report report;
    ASSERT_TRUE(correct(f.dst(), f.inputs, quick_options(), &report));
    EXPECT_GT(report.halves_difference, 0.1);  // the frames' noise
    // A black frame's halves are alike without being dependent (a fade to black).
    std::vector<float> black(3 * 20 * 20, 0.0f);
    for (Half h : kBothHalves)
        f.inputs.view(h, BufferKind::Noisy) = ImageView::interleaved(black.data(), 20, 20, 3);
    EXPECT_TRUE(correct(f.dst(), f.inputs, quick_options(), &report));
}

TEST(CorrectArguments, MismatchedSizeNamesBothImages) {
    Frame f(20, 20);
    RandomFrame other(20, 19, {}, 3);
    f.inputs.view(Half::A, BufferKind::Denoised) = other.view(other.denoised, 3);
    const Status s = correct(f.dst(), f.inputs, quick_options());
    EXPECT_EQ(s.code, Status::Code::InvalidArgument);
    EXPECT_NE(s.message.find("denoised_a is 20x19 but noisy_a is 20x20"), std::string::npos)
        << s.message;
    EXPECT_TRUE(f.untouched());
}

TEST(CorrectArguments, FeatureGivenForOneHalfOnlyIsRejected) {
    Frame f(20, 20);
    f.inputs.view(Half::B, BufferKind::Normal) = {};
    const Status s = correct(f.dst(), f.inputs, quick_options());
    EXPECT_EQ(s.code, Status::Code::InvalidArgument);
    EXPECT_NE(s.message.find("normal_a is given but normal_b is not"), std::string::npos)
        << s.message;
}

TEST(CorrectArguments, EmptyImageAndTooFewChannelsAreRejected) {
    Frame f(20, 20);
    Inputs in = f.inputs;
    in.view(Half::A, BufferKind::Noisy).width = 0;
    EXPECT_NE(correct(f.dst(), in, quick_options()).message.find("noisy_a is empty"),
              std::string::npos);
    in = f.inputs;
    in.view(Half::A, BufferKind::Albedo).channels = 2;
    EXPECT_NE(correct(f.dst(), in, quick_options()).message.find("albedo_a needs at least 3"),
              std::string::npos);
    EXPECT_TRUE(f.untouched());
}

TEST(CorrectArguments, BadOptionIsNamed) {
    Frame f(20, 20);
    Options o = quick_options();
    o.window = 4;
    const Status s = correct(f.dst(), f.inputs, o);
    EXPECT_EQ(s.code, Status::Code::InvalidArgument);
    EXPECT_NE(s.message.find("window must be odd"), std::string::npos) << s.message;
}

TEST(CorrectArguments, WrongDestinationSizeIsRejected) {
    Frame f(20, 20);
    const Status s =
        correct(MutableImageView::interleaved(f.out.data(), 10, 20, 3), f.inputs, quick_options());
    EXPECT_EQ(s.code, Status::Code::InvalidArgument);
    EXPECT_NE(s.message.find("dst is 10x20"), std::string::npos) << s.message;
}

TEST(CorrectProgress, FractionsIncreaseAndEndAtOne) {
    Frame f(24, 24);
    std::vector<float> fractions;
    const Status s =
        correct(f.dst(), f.inputs, quick_options(), nullptr, [&](float fraction, std::string_view) {
            fractions.push_back(fraction);
            return true;
        });
    ASSERT_TRUE(s) << s.message;
    ASSERT_GE(fractions.size(), 4u);
    for (size_t i = 1; i < fractions.size(); ++i) EXPECT_GE(fractions[i], fractions[i - 1]);
    EXPECT_EQ(fractions.back(), 1.0f);
    EXPECT_FALSE(f.untouched());
}

TEST(CorrectProgress, ReturningFalseCancelsPromptlyAndWritesNothing) {
    Frame f(24, 24);
    int calls = 0, calls_after_cancel = 0;
    bool cancelled = false;
    const Status s =
        correct(f.dst(), f.inputs, quick_options(), nullptr, [&](float, std::string_view) {
            ++calls;
            if (cancelled) ++calls_after_cancel;
            if (calls == 3) cancelled = true;
            return !cancelled;
        });
    EXPECT_EQ(s.code, Status::Code::Cancelled);
    EXPECT_EQ(s.message, "cancelled");
    EXPECT_EQ(calls_after_cancel, 0);
    EXPECT_TRUE(f.untouched());
}

// Every call of a complete run; the last is the final "done", after the output is written.
int progress_calls(Frame& f, const Options& o) {
    int calls = 0;
    const Status s = correct(f.dst(), f.inputs, o, nullptr, [&](float, std::string_view) {
        ++calls;
        return true;
    });
    EXPECT_TRUE(s) << s.message;
    return calls;
}

TEST(CorrectProgress, ACancelAtAnyCallIsTheLastCallAndWritesNothing) {
    Options held_out = quick_options();
    held_out.held_out = true;
    held_out.early_stopping_patience = 1;
    for (const Options& o : {quick_options(), held_out}) {
        Frame complete(64, 40);
        const int calls = progress_calls(complete, o);
        ASSERT_GT(calls, 10);
        // Every one of the first calls, then every 10th, and the last ones: each cancel point
        // is a run, and the sanitizer build runs them several times slower.
        std::vector<int> points;
        for (int c = 1; c < calls; ++c)
            if (c <= 4 || c % 10 == 0 || c >= calls - 2) points.push_back(c);
        for (int cancel_at : points) {
            Frame f(64, 40);
            int seen = 0;
            const Status s = correct(f.dst(), f.inputs, o, nullptr,
                                     [&](float, std::string_view) { return ++seen < cancel_at; });
            EXPECT_EQ(s.code, Status::Code::Cancelled) << "cancelled at call " << cancel_at;
            EXPECT_EQ(seen, cancel_at) << "calls after the cancel";
            EXPECT_TRUE(f.untouched()) << "cancelled at call " << cancel_at;
        }
    }
}

// A cancel is obeyed within one checkpoint's work, so none may cover much: an Adam step is
// asked between passes of a few patch images, the inference after every network layer and
// every band of at most 65536 pixels of the combination (with a 256-pixel-wide frame: 256
// rows).
TEST(CorrectProgress, LongUnitsOfWorkAreSplitByCheckpoints) {
    Options o = quick_options();
    o.epochs = 1;
    o.patch_stride = 128;  // 2 x 4 patches of 32^2 on 256 x 512
    o.batch_size = 8;      // one step of 16 patch images (A's and B's): 4 passes
    o.warmup_step = false;
    Frame f(256, 512);
    const int passes = 4, layers = o.hidden_layers + 1, bands = 2;  // per half
    const int units = 3;  // the Adam step, the network's inference, the combination
    // start, units, checkpoints (A and B go through the network together), "done".
    EXPECT_GE(progress_calls(f, o), 1 + units + passes + layers + 2 * bands + 1);
}

TEST(CorrectDeterminism, RepeatedRunsGiveTheSameBits) {
    Frame f(40, 33);
    Options o = quick_options();
    o.seed = 7;
    ASSERT_TRUE(correct(f.dst(), f.inputs, o));
    const std::vector<float> first = f.out;
    ASSERT_TRUE(correct(f.dst(), f.inputs, o));
    EXPECT_EQ(first, f.out);
}

TEST(CorrectDeterminism, DeterministicOptionGivesTheSameBitsForAnyThreadCount) {
    Frame f(40, 33);
    Options o = quick_options();
    o.deterministic = true;
    std::vector<std::vector<float>> results;
    for (int threads : {1, 2, 3}) {
        o.threads = threads;
        Report report;
        ASSERT_TRUE(correct(f.dst(), f.inputs, o, &report));
        EXPECT_EQ(report.threads, threads);
        results.push_back(f.out);
    }
    EXPECT_EQ(results[0], results[1]);
    EXPECT_EQ(results[0], results[2]);
}

// A budget too small for the frame's buffers gives slabs of the fewest rows (32): here 5
// of a 150-row frame, each with its convolutions' halo, and exactly one pass's output, for
// the in-sample inference and the held-out one that the safety net and `auto` use.
TEST(CorrectMemory, InferenceInSlabsGivesTheBitsOfOnePass) {
    Frame f(40, 150);
    for (bool held_out : {false, true}) {
        SCOPED_TRACE(held_out ? "held out" : "in sample");
        Options o = quick_options();
        o.held_out = o.safety_net = held_out;
        o.memory_budget = 0;
        Report whole;
        ASSERT_TRUE(correct(f.dst(), f.inputs, o, &whole));
        EXPECT_EQ(whole.inference_slabs, 1);
        const std::vector<float> one_pass = f.out;
        o.memory_budget = 1;
        Report slabs;
        ASSERT_TRUE(correct(f.dst(), f.inputs, o, &slabs));
        EXPECT_EQ(slabs.inference_slabs, 5);
        EXPECT_EQ(f.out, one_pass);
        EXPECT_GT(slabs.peak_memory_bytes, 0);
        EXPECT_EQ(slabs.estimates.corrected, whole.estimates.corrected);
    }
}

TEST(CorrectDeterminism, DifferentSeedsGiveDifferentNetworks) {
    Frame f(40, 33);
    Options o = quick_options();
    ASSERT_TRUE(correct(f.dst(), f.inputs, o));
    const std::vector<float> first = f.out;
    o.seed = 1;
    ASSERT_TRUE(correct(f.dst(), f.inputs, o));
    EXPECT_NE(first, f.out);
}

TEST(CorrectFeatures, MissingFeaturesShrinkTheModelAndAreReported) {
    Frame all(24, 24);
    Report full;
    ASSERT_TRUE(correct(all.dst(), all.inputs, quick_options(), &full));
    EXPECT_EQ(full.features, (std::vector<std::string>{"albedo", "normal", "visibility"}));
    EXPECT_EQ(full.network_inputs, 13);
    EXPECT_EQ(full.network_outputs, 15);

    Frame bare(24, 24, Features{});
    Report minimal;
    ASSERT_TRUE(correct(bare.dst(), bare.inputs, quick_options(), &minimal));
    EXPECT_TRUE(minimal.features.empty());
    EXPECT_EQ(minimal.network_inputs, 6);
    EXPECT_EQ(minimal.network_outputs, 3 + 2 + 1);
    EXPECT_LT(minimal.network_parameters, full.network_parameters);
}

TEST(CorrectReport, RecordsEpochLossesTimingsAndSteps) {
    Frame f(32, 32);
    Options o = quick_options();
    Report r;
    ASSERT_TRUE(correct(f.dst(), f.inputs, o, &r));
    ASSERT_EQ(r.loss_per_epoch.size(), size_t(o.epochs));
    for (double l : r.loss_per_epoch) EXPECT_TRUE(std::isfinite(l) && l > 0);
    // 32x32 with stride 16: 2x2 patches, one batch of 4 per epoch, plus the warm-up step.
    EXPECT_EQ(r.adam_steps, 1 + o.epochs);
    EXPECT_GT(r.total_seconds, 0.0);
    EXPECT_FALSE(r.timings.empty());
    EXPECT_GT(r.learning_rate, 0.0);
    const std::string json = r.to_json();
    EXPECT_NE(json.find("\"loss_per_epoch\""), std::string::npos);
    EXPECT_NE(json.find("\"setting\": \"D\""), std::string::npos);
}

TEST(CorrectNonFinite, NonFiniteInputsAreCountedNamedAndRepaired) {
    Frame f(24, 24);
    f.a.noisy[5] = std::numeric_limits<float>::quiet_NaN();
    f.a.noisy[17] = std::numeric_limits<float>::infinity();
    f.b.normal[3] = -std::numeric_limits<float>::infinity();
    Report r;
    ASSERT_TRUE(correct(f.dst(), f.inputs, quick_options(), &r));
    for (float v : f.out) ASSERT_TRUE(std::isfinite(v));
    ASSERT_EQ(r.non_finite.size(), 2u);
    EXPECT_EQ(r.non_finite[0].buffer, "noisy_a");
    EXPECT_EQ(r.non_finite[0].nan, 1);
    EXPECT_EQ(r.non_finite[0].inf, 1);
    EXPECT_EQ(r.non_finite[1].buffer, "normal_b");
    EXPECT_EQ(r.non_finite[1].inf, 1);
}

TEST(CorrectInputs, StridedPlanarViewsGiveTheSameResultAsInterleaved) {
    Frame f(21, 18);
    Options o = quick_options();
    ASSERT_TRUE(correct(f.dst(), f.inputs, o));
    const std::vector<float> interleaved = f.out;
    // The same noisy_a as planes, with padding after each row.
    const int w = 21, h = 18, pad = 5;
    std::vector<float> planar(size_t(3) * (w + pad) * h, 0.0f);
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                planar[size_t(c) * (w + pad) * h + size_t(y) * (w + pad) + x] =
                    f.a.noisy[(size_t(y) * w + x) * 3 + c];
    f.inputs.view(Half::A, BufferKind::Noisy) =
        ImageView{planar.data(), w, h, 3, 1, w + pad, std::ptrdiff_t(w + pad) * h};
    ASSERT_TRUE(correct(f.dst(), f.inputs, o));
    EXPECT_EQ(interleaved, f.out);
}

TEST(Presets, AreListedAndPaperIsTheOfficialDefault) {
    EXPECT_EQ(preset_names(), (std::vector<std::string>{"fast", "balanced", "paper", "auto"}));
    const Options paper = *preset("paper");
    EXPECT_EQ(paper.setting, Setting::D);
    EXPECT_EQ(paper.window, 19);
    EXPECT_EQ(paper.epochs, 20);
    EXPECT_EQ(paper.patch_size, 128);
    EXPECT_EQ(paper.patch_stride, 64);
    EXPECT_EQ(paper.batch_size, 16);
    EXPECT_EQ(paper.hidden_layers, 8);
    EXPECT_EQ(paper.hidden_width, 16);
    EXPECT_TRUE(paper.warmup_step);
    EXPECT_FALSE(preset("slow").has_value());
    for (const std::string& name : preset_names()) {
        EXPECT_EQ(validate(*preset(name)), "") << name;
        EXPECT_FALSE(preset_description(name).empty()) << name;
    }
}

}  // namespace
}  // namespace sspc::testing
