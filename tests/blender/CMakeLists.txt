# SPDX-License-Identifier: GPL-3.0-or-later
# The Blender add-on's tests, run in real Blender (label `blender`; ctest -L blender):
#   blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_<name>.py
# Each test gets a scratch folder in the build tree, used for its renders, its own
# BLENDER_USER_SCRIPTS (where the add-on gets installed) and BLENDER_USER_CONFIG, so that
# nothing touches ~/.config/blender. RUN_SERIAL: one Blender at a time (they render).
# Included from tests/CMakeLists.txt only when Blender is found (SSPC_BLENDER_EXECUTABLE)
# and the sspc_python target exists.

get_target_property(sspc_python_dir sspc_python SSPC_PYTHON_BUILD_DIR)
if(NOT sspc_python_dir)
    set(sspc_python_dir ${CMAKE_BINARY_DIR}/python)
endif()

set(blender_tests install panel render_frame compositor cancel render_animation cli)
if(TARGET sspc_cli)
    list(APPEND blender_tests correct_files)  # compares with the sspc command
endif()

foreach(name IN LISTS blender_tests)
    set(scratch ${CMAKE_CURRENT_BINARY_DIR}/${name})
    add_test(NAME blender_${name}
        COMMAND ${SSPC_BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
                --python ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py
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
    set_tests_properties(blender_${name} PROPERTIES
        LABELS blender
        TIMEOUT ${timeout}
        RUN_SERIAL TRUE
        ENVIRONMENT "${env}"
        ENVIRONMENT_MODIFICATION "${env_mod}")
endforeach()
