// SPDX-License-Identifier: GPL-3.0-or-later
// Blender multilayer pass naming and the choice of noisy/denoised/feature passes (issue 3).
#include "sspc/exr/blender_passes.hpp"
#include "sspc/oiio/image_buffers.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

using sspc::exr::PassRequest;
using sspc::exr::ResolvedPasses;

// A spec whose channels are `pass`.R/G/B(/A) etc. for each listed pass.
OIIO::ImageSpec spec_with(const std::vector<std::pair<std::string, std::string>>& passes) {
    std::vector<std::string> names;
    for (const auto& [pass, channels] : passes)
        for (char c : channels) names.push_back(pass + "." + c);
    OIIO::ImageSpec spec(8, 8, int(names.size()), OIIO::TypeFloat);
    spec.channelnames = names;
    return spec;
}

OIIO::ImageSpec blender_spec(bool cycles_denoised) {
    std::vector<std::pair<std::string, std::string>> passes = {
        {"Composite.Combined", "RGBA"},        {"ViewLayer.Combined", "RGBA"},
        {"ViewLayer.Denoising Albedo", "RGB"}, {"ViewLayer.Denoising Normal", "XYZ"},
        {"ViewLayer.Denoising Depth", "Z"},    {"ViewLayer.AO", "RGB"}};
    if (cycles_denoised) passes.push_back({"ViewLayer.Noisy Image", "RGBA"});
    return spec_with(passes);
}

TEST(BlenderPasses, ChannelNamesSplitFromTheRightSoLayerNamesMayHoldDots) {
    const auto parts = sspc::exr::split_channel_name("My.Layer.Denoising Albedo.R");
    EXPECT_EQ(parts.layer, "My.Layer");
    EXPECT_EQ(parts.pass, "Denoising Albedo");
    EXPECT_EQ(parts.channel, "R");
    EXPECT_EQ(parts.full_pass(), "My.Layer.Denoising Albedo");
    EXPECT_EQ(sspc::exr::split_channel_name("R").full_pass(), "");
}

TEST(BlenderPasses, ViewLayersAreListedInFileOrderWithoutComposite) {
    OIIO::ImageSpec spec = spec_with({{"Composite.Combined", "RGBA"},
                                      {"Front.Combined", "RGBA"},
                                      {"Back.Combined", "RGBA"},
                                      {"Front.AO", "RGB"}});
    EXPECT_EQ(sspc::exr::view_layers(spec.channelnames),
              (std::vector<std::string>{"Front", "Back"}));
    EXPECT_TRUE(sspc::exr::view_layers(spec_with({{"", "RGBA"}}).channelnames).empty());
}

TEST(BlenderPasses, PassChannelsComeInRgbaOrderWhateverTheFileOrder) {
    const OIIO::ImageSpec spec = spec_with({{"VL.Combined", "ABGR"}, {"VL.Normal", "ZYX"}});
    const std::vector<int> rgba = sspc::exr::pass_channels(spec.channelnames, "VL.Combined");
    EXPECT_EQ(rgba, (std::vector<int>{3, 2, 1, 0}));
    EXPECT_EQ(sspc::exr::pass_channels(spec.channelnames, "VL.Normal"),
              (std::vector<int>{6, 5, 4}));
    EXPECT_TRUE(sspc::exr::pass_channels(spec.channelnames, "VL.Missing").empty());
}

TEST(BlenderPasses, WithoutNoisyImageNoisyIsCombinedAndDenoisedIsComposite) {
    ResolvedPasses r;
    std::string error;
    ASSERT_TRUE(sspc::exr::resolve_passes(blender_spec(false).channelnames, "a.exr", "ViewLayer",
                                          {}, r, error))
        << error;
    EXPECT_EQ(r[sspc::BufferKind::Noisy], "ViewLayer.Combined");
    EXPECT_EQ(r[sspc::BufferKind::Denoised], "Composite.Combined");
    EXPECT_EQ(r[sspc::BufferKind::Albedo], "ViewLayer.Denoising Albedo");
    EXPECT_EQ(r[sspc::BufferKind::Normal], "ViewLayer.Denoising Normal");
    EXPECT_EQ(r[sspc::BufferKind::Depth], "");       // depth only when wanted (use_depth)
    EXPECT_EQ(r[sspc::BufferKind::Visibility], "");  // visibility only when wanted
}

TEST(BlenderPasses, WithNoisyImageNoisyIsNoisyImageAndDenoisedIsCombined) {
    ResolvedPasses r;
    std::string error;
    ASSERT_TRUE(sspc::exr::resolve_passes(blender_spec(true).channelnames, "a.exr", "ViewLayer", {},
                                          r, error))
        << error;
    EXPECT_EQ(r[sspc::BufferKind::Noisy], "ViewLayer.Noisy Image");
    EXPECT_EQ(r[sspc::BufferKind::Denoised], "ViewLayer.Combined");
}

