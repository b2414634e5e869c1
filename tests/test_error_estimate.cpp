// SPDX-License-Identifier: GPL-3.0-or-later
// The reference-free error estimate and the safety net built on it (error_estimate.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "error_estimate.hpp"
#include "known_frame.hpp"

namespace sspc::testing {
namespace {

struct Case {
    const char* name;
    std::vector<float> estimate, expected;
};

// The estimate and its expectation for the noisy half, the denoised half and a mixture of
// both (which depends on y_A twice over), all made from half A.
std::vector<Case> cases_of(const KnownFrame& f) {
    const Halves h(f);
    const size_t n = size_t(f.width) * f.height;
    std::vector<float> mix(3 * n);
    for (size_t i = 0; i < 3 * n; ++i) mix[i] = 0.3f * f.noisy[0][i] + 0.7f * f.denoised[0][i];
    std::vector<Case> cases(3);
    cases[0].name = "noisy half", cases[1].name = "denoised half", cases[2].name = "mixture";
    for (Case& c : cases) c.estimate.resize(n);
    estimate_error(cases[0].estimate.data(), HalfImage::Noisy, h.a, h.b, h.relative);
    cases[0].expected = expected_error(f.noisy[0], f);
    estimate_error(cases[1].estimate.data(), HalfImage::Denoised, h.a, h.b, h.relative);
    cases[1].expected = expected_error(f.denoised[0], f);
    estimate_error(cases[2].estimate.data(), planar(mix).data(), h.a, h.b, h.relative);
    cases[2].expected = expected_error(mix, f);
    return cases;
}

TEST(ErrorEstimate, IsUnbiasedWhenTheDenominatorIsFreeOfNoise) {
    // With a denoised image that carries no noise of either half, the denominator is fixed
    // and the estimate is exactly unbiased: within a few standard errors of its expectation.
    const KnownFrame f(160, 160, 0.5f, 7, /*noise_free_denoiser=*/true);
    for (const Case& c : cases_of(f)) {
        const Comparison r = compare(c.estimate, c.expected);
        RecordProperty(std::string(c.name) + " estimate", std::to_string(r.estimate));
        RecordProperty(std::string(c.name) + " expected", std::to_string(r.expected));
        EXPECT_LT(std::abs(r.estimate - r.expected), 4.0 * r.standard_error)
            << c.name << ": estimate " << r.estimate << ", expected " << r.expected
            << ", standard error " << r.standard_error;
        EXPECT_LT(r.standard_error, 0.1 * r.expected) << c.name << ": the check is too weak";
    }
}

TEST(ErrorEstimate, IsNearlyUnbiasedWithARealDenoiser) {
    // z_B in the denominator follows y_B's noise a little (here a 5x5 blur: 1/25 of it), so
    // the estimate of the noisy half comes out a few per cent low; the bound stated in
    // error_estimate.hpp's users (README) is 5 % on top of the noise of the estimate.
    const KnownFrame f(160, 160, 0.5f, 7);
    const std::vector<Case> cases = cases_of(f);
    for (const Case& c : cases) {
        const Comparison r = compare(c.estimate, c.expected);
        EXPECT_LT(std::abs(r.estimate - r.expected), 0.05 * r.expected + 4.0 * r.standard_error)
            << c.name << ": estimate " << r.estimate << ", expected " << r.expected;
    }
    // The estimates tell the images apart: the denoised half beats the noisy half.
    EXPECT_LT(compare(cases[1].estimate, cases[1].expected).estimate,
              compare(cases[0].estimate, cases[0].expected).estimate);
}

TEST(ErrorEstimate, ScoringAgainstTheSameHalfWouldBeBiased) {
    // The independence of the other half is what makes the estimate work: against its own
    // half, the noisy image would look perfect (a negative control for the test above).
    const KnownFrame f(64, 64, 0.5f, 8);
    const Halves h(f);
    std::vector<float> own(size_t(f.width) * f.height);
    estimate_error(own.data(), HalfImage::Noisy, h.a, h.a, relative_weights(h.a, h.a));
    EXPECT_EQ(masked_mean(own, nullptr), 0.0);
    const double truth = compare(own, expected_error(f.noisy[0], f)).expected;
    EXPECT_GT(truth, 0.05);
}

TEST(ErrorEstimate, TheDenominatorIsTheDenoisedImagesBoxMean) {
    // A strong denoiser turns a firefly into a small bright blob that is in z_A and z_B but
    // not in the reference. Divided by the blob's own brightness (50^2), its error would all
    // but vanish; the denominator is the 5x5 box mean of z_bar instead: (50 + 24 * 0.5) / 25.
    KnownFrame f(8, 8, 0.0f, 9, /*noise_free_denoiser=*/true);
    const size_t n = size_t(f.width) * f.height, blob = 3 * f.width + 4;
    for (size_t i = 0; i < 3 * n; ++i) f.truth[i] = 0.5f;
    for (int h = 0; h < 2; ++h) f.noisy[h] = f.truth, f.denoised[h] = f.truth;
    for (int h = 0; h < 2; ++h)
        for (int c = 0; c < 3; ++c) f.denoised[h][3 * blob + c] = 50.0f;
    const Halves h(f);
    std::vector<float> e(n);
    estimate_error(e.data(), HalfImage::Denoised, h.a, h.b, h.relative);
    const double d = (50.0 + 24 * 0.5) / 25.0;
    EXPECT_NEAR(e[blob], 49.5 * 49.5 / (d * d + 1e-2), 1e-4 * e[blob]);
    EXPECT_GT(e[blob], 100.0 * 49.5 * 49.5 / (50.0 * 50.0 + 1e-2));
    EXPECT_EQ(e[blob + 1], 0.0f);
    // Near the border the box's rows and columns are replicated.
    const double corner = 0.5;  // no blob within 2 pixels of (0, 0)
    EXPECT_FLOAT_EQ(h.relative[0], float(1.0 / (3.0 * (corner * corner + 1e-2))));
    const std::vector<float> expected = expected_error(f.denoised[0], f);
    EXPECT_NEAR(expected[blob], e[blob], 1e-4 * e[blob]) << "test helper disagrees";
}

TEST(ErrorEstimate, MaskedMeanCountsOnlyMaskedPixels) {
    const std::vector<float> map = {1, 2, 3, 4};
    const std::vector<unsigned char> mask = {1, 0, 0, 1};
    EXPECT_DOUBLE_EQ(masked_mean(map, &mask), 2.5);
    EXPECT_DOUBLE_EQ(masked_mean(map, nullptr), 2.5);
    const std::vector<unsigned char> none = {0, 0, 0, 0};
    EXPECT_DOUBLE_EQ(masked_mean(map, &none), 0.0);
}

// Mean estimate over one tile of a per-pixel map.
double tile_mean(const std::vector<float>& map, int width, int height, int tile, int t) {
    const int tx = (width + tile - 1) / tile;
    const int x0 = (t % tx) * tile, y0 = (t / tx) * tile;
    double sum = 0.0;
    int n = 0;
    for (int y = y0; y < std::min(height, y0 + tile); ++y)
        for (int x = x0; x < std::min(width, x0 + tile); ++x)
            sum += map[size_t(y) * width + x], ++n;
    return sum / n;
}

TEST(SafetyNet, IsNeverEstimatedWorseThanTheDenoisedImageOnAnyTile) {
    const KnownFrame f(70, 50, 0.5f, 9);  // tiles of 16: the last row and column are partial
    const Halves h(f);
    const size_t n = size_t(f.width) * f.height;
    // A "correction" that is good in some places and bad in others.
    std::vector<float> ga = planar(f.noisy[0]), gb = planar(f.noisy[1]);
    for (size_t i = 0; i < 3 * n; ++i) {
        const float t = f.truth[i % n * 3 + i / n];
        if ((i % n) % 3 == 0) ga[i] = gb[i] = t;  // perfect pixels
    }
    const int tile = 16;
    const std::vector<float> w =
        safety_net(ga.data(), gb.data(), h.a, h.b, h.relative, tile).weights;
    ASSERT_EQ(w.size(), size_t(5 * 4));
    std::vector<float> blended_a = ga, blended_b = gb;
    apply_safety_net(blended_a.data(), h.a, w, tile);
    apply_safety_net(blended_b.data(), h.b, w, tile);
    std::vector<float> ea(n), eb(n), da(n), db(n);
    estimate_error(ea.data(), blended_a.data(), h.a, h.b, h.relative);
    estimate_error(eb.data(), blended_b.data(), h.b, h.a, h.relative);
    estimate_error(da.data(), HalfImage::Denoised, h.a, h.b, h.relative);
    estimate_error(db.data(), HalfImage::Denoised, h.b, h.a, h.relative);
    for (int t = 0; t < int(w.size()); ++t) {
        EXPECT_GE(w[size_t(t)], 0.0f);
        EXPECT_LE(w[size_t(t)], 1.0f);
        const double blended =
            tile_mean(ea, f.width, f.height, tile, t) + tile_mean(eb, f.width, f.height, tile, t);
        const double denoised =
            tile_mean(da, f.width, f.height, tile, t) + tile_mean(db, f.width, f.height, tile, t);
        EXPECT_LE(blended, denoised + 1e-5 * std::abs(denoised)) << "tile " << t;
    }
}

TEST(SafetyNet, KeepsAGoodCorrectionAndDropsABadOne) {
    const KnownFrame f(64, 64, 0.5f, 10);
    const Halves h(f);
    const std::vector<float> truth = planar(f.truth);
    std::vector<float> garbage = planar(f.denoised[0]);
    for (float& v : garbage) v += 30.0f;
    const SafetyNet good = safety_net(truth.data(), truth.data(), h.a, h.b, h.relative, 16);
    EXPECT_FALSE(good.whole_frame_denoised);
    for (float alpha : good.weights) EXPECT_GT(alpha, 0.8f);
    const SafetyNet bad = safety_net(garbage.data(), garbage.data(), h.a, h.b, h.relative, 16);
    EXPECT_TRUE(bad.whole_frame_denoised);
    for (float alpha : bad.weights) EXPECT_EQ(alpha, 0.0f);
    // Where the correction changed nothing there is nothing to choose: keep it.
    const std::vector<float> za = planar(f.denoised[0]), zb = planar(f.denoised[1]);
    const SafetyNet same = safety_net(za.data(), zb.data(), h.a, h.b, h.relative, 16);
    EXPECT_FALSE(same.whole_frame_denoised);
    for (float alpha : same.weights) EXPECT_EQ(alpha, 1.0f);
}

// True relMSE of tile t (of `tile`^2 pixels) of the average of two planar halves.
double tile_relmse(const KnownFrame& f, const std::vector<float>& a, const std::vector<float>& b,
                   int tile, int t) {
    const size_t n = size_t(f.width) * f.height;
    const int tx = (f.width + tile - 1) / tile;
    const int x0 = (t % tx) * tile, y0 = (t / tx) * tile;
    double sum = 0.0;
    int count = 0;
    for (int y = y0; y < std::min(f.height, y0 + tile); ++y)
        for (int x = x0; x < std::min(f.width, x0 + tile); ++x) {
            const size_t i = size_t(y) * f.width + x;
            double m = 0.0;
            for (int c = 0; c < 3; ++c) m += f.truth[3 * i + c] / 3.0;
            for (int c = 0; c < 3; ++c) {
                const double v = 0.5 * (a[c * n + i] + b[c * n + i]) - f.truth[3 * i + c];
                sum += v * v / (m * m + 1e-2), ++count;
            }
        }
    return sum / count;
}

TEST(SafetyNet, ASampleBothHalvesShareDoesNotKeepACorrectionThatCopiesTheNoise) {
    // A correction that is perfect but on one tile, where it copies each half's noisy image.
    // In that tile both halves have a firefly at the same pixel (a bright path both seeds
    // happened to find, which the reference does not have): against the other half's
    // uncapped noisy image, copying it looks thousands of times better than the denoised
    // image there, and outweighs the noise copied over the rest of the tile. (Against the
    // capped one the copied firefly is so wrong that the whole frame goes back.)
    KnownFrame f(64, 64, 0.5f, 11, /*noise_free_denoiser=*/true);
    const int tile = 16, bad_tile = 5;  // tile (1, 1)
    const size_t n = size_t(f.width) * f.height, firefly = 20 * size_t(f.width) + 21;
    for (int h = 0; h < 2; ++h)  // a denoiser 20 % too bright: a correction has much to win
        for (size_t i = 0; i < 3 * n; ++i) f.denoised[h][i] = 1.2f * f.truth[i];
    for (int h = 0; h < 2; ++h)
        for (int c = 0; c < 3; ++c) f.noisy[h][3 * firefly + c] = 400.0f + 20.0f * float(h);
    std::vector<float> ga = planar(f.truth), gb = planar(f.truth);
    const std::vector<float> ya = planar(f.noisy[0]), yb = planar(f.noisy[1]);
    for (int y = 16; y < 32; ++y)
        for (int x = 16; x < 32; ++x)
            for (int c = 0; c < 3; ++c) {
                const size_t i = c * n + size_t(y) * f.width + x;
                ga[i] = ya[i], gb[i] = yb[i];
            }
    const Halves h(f);
    const SafetyNet net = safety_net(ga.data(), gb.data(), h.a, h.b, h.relative, tile);
    EXPECT_LT(net.weights[bad_tile], 0.05f);
    std::vector<float> blended_a = ga, blended_b = gb;
    apply_safety_net(blended_a.data(), h.a, net.weights, tile);
    apply_safety_net(blended_b.data(), h.b, net.weights, tile);
    const std::vector<float> za = planar(f.denoised[0]), zb = planar(f.denoised[1]);
    EXPECT_LE(tile_relmse(f, blended_a, blended_b, tile, bad_tile),
              tile_relmse(f, za, zb, tile, bad_tile));
}

TEST(SafetyNet, AFrameTheCorrectionDoesNotClearlyImproveGoesBackWhole) {
    // A correction that differs from the denoised image by a little independent noise of its
    // own: some tiles' estimates favour it by chance, but over the frame the estimate cannot
    // tell it better, so every tile gets the denoised image.
    const KnownFrame f(96, 96, 0.5f, 12, /*noise_free_denoiser=*/true);
    std::vector<float> ga = planar(f.denoised[0]), gb = planar(f.denoised[1]);
    std::mt19937 rng(3);
    std::normal_distribution<float> jitter(0.0f, 0.02f);
    for (float& v : ga) v *= 1.0f + jitter(rng);
    for (float& v : gb) v *= 1.0f + jitter(rng);
    const Halves h(f);
    const SafetyNet net = safety_net(ga.data(), gb.data(), h.a, h.b, h.relative, 16);
    EXPECT_TRUE(net.whole_frame_denoised);
    for (float alpha : net.weights) EXPECT_EQ(alpha, 0.0f);
}

}  // namespace
}  // namespace sspc::testing
