// SPDX-License-Identifier: GPL-3.0-or-later
// The `sspc` command end to end on the example frame (issue 3's Tests section): what the output
// keeps and adds, the separate-file route, and every failure leaving no file behind.
#include <OpenImageIO/color.h>
#include <OpenImageIO/imagebufalgo.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/oiio/image_buffers.hpp"
#include "sspc/sspc.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using sspc::test::channel_bits;
using sspc::test::fast_options;
using sspc::test::file_spec;
using sspc::test::run_sspc;
using sspc::test::ScratchDir;
using sspc::test::operator+;

const std::string kSeedA = sspc::test::example_file("example_A.exr");
const std::string kSeedB = sspc::test::example_file("example_B.exr");
const std::string kReference = sspc::test::example_file("example_ref.exr");

// Writes `file` with the channels of `source`, each pass renamed per `renames` (full pass
// names, e.g. {"ViewLayer.Combined", "ViewLayer.Noisy Image"}); other channels kept.
void write_renamed(const std::string& source, const std::string& file,
                   const std::vector<std::pair<std::string, std::string>>& renames) {
    OIIO::ImageBuf buf(source);
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeFloat)) << buf.geterror();
    for (std::string& name : buf.specmod().channelnames) {
        const auto parts = sspc::exr::split_channel_name(name);
        for (const auto& [from, to] : renames)
            if (parts.full_pass() == from) name = to + "." + parts.channel;
    }
    ASSERT_TRUE(buf.write(file)) << buf.geterror();
}

// Writes `file` with only the channels of `source` whose full pass name is not in `drop`.
void write_without(const std::string& source, const std::string& file,
                   const std::vector<std::string>& drop) {
    OIIO::ImageBuf buf(source);
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeFloat));
    std::vector<int> keep;
    for (int c = 0; c < buf.nchannels(); ++c) {
        const std::string pass =
            sspc::exr::split_channel_name(buf.spec().channelnames[size_t(c)]).full_pass();
        if (std::find(drop.begin(), drop.end(), pass) == drop.end()) keep.push_back(c);
    }
    OIIO::ImageBuf out;
    ASSERT_TRUE(OIIO::ImageBufAlgo::channels(out, buf, int(keep.size()), keep));
    ASSERT_TRUE(out.write(file)) << out.geterror();
}

// Writes pass `pass` of `source` as a single-layer file (channels R G B A / X Y Z).
void write_pass(const std::string& source, const std::string& pass, const std::string& file) {
    const OIIO::ImageBuf buf = sspc::oiio::load_pass(source, pass);
    ASSERT_FALSE(buf.has_error()) << buf.geterror();
    ASSERT_TRUE(buf.write(file)) << buf.geterror();
}

// Whether a file can be created in `dir` (tried, then removed).
bool can_create_file_in(const std::string& dir) {
    const std::string probe = dir + "/.sspc_write_probe";
    const int fd = open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) return false;
    close(fd);
    unlink(probe.c_str());
    return true;
}

// The failure contract: a non-zero exit, an error naming `expected`, no file left behind.
void expect_clean_failure(const sspc::test::CommandResult& r, const ScratchDir& dir,
                          const std::vector<std::string>& files_before,
                          const std::string& expected) {
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("sspc: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_EQ(dir.entries(), files_before) << "a failed run left a file behind";
}

// One multilayer run shared by the tests that inspect an output.
class SspcOutput : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_ = std::make_unique<ScratchDir>();
        output_ = dir_->file("out.exr");
        report_ = dir_->file("report.json");
        result_ = std::make_unique<sspc::test::CommandResult>(
            run_sspc(std::vector<std::string>{kSeedA, kSeedB, "-o", output_, "--preset", "fast",
                                              "--reference", kReference, "--report", report_} +
                     fast_options()));
    }
    static void TearDownTestSuite() {
        result_.reset();
        dir_.reset();
    }
    void SetUp() override { ASSERT_EQ(result_->exit_code, 0) << result_->err; }
    static std::unique_ptr<ScratchDir> dir_;
    static std::unique_ptr<sspc::test::CommandResult> result_;
    static std::string output_, report_;
};
std::unique_ptr<ScratchDir> SspcOutput::dir_;
std::unique_ptr<sspc::test::CommandResult> SspcOutput::result_;
std::string SspcOutput::output_, SspcOutput::report_;

