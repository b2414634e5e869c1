// SPDX-License-Identifier: GPL-3.0-or-later
// Multi-part EXRs, as Blender 5.0 writes a multilayer render (one part per pass): read as the
// channels of all parts (file_parts.hpp), corrected exactly as the one-part file of the same
// passes, and written back in parts, the SSPC pass in a part of its own. And tiled EXRs, which
// are corrected as their scanline twins and written back as scanlines.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/exr/file_parts.hpp"
#include "sspc/oiio/image_buffers.hpp"
#include "test_support.hpp"

namespace {

using sspc::test::fast_options;
using sspc::test::run_sspc;
using sspc::test::ScratchDir;
using sspc::test::operator+;

const std::string kSeedA = sspc::test::example_file("example_A.exr");
const std::string kSeedB = sspc::test::example_file("example_B.exr");

// One part of a file: its name and its channels' samples (as float), by channel name.
struct Part {
    std::string name;
    std::map<std::string, std::vector<float>> channels;
};

std::vector<Part> read_parts(const std::string& file) {
    std::vector<Part> parts;
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(file);
    if (!in) return parts;
    for (int p = 0; in->seek_subimage(p, 0); ++p) {
        const OIIO::ImageSpec spec = in->spec();
        std::vector<float> pixels(spec.image_pixels() * size_t(spec.nchannels));
        EXPECT_TRUE(in->read_image(p, 0, 0, spec.nchannels, OIIO::TypeFloat, pixels.data()));
        Part part{spec.get_string_attribute("oiio:subimagename"), {}};
        for (int c = 0; c < spec.nchannels; ++c) {
            std::vector<float>& v = part.channels[spec.channelnames[size_t(c)]];
            for (size_t i = 0; i < spec.image_pixels(); ++i)
                v.push_back(pixels[i * size_t(spec.nchannels) + size_t(c)]);
        }
        parts.push_back(std::move(part));
    }
    return parts;
}

// Writes the one-part file `source` as Blender 5.0 would: a part per pass, named after it.
void write_as_parts(const std::string& source, const std::string& file) {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(source);
    ASSERT_TRUE(in);
    const OIIO::ImageSpec spec = in->spec();
    std::vector<float> pixels(spec.image_pixels() * size_t(spec.nchannels));
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeFloat, pixels.data()));
    std::vector<OIIO::ImageSpec> specs;
    std::vector<std::vector<float>> data;
    for (const std::string& pass : sspc::exr::pass_names(spec.channelnames)) {
        const std::vector<int> channels = sspc::exr::pass_channels(spec.channelnames, pass);
        OIIO::ImageSpec part(spec.width, spec.height, int(channels.size()), OIIO::TypeFloat);
        part.channelnames.clear();
        for (int c : channels) part.channelnames.push_back(spec.channelnames[size_t(c)]);
        part.attribute("oiio:subimagename", pass);
        part.attribute("compression", "zip");
        if (specs.empty()) part.attribute("Software", "a test standing in for Blender 5.0");
        std::vector<float> v;
        for (size_t i = 0; i < spec.image_pixels(); ++i)
            for (int c : channels) v.push_back(pixels[i * size_t(spec.nchannels) + size_t(c)]);
        specs.push_back(part);
        data.push_back(std::move(v));
    }
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(file);
    ASSERT_TRUE(out->open(file, int(specs.size()), specs.data())) << out->geterror();
    for (size_t p = 0; p < specs.size(); ++p) {
        if (p > 0) ASSERT_TRUE(out->open(file, specs[p], OIIO::ImageOutput::AppendSubimage));
        ASSERT_TRUE(out->write_image(OIIO::TypeFloat, data[p].data())) << out->geterror();
    }
    ASSERT_TRUE(out->close());
}

TEST(MultiPartFiles, AreCorrectedAsTheOnePartFileAndWrittenBackInParts) {
    ScratchDir dir;
    const std::string a = dir.file("parts_A.exr"), b = dir.file("parts_B.exr");
    write_as_parts(kSeedA, a);
    write_as_parts(kSeedB, b);
    const std::vector<Part> input = read_parts(a);
    ASSERT_GT(input.size(), 5u);

    const auto one = run_sspc(std::vector<std::string>{kSeedA, kSeedB, "-o", dir.file("one.exr")} +
                              fast_options());
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const auto parts =
        run_sspc(std::vector<std::string>{a, b, "-o", dir.file("parts.exr")} + fast_options());
    ASSERT_EQ(parts.exit_code, 0) << parts.err;

    const std::vector<Part> output = read_parts(dir.file("parts.exr"));
    ASSERT_EQ(output.size(), input.size() + 1) << "every part, and one for the SSPC pass";
    for (size_t p = 0; p < input.size(); ++p) {
        EXPECT_EQ(output[p].name, input[p].name);
        EXPECT_EQ(output[p].channels, input[p].channels) << input[p].name << " changed";
    }
    const Part& added = output.back();
    EXPECT_EQ(added.name, "ViewLayer.SSPC");
    ASSERT_EQ(added.channels.size(), 4u);
    const std::vector<Part> reference = read_parts(dir.file("one.exr"));
    ASSERT_EQ(reference.size(), 1u);
    for (const auto& [name, values] : added.channels)
        EXPECT_EQ(values, reference[0].channels.at(name))
            << name << " differs from the one-part run";
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(dir.file("parts.exr"));
    EXPECT_EQ(in->spec().get_string_attribute("Software"), "a test standing in for Blender 5.0");
    EXPECT_EQ(in->spec().get_string_attribute("sspc:view_layers"), "ViewLayer");
}

