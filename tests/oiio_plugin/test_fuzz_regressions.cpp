// SPDX-License-Identifier: GPL-3.0-or-later
// Inputs found by fuzzing (scripts/fuzz.sh, tests/fuzz/), kept as files in
// tests/oiio_plugin/data/: each once crashed, hung or exhausted memory in the reading path.
// Each must now be refused with an error naming the file, quickly and without allocating by
// what the damaged header declares.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sspc/exr/blender_passes.hpp"
#include "sspc/exr/exr_header_check.hpp"
#include "sspc/oiio/image_buffers.hpp"
#include "test_support.hpp"

namespace {

using sspc::test::fast_options;
using sspc::test::ScratchDir;
using sspc::test::operator+;

std::string fuzz_input(const std::string& name) { return std::string(SSPC_TEST_DATA) + "/" + name; }

// A mutated seed-corpus file (the 8x8 crop of the example frame) whose "Scene" string attribute
// declares 1392508933 bytes in a 3089-byte file. OpenEXR 3.1 allocated and zeroed the whole
// string before finding the file too short: 1.7 GB and 40 s per read under ASan.
TEST(FuzzRegressions, StringAttributeLargerThanTheFileIsRefusedBeforeOpenExrReadsIt) {
    const std::string file = fuzz_input("fuzz_string_attribute_of_1_3_gb.exr");
    const std::string expected = file +
                                 ": header attribute 'Scene' (string) declares 1392508933 bytes "
                                 "but the file has ";
    const std::string problem = sspc::exr::exr_header_problem(file, sspc::exr::kDefaultMaxPixels);
    EXPECT_EQ(problem.rfind(expected, 0), 0u) << problem;
    EXPECT_NE(problem.find("; the file is damaged or truncated"), std::string::npos) << problem;

    ScratchDir dir;
    const sspc::file_route::RunResult r = sspc::test::run_sspc_in_process(
        std::vector<std::string>{file, file, "-o", dir.file("out.exr"),
                                 "--allow-dependent-halves"} +
        fast_options());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.error.rfind(expected, 0), 0u) << r.error;
    EXPECT_TRUE(dir.entries().empty());

    const OIIO::ImageBuf pass = sspc::oiio::load_pass(file, "ViewLayer.Combined");
    ASSERT_TRUE(pass.has_error());
    EXPECT_EQ(pass.geterror().rfind(expected, 0), 0u);
    const OIIO::ImageBuf image = sspc::oiio::load_image(file);
    ASSERT_TRUE(image.has_error());
    EXPECT_EQ(image.geterror().rfind(expected, 0), 0u);
}

// A mutated corpus file whose channel list runs 590 bytes past its declared 843 (a copied part
// repeats channel entries). OpenEXR reads a channel list up to its end marker, not by its
// size, so it took bytes inside a string attribute for the next attribute's header and then
// allocated the 805306376 bytes that header declared. The check follows the list as OpenEXR
// reads it and finds the same declaration.
TEST(FuzzRegressions, ChannelListLongerThanDeclaredIsFollowedAsOpenExrReadsIt) {
    const std::string file = fuzz_input("fuzz_channel_list_longer_than_declared.exr");
    const std::string problem = sspc::exr::exr_header_problem(file, sspc::exr::kDefaultMaxPixels);
    EXPECT_EQ(problem.rfind(file + ": header attribute 'cycles.ViewLayer.synchronization_time' "
                                   "(string) declares 805306376 bytes but the file has ",
                            0),
              0u)
        << problem;
    ScratchDir dir;
    const sspc::file_route::RunResult r = sspc::test::run_sspc_in_process(
        std::vector<std::string>{file, file, "-o", dir.file("out.exr"),
                                 "--allow-dependent-halves"} +
        fast_options());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.error, problem);
    EXPECT_TRUE(dir.entries().empty());
}

}  // namespace