TEST_F(SspcOutput, EveryChannelOfSeedASurvivesBitExactly) {
    const OIIO::ImageSpec seed = file_spec(kSeedA);
    ASSERT_EQ(seed.nchannels, 22);
    for (const std::string& channel : seed.channelnames)
        EXPECT_EQ(channel_bits(output_, channel), channel_bits(kSeedA, channel)) << channel;
}

TEST_F(SspcOutput, CorrectedPassIsAddedWithTheNoisyAlpha) {
    const OIIO::ImageSpec out = file_spec(output_);
    EXPECT_EQ(out.nchannels, 22 + 4);
    for (const char* c : {"R", "G", "B"}) {
        const std::vector<float> v =
            sspc::test::channel_values(output_, std::string("ViewLayer.SSPC.") + c);
        ASSERT_EQ(v.size(), 128u * 128u) << c;
        for (float x : v) ASSERT_TRUE(std::isfinite(x) && x >= 0.0f);
        EXPECT_NE(channel_bits(output_, std::string("ViewLayer.SSPC.") + c),
                  channel_bits(kSeedA, std::string("ViewLayer.Combined.") + c));
    }
    EXPECT_EQ(channel_bits(output_, "ViewLayer.SSPC.A"),
              channel_bits(kSeedA, "ViewLayer.Combined.A"));
}

TEST_F(SspcOutput, SeedAMetadataIsKeptAndSspcMetadataRecordsTheOptions) {
    const OIIO::ImageSpec seed = file_spec(kSeedA), out = file_spec(output_);
    for (const OIIO::ParamValue& p : seed.extra_attribs) {
        const OIIO::ParamValue* kept = out.find_attribute(p.name());
        ASSERT_NE(kept, nullptr) << p.name();
        EXPECT_EQ(kept->get_string(), p.get_string()) << p.name();
    }
    EXPECT_EQ(out.get_string_attribute("sspc:version"), sspc::version());
    EXPECT_EQ(out.get_string_attribute("sspc:preset"), "fast");
    EXPECT_EQ(out.get_int_attribute("sspc:epochs"), 1);
    EXPECT_EQ(out.get_int_attribute("sspc:window"), 5);
    EXPECT_EQ(out.get_int_attribute("sspc:hidden_layers"), 2);
    EXPECT_EQ(out.get_int_attribute("sspc:hidden_width"), 16);  // from the preset
    EXPECT_EQ(out.get_string_attribute("sspc:setting"), "D");
    EXPECT_EQ(out.get_string_attribute("sspc:seed"), "0");
    EXPECT_EQ(out.get_string_attribute("sspc:view_layers"), "ViewLayer");
    EXPECT_EQ(out.get_string_attribute("sspc:ViewLayer:features"), "albedo, normal");
}

TEST_F(SspcOutput, ReferencePrintsRelMseOfNoisyDenoisedAndCorrected) {
    // The printed noisy figure is sspc::relmse of (yA + yB) / 2 against the reference.
    const std::vector<float> ya_r = sspc::test::channel_values(kSeedA, "ViewLayer.Combined.R");
    ASSERT_FALSE(ya_r.empty());
    std::vector<float> mean(128 * 128 * 3), ref(128 * 128 * 3);
    const char* rgb[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        const std::string ch = std::string("ViewLayer.Combined.") + rgb[c];
        const auto ya = sspc::test::channel_values(kSeedA, ch);
        const auto yb = sspc::test::channel_values(kSeedB, ch);
        const auto r = sspc::test::channel_values(kReference, ch);
        for (size_t i = 0; i < ya.size(); ++i) {
            mean[size_t(c) * ya.size() + i] = 0.5f * (ya[i] + yb[i]);
            ref[size_t(c) * ya.size() + i] = r[i];
        }
    }
    const double expected = sspc::relmse(sspc::ImageView::planar(mean.data(), 128, 128, 3),
                                         sspc::ImageView::planar(ref.data(), 128, 128, 3));
    const std::string& out = result_->out;
    for (const char* row : {"relMSE", "noisy     (yA+yB)/2", "denoised  (zA+zB)/2", "corrected"})
        EXPECT_NE(out.find(row), std::string::npos) << out;
    const size_t at = out.find("noisy     (yA+yB)/2");
    ASSERT_NE(at, std::string::npos);
    const double printed = std::strtod(out.c_str() + at + 19, nullptr);
    EXPECT_NEAR(printed, expected, 1e-5 * expected) << out;
}

