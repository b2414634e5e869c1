// SPDX-License-Identifier: GPL-3.0-or-later
// Damaged and inconsistent input files (issue 7): each must give an error naming the file (and
// the pass where one is at fault), never a crash, and no output file. The bad files are made at
// test time from the example frame: truncated at several points, empty, with a wrong magic
// number, with a patched header declaring a huge data window, and with passes missing, short
// of channels or of another size in seed B.
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/oiio/image_buffers.hpp"
#include "test_support.hpp"

namespace {

using sspc::test::fast_options;
using sspc::test::run_sspc_in_process;
using sspc::test::ScratchDir;
using sspc::test::operator+;

const std::string kSeedA = sspc::test::example_file("example_A.exr");
const std::string kSeedB = sspc::test::example_file("example_B.exr");

std::string read_bytes(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

// The offset just past the header of a single-part EXR: magic and version (8 bytes), then
// attributes "name\0type\0<int32 size><value>" up to an empty name. Returns 0 if malformed.
size_t exr_header_end(const std::string& bytes) {
    size_t at = 8;
    while (at < bytes.size()) {
        if (bytes[at] == '\0') return at + 1;
        const size_t name_end = bytes.find('\0', at);
        const size_t type_end = bytes.find('\0', name_end + 1);
        if (type_end == std::string::npos || type_end + 4 > bytes.size()) return 0;
        std::int32_t size = 0;
        std::memcpy(&size, bytes.data() + type_end + 1, 4);
        at = type_end + 5 + size_t(size);
    }
    return 0;
}

// `bytes` with the header attribute `name` (a box2i: dataWindow or displayWindow) replaced.
std::string with_window(std::string bytes, const std::string& name, std::int32_t xmin,
                        std::int32_t ymin, std::int32_t xmax, std::int32_t ymax) {
    const std::string key = name + std::string("\0box2i\0", 7);
    const size_t at = bytes.find(key);
    EXPECT_NE(at, std::string::npos) << "no " << name << " attribute";
    if (at == std::string::npos) return bytes;
    const std::int32_t box[4] = {xmin, ymin, xmax, ymax};
    std::memcpy(bytes.data() + at + key.size() + 4, box, sizeof box);
    return bytes;
}

// Seed A with channel `drop` (a full channel name) left out, written by OIIO.
void write_without_channel(const std::string& file, const std::string& drop) {
    OIIO::ImageBuf buf(kSeedA);
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeFloat)) << buf.geterror();
    std::vector<int> keep;
    for (int c = 0; c < buf.nchannels(); ++c)
        if (buf.spec().channelnames[size_t(c)] != drop) keep.push_back(c);
    ASSERT_EQ(keep.size() + 1, size_t(buf.nchannels())) << "no channel " << drop;
    OIIO::ImageBuf out;
    ASSERT_TRUE(OIIO::ImageBufAlgo::channels(out, buf, int(keep.size()), keep));
    ASSERT_TRUE(out.write(file)) << out.geterror();
}

// The failure contract: the command's code (run in this process: the printing of its
// errors is test_sspc_command's) fails with exit status 1 and every one of `expected` in its
// error, and no file is created or left behind in `dir` (the output goes there).
void expect_refused(const std::vector<std::string>& args, const ScratchDir& dir,
                    const std::vector<std::string>& expected) {
    const std::vector<std::string> before = dir.entries();
    const sspc::file_route::RunResult r = run_sspc_in_process(
        args + std::vector<std::string>{"-o", dir.file("out.exr")} + fast_options());
    EXPECT_EQ(r.exit_code, 1) << r.error;
    for (const std::string& part : expected)
        EXPECT_NE(r.error.find(part), std::string::npos) << "'" << part << "' not in: " << r.error;
    EXPECT_EQ(dir.entries(), before) << "a refused run left a file behind";
}

TEST(MalformedFiles, TruncatedSeedIsAnErrorNamingTheFileAtEveryCutPoint) {
    const std::string bytes = read_bytes(kSeedA);
    const size_t header = exr_header_end(bytes);
    ASSERT_GT(header, 8u);
    // The 128 scanlines in ZIP blocks of 16: 8 chunks, whose 8-byte offsets follow the header.
    const std::string short_table = ": its data window needs at least 8 chunks but the file has ";
    struct Cut {
        size_t at;
        std::string expected;
    };
    // Inside the magic number, after magic and version, inside the header, one byte before its
    // end, at its end, inside the chunk offset table, inside the pixel data, one byte short.
    for (const Cut& cut :
         {Cut{3, ": cannot read"}, Cut{8, ": cannot read"}, Cut{200, ": cannot read"},
          Cut{header - 1, ": cannot read"}, Cut{header, short_table + "0 bytes left"},
          Cut{header + 20, short_table + "20 bytes left"},
          Cut{bytes.size() / 2, ": cannot read pixels"},
          Cut{bytes.size() - 1, ": cannot read pixels"}}) {
        SCOPED_TRACE("cut at byte " + std::to_string(cut.at) + " of " +
                     std::to_string(bytes.size()));
        ScratchDir dir;
        const std::string seed = dir.file("truncated_a.exr");
        write_bytes(seed, bytes.substr(0, cut.at));
        expect_refused({seed, kSeedB}, dir, {seed + cut.expected});
    }
}

