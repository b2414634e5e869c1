# SPDX-License-Identifier: GPL-3.0-or-later
# The Blender add-on's tests, run in real Blender, in two builds where they are there:
#   label `blender`: the blender executable (Debian's 3.4):
#       blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_<name>.py
#   label `bpy`: official Blender as the bpy module (the project's .venv, pinned by
#       scripts/venv-requirements.txt; Cycles with OpenImageDenoise):
#       .venv/bin/python tests/blender/test_<name>.py
# Each test gets a scratch folder in the build tree, used for its renders, its own
# BLENDER_USER_SCRIPTS (where the add-on gets installed) and BLENDER_USER_CONFIG, so that
# nothing touches ~/.config/blender. RUN_SERIAL: one Blender at a time (they render).

get_target_property(sspc_python_dir sspc_python SSPC_PYTHON_BUILD_DIR)
if(NOT sspc_python_dir)
    set(sspc_python_dir ${CMAKE_BINARY_DIR}/python)
endif()

# Every build runs these; test_cli starts Blender executables (the bpy module has none) and
# test_oidn_route needs Cycles with OpenImageDenoise (Debian's 3.4 has none).
set(common_tests install panel render_frame compositor cancel render_animation versions)
if(TARGET sspc_cli)
    list(APPEND common_tests correct_files)  # compares with the sspc command
endif()

# add_blender_tests(PREFIX LABEL RUNNER... TESTS names...)
function(add_blender_tests prefix label)
    cmake_parse_arguments(arg "" "" "RUNNER;TESTS" ${ARGN})
    foreach(name IN LISTS arg_TESTS)
        set(scratch ${CMAKE_CURRENT_BINARY_DIR}/${prefix}/${name})
        add_test(NAME ${prefix}_${name}
            COMMAND ${arg_RUNNER} ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py
            WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
        set(env
            "SSPC_ADDON_DIR=${PROJECT_SOURCE_DIR}/blender_addon"
            "SSPC_EXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/data"
            "SSPC_TEST_DIR=${scratch}"
            "BLENDER_USER_SCRIPTS=${scratch}/user_scripts"
            "BLENDER_USER_CONFIG=${scratch}/user_config")
        if(TARGET sspc_cli)
            list(APPEND env "SSPC_CLI=$<TARGET_FILE:sspc_cli>")
        endif()
        if(name STREQUAL "install")
            # Finds the module through the add-on preference only: not on PYTHONPATH.
            list(APPEND env "SSPC_TEST_MODULE_DIR=${sspc_python_dir}")
            set(env_mod "PYTHONPATH=unset:")
        else()
            set(env_mod "PYTHONPATH=path_list_prepend:${sspc_python_dir}")
        endif()
        set(timeout 120)
        if(name MATCHES "render_animation|cli")
            set(timeout 240)
        endif()
        set_tests_properties(${prefix}_${name} PROPERTIES
            LABELS ${label}
            TIMEOUT ${timeout}
            RUN_SERIAL TRUE
            ENVIRONMENT "${env}"
            ENVIRONMENT_MODIFICATION "${env_mod}")
    endforeach()
endfunction()

if(SSPC_BLENDER_EXECUTABLE)
    add_blender_tests(blender blender
        RUNNER ${SSPC_BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1 --python
        TESTS ${common_tests} cli)
endif()

# add_bpy_tests(PYTHON LABEL): the bpy tests in the Blender that PYTHON imports as bpy.
function(add_bpy_tests python label)
    execute_process(COMMAND ${python} -c
                        "import bpy, _cycles; print(bpy.app.version_string, end='')"
                    OUTPUT_VARIABLE bpy_version RESULT_VARIABLE bpy_missing ERROR_QUIET)
    if(bpy_missing)
        message(WARNING "${python} does not import bpy (scripts/install_deps.sh makes it): the "
                        "add-on's ${label} tests are not registered")
    else()
        message(STATUS "add-on tests also in bpy ${bpy_version} (${python}; ctest -L ${label})")
        add_blender_tests(${label} ${label} RUNNER ${python} TESTS ${common_tests} oidn_route)
    endif()
endfunction()

if(EXISTS ${SSPC_BPY_PYTHON})
    add_bpy_tests(${SSPC_BPY_PYTHON} bpy)
endif()
# Opt-in: Blender 5.0 (scripts/install_deps.sh --blender-5 makes .venv-blender5, which is used
# when it is there; SSPC_BPY5_PYTHON names another).
set(SSPC_BPY5_PYTHON ${PROJECT_SOURCE_DIR}/.venv-blender5/bin/python CACHE FILEPATH
    "A Python that imports bpy 5.x, for the add-on's opt-in Blender 5 tests (ctest -L bpy5)")
if(EXISTS ${SSPC_BPY5_PYTHON})
    add_bpy_tests(${SSPC_BPY5_PYTHON} bpy5)
endif()