TEST_F(SspcOutput, ReportHoldsTheEngineReportAndTheMetrics) {
    std::ifstream in(report_);
    const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const char* key :
         {"\"sspc_version\"", "\"view_layers\"", "\"loss_per_epoch\"", "\"timings\"",
          "\"features\"", "\"metrics\"", "\"relmse\"", "\"psnr\"", "\"smape\"", "\"noisy_a\""})
        EXPECT_NE(json.find(key), std::string::npos) << key;
}

TEST_F(SspcOutput, SeparateFilesGiveTheSameResultAsTheMultilayerRoute) {
    ScratchDir dir;
    std::vector<std::string> args;
    for (const auto& [seed, half] : {std::pair{kSeedA, "a"}, std::pair{kSeedB, "b"}}) {
        const std::pair<const char*, const char*> passes[] = {
            {"noisy", "ViewLayer.Combined"},
            {"denoised", "Composite.Combined"},
            {"albedo", "ViewLayer.Denoising Albedo"},
            {"normal", "ViewLayer.Denoising Normal"}};
        for (const auto& [kind, pass] : passes) {
            const std::string file = dir.file(std::string(kind) + "_" + half + ".exr");
            write_pass(seed, pass, file);
            args.insert(args.end(), {std::string("--") + kind + "-" + half, file});
        }
    }
    const std::string out = dir.file("separate.exr");
    const auto r =
        run_sspc(args + std::vector<std::string>{"-o", out, "--preset", "fast"} + fast_options());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* c : {"R", "G", "B", "A"})
        EXPECT_EQ(channel_bits(out, std::string("SSPC.") + c),
                  channel_bits(output_, std::string("ViewLayer.SSPC.") + c))
            << c;
}

#ifdef SSPC_HAVE_OCIO
const char* const kBlenderConfig = "/usr/share/blender/datafiles/colormanagement/config.ocio";

// The R G B of passes `passes` of `buf` converted from colour space `from` to `to`, in place.
void convert_passes(OIIO::ImageBuf& buf, const std::vector<std::string>& passes,
                    const std::string& from, const std::string& to, OIIO::ColorConfig& config) {
    for (const std::string& pass : passes) {
        const std::vector<int> rgb = sspc::exr::pass_channels(buf.spec().channelnames, pass);
        ASSERT_GE(rgb.size(), 3u) << pass;
        OIIO::ImageBuf colour, converted;
        ASSERT_TRUE(OIIO::ImageBufAlgo::channels(colour, buf, 3, {rgb[0], rgb[1], rgb[2]}));
        ASSERT_TRUE(
            OIIO::ImageBufAlgo::colorconvert(converted, colour, from, to, false, "", "", &config))
            << converted.geterror();
        std::vector<float> plane(size_t(buf.spec().width) * size_t(buf.spec().height));
        for (int c = 0; c < 3; ++c) {
            OIIO::ROI roi = buf.roi();
            roi.chbegin = c;
            roi.chend = c + 1;
            ASSERT_TRUE(converted.get_pixels(roi, OIIO::TypeFloat, plane.data()));
            roi.chbegin = rgb[size_t(c)];
            roi.chend = rgb[size_t(c)] + 1;
            ASSERT_TRUE(buf.set_pixels(roi, OIIO::TypeFloat, plane.data()));
        }
    }
}