// `source` rewritten tiled (32 x 32 tiles), every channel in its own pixel type.
void write_tiled(const std::string& source, const std::string& file) {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(source);
    ASSERT_TRUE(in);
    OIIO::ImageSpec spec = in->spec();
    std::vector<std::byte> pixels(spec.image_bytes(true));
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeUnknown, pixels.data()));
    spec.tile_width = spec.tile_height = 32;
    spec.tile_depth = 1;
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(file);
    ASSERT_TRUE(out->open(file, spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeUnknown, pixels.data())) << out->geterror();
    ASSERT_TRUE(out->close());
}

TEST(MultiPartFiles, TiledSeedsAreCorrectedAsScanlineOnesAndWrittenAsScanlines) {
    ScratchDir dir;
    const std::string a = dir.file("tiled_A.exr"), b = dir.file("tiled_B.exr");
    write_tiled(kSeedA, a);
    write_tiled(kSeedB, b);
    ASSERT_EQ(OIIO::ImageInput::open(a)->spec().tile_width, 32);
    const auto scanlines = run_sspc(
        std::vector<std::string>{kSeedA, kSeedB, "-o", dir.file("lines.exr")} + fast_options());
    ASSERT_EQ(scanlines.exit_code, 0) << scanlines.err;
    const auto tiled =
        run_sspc(std::vector<std::string>{a, b, "-o", dir.file("tiled.exr")} + fast_options());
    ASSERT_EQ(tiled.exit_code, 0) << tiled.err;
    const std::vector<Part> expected = read_parts(dir.file("lines.exr"));
    const std::vector<Part> output = read_parts(dir.file("tiled.exr"));
    ASSERT_EQ(output.size(), 1u);
    EXPECT_EQ(output[0].channels, expected[0].channels);
    EXPECT_EQ(OIIO::ImageInput::open(dir.file("tiled.exr"))->spec().tile_width, 0);
}

TEST(MultiPartFiles, APassSplitOverTwoPartsIsReadWholeAndPartsOfOtherSizesAreRefused) {
    ScratchDir dir;
    const std::string file = dir.file("odd.exr");
    OIIO::ImageSpec first(8, 8, 2, OIIO::TypeFloat), second(8, 8, 2, OIIO::TypeFloat);
    first.channelnames = {"ViewLayer.Combined.R", "ViewLayer.Combined.G"};
    first.attribute("oiio:subimagename", "one");
    second.channelnames = {"ViewLayer.Combined.B", "ViewLayer.Combined.A"};
    second.attribute("oiio:subimagename", "two");
    const OIIO::ImageSpec specs[] = {first, second};
    const std::vector<float> zeros(8 * 8 * 2, 0.0f), ones(8 * 8 * 2, 1.0f);
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(file);
    ASSERT_TRUE(out->open(file, 2, specs));
    ASSERT_TRUE(out->write_image(OIIO::TypeFloat, zeros.data()));
    ASSERT_TRUE(out->open(file, specs[1], OIIO::ImageOutput::AppendSubimage));
    ASSERT_TRUE(out->write_image(OIIO::TypeFloat, ones.data()));
    ASSERT_TRUE(out->close());
    // Channels are read by name from whichever part holds them.
    const OIIO::ImageBuf pass = sspc::oiio::load_pass(file, "ViewLayer.Combined");
    ASSERT_FALSE(pass.has_error()) << pass.geterror();
    EXPECT_EQ(pass.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
    float rgba[4];
    pass.getpixel(3, 5, rgba, 4);
    EXPECT_EQ(std::vector<float>(rgba, rgba + 4), (std::vector<float>{0, 0, 1, 1}));

    const std::string sizes = dir.file("sizes.exr");
    OIIO::ImageSpec small(4, 4, 2, OIIO::TypeFloat);  // a smaller data window, same display
    small.full_width = small.full_height = 8;
    small.channelnames = second.channelnames;
    small.attribute("oiio:subimagename", "small");
    const OIIO::ImageSpec mixed[] = {first, small};
    out = OIIO::ImageOutput::create(sizes);
    ASSERT_TRUE(out->open(sizes, 2, mixed)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeFloat, zeros.data()));
    ASSERT_TRUE(out->open(sizes, mixed[1], OIIO::ImageOutput::AppendSubimage));
    ASSERT_TRUE(out->write_image(OIIO::TypeFloat, zeros.data()));
    ASSERT_TRUE(out->close());
    sspc::exr::FileParts parts;
    std::string error;
    EXPECT_FALSE(sspc::exr::read_file_parts(sizes, sspc::exr::kDefaultMaxPixels, parts, error));
    EXPECT_EQ(error, sizes +
                         ": part 1 ('small') has another data window than part 0; sspc reads "
                         "parts of one size");
}

}  // namespace
