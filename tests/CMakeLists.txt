# SPDX-License-Identifier: GPL-3.0-or-later
find_package(GTest REQUIRED)
include(GoogleTest)

# Adds the label "fast" to the tests gtest_discover_tests(... TEST_LIST list_var) found, beside
# their `label`: "fast" marks the subset scripts/test.sh also runs in the sanitizer build
# (build-asan). gtest_discover_tests' PROPERTIES cannot carry a list of labels (CMake 3.25
# splits it), so this sets them in a script ctest reads after the discovered tests.
function(sspc_label_fast list_var label)
    set(script "${CMAKE_CURRENT_BINARY_DIR}/${list_var}_labels.cmake")
    file(WRITE "${script}"
         "if(${list_var})\n"
         "    set_tests_properties(\${${list_var}} PROPERTIES LABELS \"${label};fast\")\n"
         "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

# The engine's unit tests (no file I/O).
add_executable(sspc_core_tests
    test_blocked_convolution.cpp
    test_combination.cpp
    test_correct.cpp
    test_error_estimate.cpp
    test_metrics.cpp
    test_model_selection.cpp
    test_parameter_network.cpp
    test_patch_grid.cpp
    test_temporal_history.cpp
    test_warm_start.cpp
    test_weight_gradient.cpp
)
target_link_libraries(sspc_core_tests PRIVATE sspc::core_internals hwy::hwy GTest::gtest_main)
# Fast: all but the tests that run full corrections again and again (CorrectDeterminism, and
# the two auto tests that train every candidate of three frames or twice on 16 tiles): under
# ASan each takes minutes, and on a loaded machine past any timeout, which tests the load, not
# the code. The normal build runs them all.
set(slow_core_tests "CorrectDeterminism.*:AutoPreset.TriesThePapersWindowOnlyWhenTheSmallerOneLoses:AutoPreset.ARefitThatDoesWorseOnTheHeldOutTilesGivesWayToTheHeldOutNetworks")
gtest_discover_tests(sspc_core_tests TEST_FILTER "-${slow_core_tests}" DISCOVERY_TIMEOUT 60
    TEST_LIST sspc_fast_core_tests PROPERTIES LABELS core TIMEOUT 300)
sspc_label_fast(sspc_fast_core_tests core)
gtest_discover_tests(sspc_core_tests TEST_FILTER "${slow_core_tests}" DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS core TIMEOUT 300)

# The engine at numerical extremes (ctest -L extremes).
add_subdirectory(extremes)

# The OpenImageIO operator and the sspc command, and the end-to-end tests that read real
# renders through it (only when oiio_plugin was built).
if(TARGET sspc_cli AND TARGET sspc_oiio)
    add_subdirectory(oiio_plugin)
    add_subdirectory(end_to_end)
endif()

# The project's .venv (scripts/install_deps.sh): official Blender as the bpy module, pyoidn.
set(SSPC_BPY_PYTHON ${PROJECT_SOURCE_DIR}/.venv/bin/python CACHE FILEPATH
    "A Python with bpy (Blender as a module) and pyoidn: the add-on's and sspc.oidn's tests")

# The Python module (only when bindings/ was built).
if(TARGET sspc_python)
    add_subdirectory(python)
endif()

# The Blender add-on's tests: where a Blender (the executable, or official Blender as the bpy
# module in the project's .venv) and the Python module are.
find_program(SSPC_BLENDER_EXECUTABLE blender)
if(TARGET sspc_python)
    add_subdirectory(blender)
endif()

# The pip route and the Blender extension package (ctest -L packaging): a wheel built by
# pyproject.toml, repaired, installed into fresh environments, and the extension made from it.
if(TARGET sspc_python)
    add_subdirectory(packaging)
endif()

# The render-farm route on a one-node Slurm cluster on loopback (ctest -L farm): needs Debian's
# Blender executable, the Python module and root (scripts/install_deps.sh installs munge and
# slurm-wlm).
if(TARGET sspc_python AND SSPC_BLENDER_EXECUTABLE)
    add_subdirectory(farm)
endif()
