# SPDX-License-Identifier: GPL-3.0-or-later
# Numerical extremes (issue 7): fireflies, black frames, NaN/Inf in every buffer, denormals,
# degenerate features and sizes, gradients where the weights underflow. Label "extremes".
add_executable(sspc_extremes_tests
    test_firefly_learning_rate.cpp
    test_gradient_extremes.cpp
    test_size_extremes.cpp
    test_value_extremes.cpp
)
target_include_directories(sspc_extremes_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sspc_extremes_tests PRIVATE sspc::core_internals GTest::gtest_main)
gtest_discover_tests(sspc_extremes_tests DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS extremes TIMEOUT 300)

# Float32 against float64 on the example frame (read through the OpenImageIO operator's loader).
if(TARGET sspc::oiio)
    add_executable(sspc_extremes_precision_tests test_float_precision.cpp)
    target_include_directories(sspc_extremes_precision_tests
        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
    target_link_libraries(sspc_extremes_precision_tests
        PRIVATE sspc::oiio sspc::core_internals GTest::gtest_main)
    target_compile_definitions(sspc_extremes_precision_tests
        PRIVATE SSPC_EXAMPLE_DATA="${PROJECT_SOURCE_DIR}/examples/data")
    gtest_discover_tests(sspc_extremes_precision_tests DISCOVERY_TIMEOUT 60
        PROPERTIES LABELS extremes TIMEOUT 300)
endif()
