# SPDX-License-Identifier: GPL-3.0-or-later
# The pip and extension routes (ctest -L packaging), a few minutes: one wheel build and one
# extension zip (packaging.build_extension: README.md's command, scripts/build_extension.py,
# which runs scripts/build_wheel.sh: `pip wheel .` + auditwheel), the fixture of the pytest
# files here: test_wheel.py (a fresh venv of /usr/bin/python3 with the wheel:
# same bits as this build, bad installs) and test_extension.py (a clean bpy 4.5, .venv-bpy-clean,
# installs, runs and uninstalls the extension; Debian's Blender 3.4 refuses it).
# The wheel is built from the source tree (pyproject.toml, into build-wheel/), not from this
# build.
set(packaging_python ${PROJECT_SOURCE_DIR}/.venv-packaging/bin/python)
set(bpy_clean_python ${PROJECT_SOURCE_DIR}/.venv-bpy-clean/bin/python)
foreach(needed ${packaging_python} ${bpy_clean_python})
    if(NOT EXISTS ${needed})
        message(WARNING "${needed} is missing (scripts/install_deps.sh makes it): the packaging "
                        "tests are not registered")
        return()
    endif()
endforeach()
if(NOT SSPC_BLENDER_EXECUTABLE OR NOT TARGET sspc_cli)
    message(WARNING "the packaging tests need Debian's Blender and the sspc command: not "
                    "registered")
    return()
endif()
get_target_property(python sspc_python SSPC_PYTHON_EXECUTABLE)
get_target_property(python_dir sspc_python SSPC_PYTHON_BUILD_DIR)
# README.md's extension command, as written, in the repository root: it builds the wheel
# (scripts/build_wheel.sh) and the extension zip into dist/.
set(dist ${PROJECT_SOURCE_DIR}/dist)
add_test(NAME packaging.build_extension
    COMMAND /usr/bin/python3 scripts/build_extension.py
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# RUN_SERIAL: it compiles the engine on every core.
set_tests_properties(packaging.build_extension PROPERTIES
    LABELS packaging TIMEOUT 1200 RUN_SERIAL TRUE FIXTURES_SETUP packaging_dist)

set(environment
    SSPC_WHEEL_DIR=${dist}
    SSPC_EXTENSION_DIR=${dist}
    SSPC_PYTHON_BUILD_DIR=${python_dir}
    SSPC_CLI=$<TARGET_FILE:sspc_cli>
    SSPC_EXAMPLE_DATA=${PROJECT_SOURCE_DIR}/examples/data
    SSPC_PACKAGING_PYTHON=${packaging_python}
    SSPC_BPY_CLEAN_PYTHON=${bpy_clean_python}
    SSPC_BLENDER_EXECUTABLE=${SSPC_BLENDER_EXECUTABLE}
    PYTHONDONTWRITEBYTECODE=1)
foreach(name wheel extension)
    add_test(NAME packaging.test_${name}
        COMMAND ${CMAKE_COMMAND} -E env ${environment}
                ${python} -m pytest -q -p no:cacheprovider
                ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py
        WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(packaging.test_${name} PROPERTIES LABELS packaging TIMEOUT 600)
endforeach()
# test_wheel's README pip route rebuilds what changed in build-wheel/ (the Python differs):
# RUN_SERIAL too. test_extension renders, as the add-on's Blender tests do.
set_tests_properties(packaging.test_wheel packaging.test_extension PROPERTIES
    FIXTURES_REQUIRED packaging_dist RUN_SERIAL TRUE)