TEST_F(SspcOutput, ColorspaceConvertsInputsToSceneLinearAndTheResultBack) {
    // Seeds stored in ACEScg must give the scene-linear run's result, stored in ACEScg.
    if (!fs::exists(kBlenderConfig)) GTEST_SKIP() << "no Blender OpenColorIO config";
    OIIO::ColorConfig config(kBlenderConfig);
    ScratchDir dir;
    const std::vector<std::string> colour_passes = {"ViewLayer.Combined", "Composite.Combined",
                                                    "ViewLayer.Denoising Albedo"};
    for (const auto& [seed, name] : {std::pair{kSeedA, "a.exr"}, std::pair{kSeedB, "b.exr"}}) {
        OIIO::ImageBuf buf(seed);
        ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeFloat));
        convert_passes(buf, colour_passes, "Linear", "Linear ACEScg", config);
        ASSERT_TRUE(buf.write(dir.file(name))) << buf.geterror();
    }
    const std::string out = dir.file("out.exr");
    const char* saved = std::getenv("OCIO");
    const std::string saved_value = saved ? saved : "";
    setenv("OCIO", kBlenderConfig, 1);
    const auto r =
        run_sspc(std::vector<std::string>{dir.file("a.exr"), dir.file("b.exr"), "-o", out,
                                          "--preset", "fast", "--colorspace", "Linear ACEScg"} +
                 fast_options());
    saved ? setenv("OCIO", saved_value.c_str(), 1) : unsetenv("OCIO");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(file_spec(out).get_string_attribute("sspc:colorspace"), "Linear ACEScg");

    OIIO::ImageBuf result(out);
    ASSERT_TRUE(result.read(0, 0, true, OIIO::TypeFloat));
    convert_passes(result, {"ViewLayer.SSPC"}, "Linear ACEScg", "Linear", config);
    const std::vector<int> rgb =
        sspc::exr::pass_channels(result.spec().channelnames, "ViewLayer.SSPC");
    const char* names[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        const std::vector<float> linear =
            sspc::test::channel_values(output_, std::string("ViewLayer.SSPC.") + names[c]);
        ASSERT_EQ(linear.size(), 128u * 128u);
        for (int y = 0; y < 128; ++y)
            for (int x = 0; x < 128; ++x) {
                const float expected = linear[size_t(y) * 128 + size_t(x)];
                ASSERT_NEAR(result.getchannel(x, y, 0, rgb[size_t(c)]), expected,
                            1e-3f * std::max(1.0f, std::abs(expected)))
                    << names[c] << " at " << x << ", " << y;
            }
    }
}
#endif

TEST(SspcCommand, ReplaceCombinedWritesTheResultIntoCombinedAndKeepsTheNoisyOriginal) {
    ScratchDir dir;
    const std::string out = dir.file("out.exr");
    const auto r = run_sspc(
        std::vector<std::string>{kSeedA, kSeedB, "-o", out, "--replace-combined"} + fast_options());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* c : {"R", "G", "B"})
        EXPECT_EQ(channel_bits(out, std::string("ViewLayer.Combined.") + c),
                  channel_bits(out, std::string("ViewLayer.SSPC.") + c));
    // Combined was the noisy image here (no Noisy Image pass): kept under Blender's name for it.
    for (const char* c : {"R", "G", "B", "A"})
        EXPECT_EQ(channel_bits(out, std::string("ViewLayer.Noisy Image.") + c),
                  channel_bits(kSeedA, std::string("ViewLayer.Combined.") + c));
    EXPECT_EQ(channel_bits(out, "ViewLayer.Combined.A"),
              channel_bits(kSeedA, "ViewLayer.Combined.A"));
    EXPECT_EQ(channel_bits(out, "Composite.Combined.R"),
              channel_bits(kSeedA, "Composite.Combined.R"));
    EXPECT_EQ(file_spec(out).get_int_attribute("sspc:replace_combined"), 1);
}

