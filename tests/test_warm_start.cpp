// SPDX-License-Identifier: GPL-3.0-or-later
// Warm start (animation): a frame starting from the network the previous frame trained, and
// the model state that carries it (model_state.hpp).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "quick_options.hpp"
#include "random_frame.hpp"
#include "sequence_correction.hpp"
#include "sspc/sspc.hpp"

namespace sspc::testing {
namespace {

// One frame of a "sequence": the same smooth content, the noise of `seed`.
struct SequenceFrame {
    RandomFrame a, b;
    Inputs inputs;
    std::vector<float> out;

    SequenceFrame(int w, int h, unsigned seed, Features f = {true, true, false, false})
        : a(w, h, f, 2 * seed + 1),
          b(w, h, f, 2 * seed + 2),
          inputs(inputs_of(a, b)),
          out(3 * size_t(w) * h) {}
    MutableImageView dst() {
        return MutableImageView::interleaved(out.data(), a.width, a.height, 3);
    }
};

TEST(ModelState, ACorrectionReturnsItsNetworkAndModel) {
    SequenceFrame f(48, 48, 1);
    Report report;
    const ModelState s = correct_frame(f, quick_sequence_options(), nullptr, &report);
    ASSERT_FALSE(s.empty());
    EXPECT_EQ(s.describe(), "setting D, window 7, 2x8 network, albedo+normal");
    EXPECT_EQ(s.frames, 1);
    EXPECT_EQ(s.adam_steps, report.adam_steps);
    EXPECT_EQ(s.network_inputs, report.network_inputs);
    EXPECT_EQ(s.network_outputs, report.network_outputs);
    EXPECT_EQ(s.adam_m.size(), s.parameters.size());
    EXPECT_EQ(s.adam_v.size(), s.parameters.size());
    EXPECT_EQ(report.warm_start_frames, 0);
}

TEST(ModelState, BytesReadBackExactly) {
    SequenceFrame f(48, 48, 1);
    const ModelState s = correct_frame(f, quick_sequence_options());
    const std::string bytes = model_state_bytes(s);
    std::string error;
    const std::optional<ModelState> back = parse_model_state(bytes, &error);
    ASSERT_TRUE(back) << error;
    EXPECT_EQ(model_state_bytes(*back), bytes);
    EXPECT_EQ(back->describe(), s.describe());
    EXPECT_EQ(back->parameters, s.parameters);
    EXPECT_EQ(back->adam_v, s.adam_v);
    EXPECT_EQ(back->adam_steps, s.adam_steps);
}

TEST(ModelState, DamagedOrForeignBytesAreRefusedWithTheReason) {
    SequenceFrame f(48, 48, 1);
    const std::string bytes = model_state_bytes(correct_frame(f, quick_sequence_options()));
    std::string error;
    EXPECT_FALSE(parse_model_state("P3\n1 1\n255\n0 0 0\n", &error));
    EXPECT_NE(error.find("not an sspc model state"), std::string::npos) << error;
    EXPECT_FALSE(parse_model_state(bytes.substr(0, bytes.size() / 2), &error));
    EXPECT_NE(error.find("checksum"), std::string::npos) << error;
    std::string flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;
    EXPECT_FALSE(parse_model_state(flipped, &error));
    EXPECT_NE(error.find("checksum"), std::string::npos) << error;
    EXPECT_FALSE(parse_model_state(bytes.substr(0, 10), &error));
    EXPECT_NE(error.find("truncated"), std::string::npos) << error;
}

// Zero warm epochs leave the network as the previous frame left it: on that same frame the
// output is then the previous run's, bit for bit (the state holds everything inference needs).
TEST(WarmStart, ZeroEpochsOnTheSameFrameReproduceItsOutput) {
    SequenceFrame f(48, 48, 1);
    Options o = quick_sequence_options();
    const ModelState s = correct_frame(f, o);
    const std::vector<float> first = f.out;
    o.warm_start_epochs = 0;
    Report report;
    const ModelState again = correct_frame(f, o, &s, &report);
    EXPECT_EQ(f.out, first);
    EXPECT_EQ(again.parameters, s.parameters);
    EXPECT_EQ(report.adam_steps, 0);
    EXPECT_EQ(again.frames, 2);
}

// The next frame starts where the previous one ended: its first epoch's loss is below a
// fresh network's, it runs warm_start_epochs epochs without the warm-up step, and Adam's
// step count goes on.
TEST(WarmStart, TheNextFrameStartsFromThePreviousNetwork) {
    SequenceFrame f1(48, 48, 1), f2(48, 48, 2), cold(48, 48, 2);
    const Options o = quick_sequence_options();
    Report r1, r2, rc;
    const ModelState s1 = correct_frame(f1, o, nullptr, &r1);
    const ModelState s2 = correct_frame(f2, o, &s1, &r2);
    correct_frame(cold, o, nullptr, &rc);
    ASSERT_EQ(r2.loss_per_epoch.size(), size_t(o.warm_start_epochs));
    EXPECT_LT(r2.loss_per_epoch.front(), rc.loss_per_epoch.front());
    EXPECT_EQ(r2.warmup_loss, 0.0);
    EXPECT_EQ(r2.warm_start_frames, 1);
    EXPECT_EQ(s2.frames, 2);
    EXPECT_EQ(s2.adam_steps, s1.adam_steps + r2.adam_steps);
    EXPECT_EQ(r2.options.epochs, o.warm_start_epochs);
}

// What a resumed animation does: frame 3 from frame 2's state read back from bytes gives the
// bits of the uninterrupted run, with any thread count (deterministic).
TEST(WarmStart, AResumeFromSavedBytesGivesTheSameBits) {
    SequenceFrame f1(48, 48, 1), f2(48, 48, 2), f3(48, 48, 3);
    Options o = quick_sequence_options();
    const ModelState s1 = correct_frame(f1, o);
    const ModelState s2 = correct_frame(f2, o, &s1);
    correct_frame(f3, o, &s2);
    const std::vector<float> straight = f3.out;
    const std::optional<ModelState> saved = parse_model_state(model_state_bytes(s2));
    ASSERT_TRUE(saved);
    for (int threads : {1, 2}) {
        o.threads = threads;
        SequenceFrame again(48, 48, 3);
        correct_frame(again, o, &*saved);
        EXPECT_EQ(again.out, straight) << threads << " threads";
    }
}

TEST(WarmStart, AStateOfAnotherModelIsRefusedNamingBoth) {
    SequenceFrame f(48, 48, 1);
    Options o = quick_sequence_options();
    const ModelState s = correct_frame(f, o);
    o.window = 9;
    f.inputs.warm_start = &s;
    Status st = correct(f.dst(), f.inputs, o);
    EXPECT_EQ(st.code, Status::Code::InvalidArgument);
    EXPECT_NE(st.message.find("warm_start is a network of window 7"), std::string::npos)
        << st.message;
    EXPECT_NE(st.message.find("window 9"), std::string::npos) << st.message;

    o = quick_sequence_options();
    o.setting = Setting::B;
    st = correct(f.dst(), f.inputs, o);
    EXPECT_EQ(st.code, Status::Code::InvalidArgument);
    EXPECT_NE(st.message.find("option setting is B"), std::string::npos) << st.message;

    o = quick_sequence_options();
    f.inputs.view(Half::A, BufferKind::Normal) = {};
    f.inputs.view(Half::B, BufferKind::Normal) = {};
    st = correct(f.dst(), f.inputs, o);
    EXPECT_EQ(st.code, Status::Code::InvalidArgument);
    EXPECT_NE(st.message.find("reads normal but this frame has no normal_a"), std::string::npos)
        << st.message;

    const ModelState empty;
    f.inputs.warm_start = &empty;
    st = correct(f.dst(), f.inputs, o);
    EXPECT_EQ(st.code, Status::Code::InvalidArgument);
    EXPECT_NE(st.message.find("empty model state"), std::string::npos) << st.message;
}

// `auto` keeps the model its first frame chose: a warm-started frame trains that model
// (here one auto would not pick from its options: window 5, no features) in sample.
TEST(WarmStart, AutoTrainsTheStatesModelInsteadOfSearching) {
    SequenceFrame f1(64, 64, 1), f2(64, 64, 2);
    Options plain = quick_sequence_options();
    plain.window = 5;
    plain.use_albedo = plain.use_normal = false;
    const ModelState s = correct_frame(f1, plain);
    Options a = *preset("auto");
    a.patch_size = 32, a.epochs = 2, a.warm_start_epochs = 2, a.threads = 1;
    Report report;
    const ModelState s2 = correct_frame(f2, a, &s, &report);
    EXPECT_TRUE(report.candidates.empty());
    EXPECT_EQ(report.options.window, 5);
    EXPECT_FALSE(report.options.use_albedo);
    EXPECT_FALSE(report.estimates.held_out);
    EXPECT_EQ(s2.describe(), s.describe());
    EXPECT_EQ(s2.frames, 2);
}

}  // namespace
}  // namespace sspc::testing