TEST(BlenderPasses, EitherBlendersNameOfTheAmbientOcclusionPassFindsIt) {
    // Up to 4.5 the pass is "AO", from 5.0 "Ambient Occlusion".
    PassRequest request;
    request.wanted[size_t(sspc::BufferKind::Visibility)] = true;
    const OIIO::ImageSpec older = blender_spec(true);
    const OIIO::ImageSpec newer = spec_with({{"ViewLayer.Combined", "RGBA"},
                                             {"ViewLayer.Noisy Image", "RGBA"},
                                             {"ViewLayer.Denoising Albedo", "RGB"},
                                             {"ViewLayer.Denoising Normal", "XYZ"},
                                             {"ViewLayer.Ambient Occlusion", "RGB"}});
    for (const char* name : {"AO", "Ambient Occlusion"}) {
        request.visibility_pass = name;
        ResolvedPasses r;
        std::string error;
        ASSERT_TRUE(
            sspc::exr::resolve_passes(older.channelnames, "a.exr", "ViewLayer", request, r, error))
            << error;
        EXPECT_EQ(r[sspc::BufferKind::Visibility], "ViewLayer.AO");
        ASSERT_TRUE(
            sspc::exr::resolve_passes(newer.channelnames, "b.exr", "ViewLayer", request, r, error))
            << error;
        EXPECT_EQ(r[sspc::BufferKind::Visibility], "ViewLayer.Ambient Occlusion");
    }
}

TEST(BlenderPasses, OverridesAreLookedUpInTheViewLayerThenAsFullNames) {
    PassRequest request;
    request.noisy_pass = "Combined";
    request.denoised_pass = "Composite.Combined";
    request.visibility_pass = "AO";
    request.wanted[size_t(sspc::BufferKind::Depth)] = true;
    request.wanted[size_t(sspc::BufferKind::Visibility)] = true;
    ResolvedPasses r;
    std::string error;
    ASSERT_TRUE(sspc::exr::resolve_passes(blender_spec(true).channelnames, "a.exr", "ViewLayer",
                                          request, r, error))
        << error;
    EXPECT_EQ(r[sspc::BufferKind::Noisy], "ViewLayer.Combined");
    EXPECT_EQ(r[sspc::BufferKind::Denoised], "Composite.Combined");
    EXPECT_EQ(r[sspc::BufferKind::Visibility], "ViewLayer.AO");
    EXPECT_EQ(r[sspc::BufferKind::Depth], "ViewLayer.Denoising Depth");
}

TEST(BlenderPasses, MissingAlbedoIsAnErrorNamingTheFileAndThePass) {
    const OIIO::ImageSpec spec = spec_with({{"Composite.Combined", "RGBA"},
                                            {"ViewLayer.Combined", "RGBA"},
                                            {"ViewLayer.Denoising Normal", "XYZ"}});
    ResolvedPasses r;
    std::string error;
    EXPECT_FALSE(
        sspc::exr::resolve_passes(spec.channelnames, "seed_a.exr", "ViewLayer", {}, r, error));
    EXPECT_EQ(error,
              "seed_a.exr: no pass 'ViewLayer.Denoising Albedo' (have: Composite.Combined, "
              "ViewLayer.Combined, ViewLayer.Denoising Normal); render with the view layer's "
              "Denoising Data passes, or leave the albedo out (use_albedo off: "
              "--no-use-albedo)");
}

TEST(BlenderPasses, UnknownViewLayerAndUnknownOverrideAreErrors) {
    ResolvedPasses r;
    std::string error;
    EXPECT_FALSE(
        sspc::exr::resolve_passes(blender_spec(false).channelnames, "a.exr", "Nope", {}, r, error));
    EXPECT_NE(error.find("a.exr: no view layer 'Nope' (have: ViewLayer)"), std::string::npos)
        << error;
    PassRequest request;
    request.visibility_pass = "Shadow";
    request.wanted[size_t(sspc::BufferKind::Visibility)] = true;
    EXPECT_FALSE(sspc::exr::resolve_passes(blender_spec(false).channelnames, "a.exr", "ViewLayer",
                                           request, r, error));
    EXPECT_NE(error.find("no pass 'ViewLayer.Shadow'"), std::string::npos) << error;
}

TEST(BlenderPasses, LoadPassReadsOnlyThatPassAsFloatNamedBySuffix) {
    const OIIO::ImageBuf normal = sspc::oiio::load_pass(sspc::test::example_file("example_A.exr"),
                                                        "ViewLayer.Denoising Normal");
    ASSERT_FALSE(normal.has_error()) << normal.geterror();
    EXPECT_EQ(normal.nchannels(), 3);
    EXPECT_EQ(normal.spec().channelnames, (std::vector<std::string>{"X", "Y", "Z"}));
    EXPECT_EQ(normal.spec().format, OIIO::TypeFloat);
    EXPECT_EQ(normal.spec().width, 128);
    const OIIO::ImageBuf combined =
        sspc::oiio::load_pass(sspc::test::example_file("example_A.exr"), "ViewLayer.Combined");
    ASSERT_FALSE(combined.has_error()) << combined.geterror();
    EXPECT_EQ(combined.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_EQ(combined.spec().alpha_channel, 3);
}

TEST(BlenderPasses, LoadPassOfAMissingPassNamesFileAndPass) {
    const OIIO::ImageBuf buf =
        sspc::oiio::load_pass(sspc::test::example_file("example_A.exr"), "ViewLayer.Noisy Image");
    ASSERT_TRUE(buf.has_error());
    EXPECT_NE(buf.geterror().find("example_A.exr: no pass 'ViewLayer.Noisy Image'"),
              std::string::npos);
}

}  // namespace
