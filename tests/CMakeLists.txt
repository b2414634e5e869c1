find_package(GTest REQUIRED)
include(GoogleTest)

# The engine's unit tests (no file I/O).
add_executable(sspc_core_tests
    test_combination.cpp
    test_correct.cpp
    test_error_estimate.cpp
    test_metrics.cpp
    test_model_selection.cpp
    test_parameter_network.cpp
    test_patch_grid.cpp
)
target_link_libraries(sspc_core_tests PRIVATE sspc::core hwy::hwy GTest::gtest_main)
gtest_discover_tests(sspc_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core TIMEOUT 300)

# The engine at numerical extremes (ctest -L extremes).
add_subdirectory(extremes)

# The OpenImageIO operator and the sspc command, and the end-to-end tests that read real
# renders through it (only when oiio_plugin was built).
if(TARGET sspc_cli)
    add_subdirectory(oiio_plugin)
    add_subdirectory(end_to_end)
endif()

# The Python module (only when bindings/ was built).
if(TARGET sspc_python)
    add_subdirectory(python)
endif()

# The Blender add-on's tests: only where Blender is installed and the Python module is built.
find_program(SSPC_BLENDER_EXECUTABLE blender)
if(SSPC_BLENDER_EXECUTABLE AND TARGET sspc_python)
    add_subdirectory(blender)
endif()
