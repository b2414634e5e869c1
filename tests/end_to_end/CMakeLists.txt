# SPDX-License-Identifier: GPL-3.0-or-later
# End-to-end tests on real renders (need oiio_plugin to read them).
add_executable(sspc_end_to_end_tests test_example_frame.cpp)
target_link_libraries(sspc_end_to_end_tests PRIVATE sspc::oiio sspc::core GTest::gtest_main)
target_compile_definitions(sspc_end_to_end_tests PRIVATE
    SSPC_EXAMPLE_DATA="${PROJECT_SOURCE_DIR}/examples/data")
# Opt-in: configure with SSPC_DATA=../shared/data in the environment to add the real scenes.
if(DEFINED ENV{SSPC_DATA})
    get_filename_component(sspc_data "$ENV{SSPC_DATA}" ABSOLUTE BASE_DIR "${PROJECT_SOURCE_DIR}")
    target_compile_definitions(sspc_end_to_end_tests PRIVATE SSPC_DATA="${sspc_data}")
endif()
gtest_discover_tests(sspc_end_to_end_tests DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS end_to_end TIMEOUT 900)