TEST(SspcCommand, ReplaceCombinedKeepsACyclesDenoisedCombinedAsDenoised) {
    // A Cycles-denoised layout: Noisy Image is the noisy render, Combined the denoised one.
    ScratchDir dir;
    const std::vector<std::pair<std::string, std::string>> cycles = {
        {"ViewLayer.Combined", "ViewLayer.Noisy Image"},
        {"Composite.Combined", "ViewLayer.Combined"}};
    write_renamed(kSeedA, dir.file("a.exr"), cycles);
    write_renamed(kSeedB, dir.file("b.exr"), cycles);
    const std::string out = dir.file("out.exr");
    const auto r = run_sspc(std::vector<std::string>{dir.file("a.exr"), dir.file("b.exr"), "-o",
                                                     out, "--replace-combined"} +
                            fast_options());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* c : {"R", "G", "B", "A"})
        EXPECT_EQ(channel_bits(out, std::string("ViewLayer.Denoised.") + c),
                  channel_bits(kSeedA, std::string("Composite.Combined.") + c));
    EXPECT_NE(file_spec(out)
                  .get_string_attribute("sspc:ViewLayer:inputs")
                  .find("noisy_a=" + dir.file("a.exr") + ": ViewLayer.Noisy Image"),
              std::string::npos);
}

TEST(SspcCommand, ViewLayerAllCorrectsEveryViewLayer) {
    ScratchDir dir;
    for (const auto& [seed, name] : {std::pair{kSeedA, "a.exr"}, std::pair{kSeedB, "b.exr"}}) {
        OIIO::ImageBuf buf(seed), second;
        ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeFloat));
        std::vector<int> channels;
        std::vector<std::string> names;
        for (int c = 0; c < buf.nchannels(); ++c) {
            const std::string& n = buf.spec().channelnames[size_t(c)];
            if (n.rfind("ViewLayer.", 0) != 0) continue;
            channels.push_back(c);
            names.push_back("Second" + n.substr(9));
        }
        ASSERT_TRUE(
            OIIO::ImageBufAlgo::channels(second, buf, int(channels.size()), channels, {}, names));
        OIIO::ImageBuf both = OIIO::ImageBufAlgo::channel_append(buf, second);
        ASSERT_TRUE(both.write(dir.file(name))) << both.geterror();
    }
    const std::string out = dir.file("out.exr");
    const auto r = run_sspc(std::vector<std::string>{dir.file("a.exr"), dir.file("b.exr"), "-o",
                                                     out, "--view-layer", "all"} +
                            fast_options());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(channel_bits(out, "ViewLayer.SSPC.R").size(), 128u * 128u);
    EXPECT_EQ(channel_bits(out, "Second.SSPC.R").size(), 128u * 128u);
    // In the order of the file's channels, which OpenEXR sorts by name.
    EXPECT_EQ(file_spec(out).get_string_attribute("sspc:view_layers"), "Second, ViewLayer");
}

TEST(SspcCommand, MissingPassIsAnErrorNamingTheFileAndThePass) {
    ScratchDir dir;
    const std::string seed = dir.file("seed_a.exr");
    write_without(kSeedA, seed, {"ViewLayer.Denoising Albedo"});
    const auto before = dir.entries();
    const auto r = run_sspc(std::vector<std::string>{seed, kSeedB, "-o", dir.file("out.exr")} +
                            fast_options());
    expect_clean_failure(r, dir, before, seed + ": no pass 'ViewLayer.Denoising Albedo' (have: ");
}

TEST(SspcCommand, SeedFilesOfDifferentResolutionsAreAnError) {
    ScratchDir dir;
    const std::string small = dir.file("small_b.exr");
    OIIO::ImageBuf b(kSeedB);
    ASSERT_TRUE(OIIO::ImageBufAlgo::resize(b, "", 0, OIIO::ROI(0, 64, 0, 64)).write(small));
    const auto before = dir.entries();
    const auto r = run_sspc(std::vector<std::string>{kSeedA, small, "-o", dir.file("out.exr")} +
                            fast_options());
    expect_clean_failure(r, dir, before, small + " is 64x64+0+0 but " + kSeedA + " is 128x128+0+0");
}

