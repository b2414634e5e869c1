# SPDX-License-Identifier: GPL-3.0-or-later
# Tests of oiio_plugin: Blender pass resolution, the post_correct operator and the sspc command.
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(sspc_oiio_tests
    test_blender_passes.cpp
    test_fuzz_regressions.cpp
    test_malformed_files.cpp
    test_multi_part_files.cpp
    test_output_faults.cpp
    test_post_correct.cpp
    test_post_correct_border_roi.cpp
    test_sspc_command.cpp
    test_support.cpp
)
target_link_libraries(sspc_oiio_tests PRIVATE sspc::oiio sspc::command GTest::gtest_main)
target_compile_definitions(sspc_oiio_tests PRIVATE
    SSPC_CLI_PATH="$<TARGET_FILE:sspc_cli>"
    SSPC_EXAMPLE_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../../examples/data"
    SSPC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    $<$<BOOL:$<TARGET_PROPERTY:sspc_cli,SSPC_HAVE_OCIO>>:SSPC_HAVE_OCIO=1>)
add_dependencies(sspc_oiio_tests sspc_cli)
# Fast (sspc_label_fast, tests/CMakeLists.txt): the pass rules, the damaged files and the output
# faults, which exercise the reading and writing code with few full corrections.
set(fast_oiio_tests "BlenderPasses.*:FuzzRegressions.*:MalformedFiles.*:OutputFaults.*")
gtest_discover_tests(sspc_oiio_tests TEST_FILTER "${fast_oiio_tests}" DISCOVERY_TIMEOUT 60
    TEST_LIST sspc_fast_oiio_tests PROPERTIES LABELS oiio TIMEOUT 300)
sspc_label_fast(sspc_fast_oiio_tests oiio)
gtest_discover_tests(sspc_oiio_tests TEST_FILTER "-${fast_oiio_tests}" DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS oiio TIMEOUT 300)
