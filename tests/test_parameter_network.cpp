// SPDX-License-Identifier: GPL-3.0-or-later
// The parameter network on oneDNN: its backward pass against finite differences, and the
// deterministic weight gradient against thread counts.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "parameter_network.hpp"

namespace sspc {
namespace {

struct Batch {
    int n = 3, h = 7, w = 6;
    std::vector<float> input, weights;  // weights: the linear loss L = sum(out * weights)
};

Batch make_batch(const ParameterNetwork& net, unsigned seed) {
    Batch b;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    b.input.assign(size_t(b.n) * net.padded_inputs() * b.h * b.w, 0.0f);
    const size_t plane = size_t(b.h) * b.w;
    for (int i = 0; i < b.n; ++i)
        for (int c = 0; c < net.inputs(); ++c)
            for (size_t p = 0; p < plane; ++p)
                b.input[(size_t(i) * net.padded_inputs() + c) * plane + p] = u(rng);
    b.weights.resize(size_t(b.n) * net.outputs() * plane);
    for (float& v : b.weights) v = u(rng);
    return b;
}

double linear_loss(ParameterNetwork& net, const Batch& b) {
    const float* out = net.forward(b.input.data(), b.n, b.h, b.w, true);
    double loss = 0;
    for (size_t i = 0; i < b.weights.size(); ++i) loss += double(out[i]) * b.weights[i];
    return loss;
}

TEST(ParameterNetwork, PaperShapeHasTheExpectedParameterCount) {
    ParameterNetwork net(13, 15, 8, 16, 1);
    // 13*16*9+16 + 7*(16*16*9+16) + 16*15*9+15
    EXPECT_EQ(net.parameter_count(), 1888 + 7 * 2320 + 2175);
    EXPECT_EQ(net.padded_inputs(), 16);
}

// The network's function written out: 3x3 convolutions with zero padding, bias, ReLU
// between layers, in double, from the master weights (parameters(): OIHW then bias per
// layer). The engine computes each layer as oneDNN's backward-data pass with the weights
// transposed and flipped; this is the forward it must equal.
std::vector<double> reference_forward(const ParameterNetwork& net, const Batch& b,
                                      int hidden_layers, int width) {
    const std::vector<float> p = net.parameters();
    const size_t plane = size_t(b.h) * b.w;
    std::vector<double> x(b.input.begin(), b.input.end());
    int in = net.padded_inputs();
    size_t at = 0;
    for (int l = 0; l <= hidden_layers; ++l) {
        const int out = l == hidden_layers ? net.outputs() : width;
        const float* w = p.data() + at;
        const float* bias = w + size_t(out) * in * 9;
        at += size_t(out) * in * 9 + size_t(out);
        std::vector<double> y(size_t(b.n) * out * plane);
        for (int n = 0; n < b.n; ++n)
            for (int o = 0; o < out; ++o)
                for (int r = 0; r < b.h; ++r)
                    for (int c = 0; c < b.w; ++c) {
                        double s = bias[o];
                        for (int i = 0; i < in; ++i)
                            for (int k = 0; k < 9; ++k) {
                                const int rr = r + k / 3 - 1, cc = c + k % 3 - 1;
                                if (rr < 0 || rr >= b.h || cc < 0 || cc >= b.w) continue;
                                s += double(w[(size_t(o) * in + i) * 9 + k]) *
                                     x[(size_t(n) * in + i) * plane + size_t(rr) * b.w + cc];
                            }
                        y[(size_t(n) * out + o) * plane + size_t(r) * b.w + c] =
                            l < hidden_layers ? std::max(s, 0.0) : s;
                    }
        x = std::move(y), in = out;
    }
    return x;
}

TEST(ParameterNetwork, ForwardIsTheConvolutionsWrittenOut) {
    for (int layers : {0, 1, 3}) {
        ParameterNetwork net(13, 15, layers, 16, 9);
        // Non-zero biases, so that their pass is checked too: one Adam step on a gradient.
        Batch b = make_batch(net, 21);
        linear_loss(net, b);
        net.backward(b.weights.data(), false);
        net.adam_step(0.05f);
        const std::vector<double> expected = reference_forward(net, b, layers, 16);
        for (bool training : {true, false}) {
            const float* out = net.forward(b.input.data(), b.n, b.h, b.w, training);
            for (size_t i = 0; i < expected.size(); ++i)
                ASSERT_NEAR(out[i], expected[i], 1e-4 * (1.0 + std::abs(expected[i])))
                    << layers << " hidden layers, output " << i << (training ? " (training)" : "");
        }
    }
}

TEST(ParameterNetwork, InferenceWithSharedBuffersEqualsTheTrainingForward) {
    // Inference alternates two activation buffers (the training forward keeps one per layer
    // for backward()); the outputs must be the same bits, for deep and shallow networks.
    for (int layers : {1, 2, 3, 8}) {
        ParameterNetwork net(13, 15, layers, 16, 5);
        const Batch b = make_batch(net, 11);
        const size_t size = b.weights.size();
        const float* trained = net.forward(b.input.data(), b.n, b.h, b.w, true);
        const std::vector<float> expected(trained, trained + size);
        const float* inferred = net.forward(b.input.data(), b.n, b.h, b.w, false);
        EXPECT_EQ(std::vector<float>(inferred, inferred + size), expected) << layers << " layers";
        // And again, now that the shared buffers hold the last run's activations.
        inferred = net.forward(b.input.data(), b.n, b.h, b.w, false);
        EXPECT_EQ(std::vector<float>(inferred, inferred + size), expected) << layers << " layers";
    }
}

// Two threads for a batch of 3: backward() takes oneDNN's batch split unless asked for the
// deterministic per-image path (the one it also takes where the threads divide the batch).
struct TwoThreads {
    const int saved = omp_get_max_threads();
    TwoThreads() { omp_set_num_threads(2); }
    ~TwoThreads() { omp_set_num_threads(saved); }
};

void expect_backward_matches_finite_differences(bool deterministic, int width = 8) {
    const TwoThreads threads;
    ParameterNetwork net(5, 4, 2, width, 7);
    const Batch b = make_batch(net, 3);
    linear_loss(net, b);
    net.backward(b.weights.data(), deterministic);
    const std::vector<float> analytic = net.gradients();
    const std::vector<float> base = net.parameters();
    ASSERT_EQ(analytic.size(), base.size());

    auto difference_quotient = [&](size_t k, float h) {
        auto p = base;
        p[k] = base[k] + h;
        net.set_parameters(p);
        const double up = linear_loss(net, b);
        p[k] = base[k] - h;
        net.set_parameters(p);
        const double down = linear_loss(net, b);
        return (up - down) / (2.0 * double(h));
    };
    // Every bias first (backward() sums their gradients itself), then random parameters;
    // parameters() lists each layer's OIHW weights (16 padded inputs first), then its bias.
    std::vector<size_t> biases;
    size_t at = 0;
    for (const auto& [out, in] :
         {std::pair{width, 16}, std::pair{width, width}, std::pair{4, width}}) {
        at += size_t(out) * size_t(in) * 9;
        for (int o = 0; o < out; ++o) biases.push_back(at++);
    }
    ASSERT_EQ(at, base.size());
    std::mt19937 rng(5);
    int checked = 0, kinks = 0;
    for (int trial = 0; trial < 400 && checked < 80; ++trial) {
        const size_t k =
            size_t(trial) < biases.size() ? biases[size_t(trial)] : rng() % base.size();
        if (base[k] == 0.0f && analytic[k] == 0.0f) continue;  // a padding channel's weight
        const double coarse = difference_quotient(k, 1e-3f), fine = difference_quotient(k, 5e-4f);
        // A ReLU switching inside [p - h, p + h] makes the quotient depend on h: no
        // derivative to compare there. Everywhere else the two step sizes agree.
        if (std::abs(coarse - fine) > 2e-3 + 2e-3 * std::abs(fine)) {
            ++kinks;
            continue;
        }
        EXPECT_NEAR(analytic[k], fine, 4e-3 + 5e-3 * std::abs(fine)) << "parameter " << k;
        ++checked;
    }
    EXPECT_GE(checked, 80);
    EXPECT_LE(kinks, checked / 4) << "too many parameters sit on a ReLU corner to judge";
    net.set_parameters(base);
}

// Training shares the combination's result between overlapping patches where the network
// sees no padding (shared_interiors): the output there must not depend on the crop.
TEST(ParameterNetwork, OutputsAwayFromTheBorderDoNotDependOnTheCrop) {
    ParameterNetwork net(5, 4, 2, 8, 17);
    const int r = net.receptive_radius();
    ASSERT_EQ(r, 3);
    const int W = 40, H = 30, cw = 24, ch = 20;
    std::mt19937 rng(19);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> image(size_t(net.inputs()) * W * H);
    for (float& v : image) v = u(rng);
    auto crop_output = [&](int x0, int y0) {
        std::vector<float> in(size_t(net.padded_inputs()) * cw * ch, 0.0f);
        for (int c = 0; c < net.inputs(); ++c)
            for (int y = 0; y < ch; ++y)
                for (int x = 0; x < cw; ++x)
                    in[(size_t(c) * ch + y) * cw + x] =
                        image[(size_t(c) * H + y0 + y) * W + x0 + x];
        const float* out = net.forward(in.data(), 1, ch, cw, false);
        return std::vector<float>(out, out + size_t(net.outputs()) * cw * ch);
    };
    const int ax = 0, ay = 0, bx = 10, by = 6;
    const auto a = crop_output(ax, ay), b = crop_output(bx, by);
    int compared = 0, differing_at_border = 0;
    for (int c = 0; c < net.outputs(); ++c)
        for (int y = by; y < ay + ch; ++y)
            for (int x = bx; x < ax + cw; ++x) {
                const float va = a[(size_t(c) * ch + y - ay) * cw + x - ax];
                const float vb = b[(size_t(c) * ch + y - by) * cw + x - bx];
                const bool deep = x >= bx + r && x < ax + cw - r && y >= by + r && y < ay + ch - r;
                if (deep) {  // the same sums, rounded alike only where the tiles align
                    ASSERT_NEAR(va, vb, 1e-5f * (1.0f + std::abs(va)))
                        << c << ": " << x << ", " << y;
                    ++compared;
                } else {
                    differing_at_border += va != vb;
                }
            }
    EXPECT_EQ(compared, 4 * (24 - 10 - 2 * r) * (20 - 6 - 2 * r));
    EXPECT_GT(differing_at_border, 0) << "the padding should reach the pixels near the border";
}

TEST(ParameterNetwork, BackwardMatchesFiniteDifferences) {
    expect_backward_matches_finite_differences(false);
}

TEST(ParameterNetwork, PerImageBackwardMatchesFiniteDifferences) {
    expect_backward_matches_finite_differences(true);
}

// Four channels: oneDNN picks other activation layouts than for 8 or 16.
TEST(ParameterNetwork, NarrowBackwardMatchesFiniteDifferences) {
    expect_backward_matches_finite_differences(false, 4);
}

TEST(ParameterNetwork, BackwardAccumulatesUntilTheAdamStep) {
    ParameterNetwork net(5, 4, 2, 16, 3);
    const Batch b = make_batch(net, 5);
    linear_loss(net, b);
    net.backward(b.weights.data(), false);
    const auto once = net.gradients();
    net.backward(b.weights.data(), false);
    const auto twice = net.gradients();
    for (size_t i = 0; i < once.size(); ++i) ASSERT_FLOAT_EQ(twice[i], 2 * once[i]) << i;
    net.adam_step(1e-3f);
    for (float g : net.gradients()) ASSERT_EQ(g, 0.0f);
}

TEST(ParameterNetwork, PaddingChannelsGetNoGradient) {
    ParameterNetwork net(5, 4, 1, 8, 9);
    const Batch b = make_batch(net, 4);
    linear_loss(net, b);
    net.backward(b.weights.data(), false);
    const std::vector<float> g = net.gradients();
    // First layer OIHW over 16 padded inputs: channels 5..15 are padding.
    for (int o = 0; o < 8; ++o)
        for (int i = 5; i < 16; ++i)
            for (int k = 0; k < 9; ++k) ASSERT_EQ(g[(size_t(o) * 16 + i) * 9 + k], 0.0f);
}

TEST(ParameterNetwork, DeterministicGradientAgreesWithTheFastOne) {
    const TwoThreads threads;
    ParameterNetwork net(6, 5, 3, 16, 11);
    const Batch b = make_batch(net, 6);
    linear_loss(net, b);
    net.backward(b.weights.data(), false);
    const auto fast = net.gradients();
    net.zero_gradients();
    net.backward(b.weights.data(), true);
    const auto fixed = net.gradients();
    double scale = 0;
    for (float v : fast) scale = std::max(scale, double(std::abs(v)));
    for (size_t i = 0; i < fast.size(); ++i) ASSERT_NEAR(fast[i], fixed[i], 1e-4 * scale) << i;
}

// A batch of 3 runs its convolution passes one image per thread with 1 and 3 threads, and
// batch-wide with 2: outputs and (deterministic) gradients must be the same bits.
TEST(ParameterNetwork, DeterministicGradientIsTheSameForAnyThreadCount) {
    const int saved = omp_get_max_threads();
    std::vector<std::vector<float>> outputs, gradients;
    for (int threads : {1, 2, 3}) {
        omp_set_num_threads(threads);
        ParameterNetwork net(6, 5, 3, 16, 13);
        Batch b = make_batch(net, 8);
        b.n = 3;
        const float* out = net.forward(b.input.data(), b.n, b.h, b.w, true);
        outputs.emplace_back(out, out + size_t(b.n) * net.outputs() * b.h * b.w);
        net.backward(b.weights.data(), true);
        gradients.push_back(net.gradients());
    }
    omp_set_num_threads(saved);
    EXPECT_EQ(outputs[0], outputs[1]);
    EXPECT_EQ(outputs[0], outputs[2]);
    EXPECT_EQ(gradients[0], gradients[1]);
    EXPECT_EQ(gradients[0], gradients[2]);
}

}  // namespace
}  // namespace sspc