TEST(SspcCommand, SeparateFileOfTheWrongSizeIsAnError) {
    ScratchDir dir;
    const std::string albedo = dir.file("albedo_b.exr");
    const OIIO::ImageBuf full = sspc::oiio::load_pass(kSeedB, "ViewLayer.Denoising Albedo");
    ASSERT_TRUE(OIIO::ImageBufAlgo::resize(full, "", 0, OIIO::ROI(0, 100, 0, 128)).write(albedo));
    const auto before = dir.entries();
    const auto r = run_sspc(
        std::vector<std::string>{kSeedA, kSeedB, "--albedo-b", albedo, "-o", dir.file("out.exr")} +
        fast_options());
    expect_clean_failure(r, dir, before, albedo + " is 100x128+0+0 but " + kSeedA);
}

TEST(SspcCommand, InputThatIsNotAnExrIsAnError) {
    ScratchDir dir;
    const std::string text = dir.file("notes.exr");
    std::ofstream(text) << "not an image\n";
    const std::string png = dir.file("seed_a.png");
    ASSERT_TRUE(sspc::oiio::load_pass(kSeedA, "ViewLayer.Combined").write(png));
    const auto before = dir.entries();
    auto r = run_sspc(std::vector<std::string>{text, kSeedB, "-o", dir.file("out.exr")} +
                      fast_options());
    expect_clean_failure(r, dir, before, text + ": cannot read");
    r = run_sspc(std::vector<std::string>{png, kSeedB, "-o", dir.file("out.exr")} + fast_options());
    expect_clean_failure(r, dir, before, png + ": cannot read: not an OpenEXR file");
}