TEST(MalformedFiles, TruncatedSeedBNamesTheFileAndThePassItFailedOn) {
    ScratchDir dir;
    const std::string seed = dir.file("truncated_b.exr");
    const std::string bytes = read_bytes(kSeedB);
    write_bytes(seed, bytes.substr(0, bytes.size() / 2));  // the header is intact
    expect_refused({kSeedA, seed}, dir, {seed + ": cannot read pass 'ViewLayer."});
}

TEST(MalformedFiles, EmptySeedIsAnErrorSayingSo) {
    ScratchDir dir;
    const std::string seed = dir.file("empty_b.exr");
    write_bytes(seed, "");
    expect_refused({kSeedA, seed}, dir, {seed + ": the file is empty (0 bytes)"});
}

TEST(MalformedFiles, WrongMagicNumberIsAnErrorNamingTheFile) {
    ScratchDir dir;
    const std::string seed = dir.file("wrong_magic_a.exr");
    std::string bytes = read_bytes(kSeedA);
    ASSERT_EQ(bytes.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));  // EXR's magic number
    bytes[0] = 'X';
    write_bytes(seed, bytes);
    expect_refused({seed, kSeedB}, dir, {seed + ": cannot read", "not an OpenEXR file"});
}

TEST(MalformedFiles, DataWindowOfTwoToTheThirtyIsRefusedBeforeOpenExrReadsTheFile) {
    ScratchDir dir;
    const std::string seed = dir.file("huge_a.exr");
    write_bytes(seed,
                with_window(read_bytes(kSeedA), "dataWindow", 0, 0, (1 << 30) - 1, (1 << 30) - 1));
    expect_refused({seed, kSeedB}, dir,
                   {seed + ": the data window 1073741824x1073741824+0+0 holds "
                           "1152921504606846976 pixels, more than the limit of 268435456"});
}

TEST(MalformedFiles, ChunkTableLongerThanTheFileIsRefusedBeforeOpenExrAllocatesIt) {
    // 2^24 scanlines need 2^20 ZIP blocks, 8 MB of offsets, in a 600 KB file; OpenEXR would
    // allocate the table before finding the file short. Under a raised pixel limit, so that
    // the table is what is checked.
    ScratchDir dir;
    const std::string seed = dir.file("tall_a.exr");
    write_bytes(seed, with_window(read_bytes(kSeedA), "dataWindow", 0, 0, 127, (1 << 24) - 1));
    expect_refused({seed, kSeedB, "--max-pixels", "1000000000000"}, dir,
                   {seed + ": its data window needs at least 1048576 chunks but the file has "});
}

TEST(MalformedFiles, DataWindowOverThePixelLimitIsRefusedBeforeAnythingIsAllocated) {
    // 65536 x 65536 passes OpenEXR's header check; reading it would need 378 GB.
    ScratchDir dir;
    const std::string seed = dir.file("huge_b.exr");
    write_bytes(seed, with_window(read_bytes(kSeedB), "dataWindow", 0, 0, 65535, 65535));
    const std::string window = ": the data window 65536x65536+0+0 holds 4294967296 pixels";
    expect_refused({kSeedA, seed}, dir,
                   {seed + window + ", more than the limit of 268435456 (--max-pixels)"});
    // As a separate file, read by load_image(), and as seed A, read by the base-image reader.
    expect_refused({kSeedA, kSeedB, "--albedo-b", seed}, dir, {seed + window});
    expect_refused({seed, kSeedB}, dir, {seed + window});
}

TEST(MalformedFiles, RaisedPixelLimitStillRefusesAWindowLargerThanTheMemory) {
    ScratchDir dir;
    const std::string seed = dir.file("huge_a.exr");
    write_bytes(seed, with_window(read_bytes(kSeedA), "dataWindow", 0, 0, 65535, 65535));
    expect_refused({seed, kSeedB, "--max-pixels", "1000000000000"}, dir,
                   {seed + ": the data window 65536x65536+0+0 holds 4294967296 pixels; reading "
                           "them needs ",
                    "GB of memory"});
}