TEST(SspcCommand, TruncatedExrIsAnError) {
    ScratchDir dir;
    const std::string truncated = dir.file("truncated.exr");
    {
        std::ifstream in(kSeedA, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    const auto before = dir.entries();
    const auto r = run_sspc(std::vector<std::string>{truncated, kSeedB, "-o", dir.file("out.exr")} +
                            fast_options());
    expect_clean_failure(r, dir, before, truncated + ": cannot read pixels");
}

TEST(SspcCommand, OutputDirectoryThatDoesNotExistIsAnError) {
    ScratchDir dir;
    const auto before = dir.entries();
    const std::string out = dir.file("missing/out.exr");
    const auto r = run_sspc(std::vector<std::string>{kSeedA, kSeedB, "-o", out} + fast_options());
    expect_clean_failure(r, dir, before, out + ": cannot create a file in");
}

TEST(SspcCommand, OutputDirectoryThatIsNotWritableIsAnError) {
    ScratchDir dir;
    std::string locked = dir.file("locked");
    fs::create_directory(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    if (can_create_file_in(locked)) {  // root ignores permissions, but sysfs refuses it too
        if (!fs::is_directory("/sys") || can_create_file_in("/sys"))
            GTEST_SKIP() << "no directory this user cannot write to";
        locked = "/sys";
    }
    const auto before = dir.entries();
    const std::string out = locked + "/out.exr";
    const auto r = run_sspc(std::vector<std::string>{kSeedA, kSeedB, "-o", out} + fast_options());
    expect_clean_failure(r, dir, before, out + ": cannot create a file in '" + locked + "'");
    EXPECT_FALSE(fs::exists(out));
}

TEST(SspcCommand, OutputNamingAnInputIsRefused) {
    ScratchDir dir;
    const std::string seed = dir.file("seed_a.exr");
    fs::copy_file(kSeedA, seed);
    const auto before = dir.entries();
    const auto r = run_sspc(std::vector<std::string>{seed, kSeedB, "-o", seed} + fast_options());
    expect_clean_failure(r, dir, before, "is also an input; refusing to overwrite it");
    EXPECT_EQ(channel_bits(seed, "ViewLayer.Combined.R"),
              channel_bits(kSeedA, "ViewLayer.Combined.R"));
    EXPECT_EQ(file_spec(seed).nchannels, 22);
}

TEST(SspcCommand, InterruptLeavesNoOutputFile) {
    ScratchDir dir, logs;
    const auto before = dir.entries();
    const int pid = sspc::test::start_sspc(
        {kSeedA, kSeedB, "-o", dir.file("out.exr"), "--preset", "paper", "--threads", "2"},
        logs.path());
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    kill(pid_t(pid), SIGINT);
    EXPECT_EQ(sspc::test::wait_for(pid), 128 + SIGINT);
    EXPECT_EQ(dir.entries(), before);
}

TEST(SspcCommand, UnknownOptionIsAUsageError) {
    const auto r = run_sspc({kSeedA, kSeedB, "-o", "x.exr", "--epoch", "3"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown option '--epoch'"), std::string::npos) << r.err;
}

TEST(SspcCommand, HelpListsEveryPresetAndExitsZero) {
    const auto r = run_sspc({"--help"});
    EXPECT_EQ(r.exit_code, 0);
    for (const std::string& name : sspc::preset_names())
        EXPECT_NE(r.out.find(name + ": "), std::string::npos) << name;
}

#ifdef SSPC_HAVE_OCIO
// Whether sspc will find an OpenColorIO config ($OCIO or Blender's on Debian).
bool have_ocio_config() {
    const char* env = std::getenv("OCIO");
    return (env && *env) || fs::exists("/usr/share/blender/datafiles/colormanagement/config.ocio");
}

TEST(SspcCommand, PreviewShowsNoisyDenoisedCorrectedAndReferenceSideBySide) {
    if (!have_ocio_config()) GTEST_SKIP() << "no OpenColorIO config";
    ScratchDir dir;
    const std::string preview = dir.file("preview.png");
    const auto r =
        run_sspc(std::vector<std::string>{kSeedA, kSeedB, "-o", dir.file("out.exr"), "--reference",
                                          kReference, "--preview", preview} +
                 fast_options());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const OIIO::ImageSpec spec = file_spec(preview);
    EXPECT_EQ(spec.width, 4 * 128 + 3 * 4);
    EXPECT_EQ(spec.height, 128);
    EXPECT_EQ(spec.format, OIIO::TypeUInt8);
}

TEST(SspcCommand, UnknownColorspaceIsAnErrorListingTheConfigsSpaces) {
    if (!have_ocio_config()) GTEST_SKIP() << "no OpenColorIO config";
    ScratchDir dir;
    const auto before = dir.entries();
    const auto r = run_sspc(std::vector<std::string>{kSeedA, kSeedB, "-o", dir.file("out.exr"),
                                                     "--colorspace", "NoSuchSpace"} +
                            fast_options());
    expect_clean_failure(r, dir, before, "no colour space 'NoSuchSpace'");
}
#endif

}  // namespace

namespace {

TEST_F(SspcOutput, TheReportHoldsTheReferenceFreeEstimatesLabelledAsSuch) {
    std::ifstream in(report_);
    const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t estimates = json.find("\"estimates\": {");
    EXPECT_NE(
        json.find("\"what\": \"reference-free estimated relMSE of half-budget images", estimates),
        std::string::npos)
        << json;
    EXPECT_NE(json.find("\"valid\": true"), std::string::npos);
}

TEST(SspcCommand, AutoPresetSaysWhatItChoseAndUsesTheSafetyNet) {
    ScratchDir dir;
    const auto r = run_sspc(
        std::vector<std::string>{kSeedA, kSeedB, "-o", dir.file("out.exr"), "--preset", "auto",
                                 "--epochs", "1", "--hidden-width", "8", "--time-budget", "0.001"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("auto chose window 13, 8x8 network"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("then refitted on every tile"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("estimated relMSE of each half alone (half the samples, no reference; "
                         "in-sample, optimistic for the correction): noisy "),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("; safety net: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("back to the denoised image"), std::string::npos) << r.err;
}

TEST(SspcCommand, PaperSaysItCanBeWorseAndOffersTheSafetyNet) {
    ScratchDir dir;
    std::vector<std::string> options = fast_options();
    options.pop_back();  // "-q": the notes are what is tested
    const auto paper =
        run_sspc(std::vector<std::string>{kSeedA, kSeedB, "-o", dir.file("paper.exr")} + options);
    ASSERT_EQ(paper.exit_code, 0) << paper.err;
    EXPECT_NE(paper.err.find("no safety net (preset paper): the output can be worse than the "
                             "denoised input"),
              std::string::npos)
        << paper.err;
    EXPECT_NE(paper.err.find("--safety-net keeps the denoised image"), std::string::npos);
    const auto net = run_sspc(
        std::vector<std::string>{kSeedA, kSeedB, "-o", dir.file("net.exr"), "--safety-net"} +
        options);
    ASSERT_EQ(net.exit_code, 0) << net.err;
    EXPECT_EQ(net.err.find("no safety net"), std::string::npos) << net.err;
    EXPECT_NE(net.err.find("; safety net: "), std::string::npos) << net.err;
}

TEST(SspcCommand, AutoWithoutRefitKeepsTheHeldOutCorrection) {
    ScratchDir dir;
    const auto r = run_sspc(std::vector<std::string>{
        kSeedA, kSeedB, "-o", dir.file("out.exr"), "--preset", "auto", "--epochs", "1",
        "--hidden-width", "8", "--time-budget", "0.001", "--no-refit"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.find("refitted"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("estimated relMSE of each half alone (half the samples, no reference; "
                         "held out): noisy "),
              std::string::npos)
        << r.err;
}

TEST(SspcCommand, TimeBudgetMustBeANonNegativeNumber) {
    const auto r = run_sspc({kSeedA, kSeedB, "-o", "x.exr", "--time-budget", "-1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("bad option: time_budget must be >= 0 (got -1)"), std::string::npos)
        << r.err;
}

TEST(SspcCommand, EarlyStoppingWithoutHeldOutIsAUsageErrorNamingTheOption) {
    const auto r = run_sspc({kSeedA, kSeedB, "-o", "x.exr", "--early-stopping-patience", "3"});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("early_stopping_patience needs held_out"), std::string::npos) << r.err;
}

// stderr here is a file, as in a farm log: progress comes as lines, not a redrawn bar.
TEST(SspcCommand, ProgressReachesALogAsLines) {
    ScratchDir dir;
    const auto r =
        run_sspc({kSeedA, kSeedB, "-o", dir.file("out.exr"), "--preset", "fast", "--epochs", "2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("sspc: ViewLayer:  40% epoch 1/2, "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("sspc: ViewLayer: 100% "), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\r'), std::string::npos) << "a terminal's bar in a log";
    const auto quiet = run_sspc(
        {kSeedA, kSeedB, "-o", dir.file("quiet.exr"), "--preset", "fast", "--epochs", "1", "-q"});
    EXPECT_EQ(quiet.err, "");
}

TEST(SspcCommand, OneSeedFileGivenTwiceIsRefusedAndNothingIsWritten) {
    ScratchDir dir;
    const std::string out = dir.file("out.exr");
    const auto r = run_sspc({kSeedA, kSeedA, "-o", out, "--preset", "fast", "--epochs", "1"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("name the same file"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SspcCommand, ACopyOfSeedAAsSeedBIsRefusedAndNothingIsWritten) {
    ScratchDir dir;
    const std::string copy = dir.file("copy_of_A.exr"), out = dir.file("out.exr");
    std::filesystem::copy_file(kSeedA, copy);
    const auto r = run_sspc({kSeedA, copy, "-o", out, "--preset", "fast", "--epochs", "1"});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("noisy_a and noisy_b are the same image"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
    const auto allowed = run_sspc({kSeedA, copy, "-o", out, "--preset", "fast", "--epochs", "1",
                                   "--allow-dependent-halves", "-q"});
    EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
}

TEST(SspcCommand, AFormerSpellingIsAUsageErrorNamingTheNewOne) {
    const auto r = run_sspc({kSeedA, kSeedB, "-o", "x.exr", "--no-albedo"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown option '--no-albedo' (now --no-use-albedo)"), std::string::npos)
        << r.err;
}

}  // namespace