TEST(MalformedFiles, PixelLimitIsTheOneGivenOnTheCommandLine) {
    ScratchDir dir;
    expect_refused({kSeedA, kSeedB, "--max-pixels", "16383"}, dir,
                   {kSeedA + ": the data window 128x128+0+0 holds 16384 pixels, more than the "
                             "limit of 16383"});
    const auto r =
        run_sspc_in_process({kSeedA, kSeedB, "-o", dir.file("out.exr"), "--max-pixels", "0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.error, "--max-pixels needs a whole number >= 1 (got '0')");
}

TEST(MalformedFiles, LoadersRefuseAnOversizedWindowNamingTheFileAndThePass) {
    ScratchDir dir;
    const std::string seed = dir.file("huge.exr");
    write_bytes(seed, with_window(read_bytes(kSeedA), "dataWindow", 0, 0, 65535, 65535));
    const OIIO::ImageBuf pass = sspc::oiio::load_pass(seed, "ViewLayer.Combined");
    ASSERT_TRUE(pass.has_error());
    const std::string pass_error = pass.geterror();
    EXPECT_NE(pass_error.find(seed + ": the data window 65536x65536+0+0"), std::string::npos)
        << pass_error;
    EXPECT_NE(pass_error.find("(pass 'ViewLayer.Combined')"), std::string::npos) << pass_error;
    const OIIO::ImageBuf image = sspc::oiio::load_image(seed);
    ASSERT_TRUE(image.has_error());
    const std::string image_error = image.geterror();
    EXPECT_NE(image_error.find(seed + ": the data window 65536x65536+0+0"), std::string::npos)
        << image_error;
    // The limit is the caller's: the example frame's 16384 pixels are over a limit of 100.
    const OIIO::ImageBuf small = sspc::oiio::load_pass(kSeedA, "ViewLayer.Combined", 100);
    ASSERT_TRUE(small.has_error());
    EXPECT_NE(small.geterror().find("more than the limit of 100"), std::string::npos);
}

TEST(MalformedFiles, PassMissingFromSeedBIsAnErrorNamingSeedBAndThePass) {
    ScratchDir dir;
    const std::string seed = dir.file("seed_b.exr");
    OIIO::ImageBuf buf(kSeedB);
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeFloat));
    std::vector<int> keep;
    for (int c = 0; c < buf.nchannels(); ++c)
        if (sspc::exr::split_channel_name(buf.spec().channelnames[size_t(c)]).full_pass() !=
            "ViewLayer.Denoising Normal")
            keep.push_back(c);
    OIIO::ImageBuf out;
    ASSERT_TRUE(OIIO::ImageBufAlgo::channels(out, buf, int(keep.size()), keep));
    ASSERT_TRUE(out.write(seed)) << out.geterror();
    expect_refused({kSeedA, seed}, dir, {seed + ": no pass 'ViewLayer.Denoising Normal' (have: "});
}

TEST(MalformedFiles, PassWithTwoChannelsInsteadOfThreeIsAnErrorNamingTheFileAndThePass) {
    ScratchDir dir;
    const std::string albedo = dir.file("albedo_rg.exr");
    write_without_channel(albedo, "ViewLayer.Denoising Albedo.B");
    expect_refused({albedo, kSeedB}, dir,
                   {albedo + ": ViewLayer.Denoising Albedo has channels R, G but the albedo needs "
                             "R, G, B"});
    const std::string normal = dir.file("normal_xy.exr");
    write_without_channel(normal, "ViewLayer.Denoising Normal.Z");
    expect_refused({normal, kSeedB}, dir,
                   {normal + ": ViewLayer.Denoising Normal has channels X, Y but the normal "
                             "needs X, Y, Z"});
}

TEST(MalformedFiles, SeedBWithAnotherDataWindowIsAnErrorNamingBothFiles) {
    ScratchDir dir;
    const std::string seed = dir.file("shifted_b.exr");
    // The same pixels 8 columns to the right: a valid file, but not the same frame as A.
    write_bytes(seed, with_window(read_bytes(kSeedB), "dataWindow", 8, 0, 135, 127));
    ASSERT_EQ(sspc::test::file_spec(seed).x, 8) << "the patched file does not read back";
    expect_refused({kSeedA, seed}, dir,
                   {seed + " is 128x128+8+0 but " + kSeedA + " is 128x128+0+0"});
}

}  // namespace
