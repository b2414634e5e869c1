# SPDX-License-Identifier: GPL-3.0-or-later
# Tests of the sspc Python module (pytest), one ctest test per file, labelled "python". They run
# the interpreter the module was built for against the build tree's copy (<build>/python).
get_target_property(python sspc_python SSPC_PYTHON_EXECUTABLE)
get_target_property(python_dir sspc_python SSPC_PYTHON_BUILD_DIR)
execute_process(COMMAND ${python} -c "import numpy, pytest"
    RESULT_VARIABLE missing OUTPUT_QUIET ERROR_QUIET)
if(missing)
    message(WARNING "${python} lacks numpy or pytest (Debian: python3-numpy python3-pytest): "
                    "the Python tests are not registered")
    return()
endif()

set(environment
    PYTHONPATH=${python_dir}
    PYTHONDONTWRITEBYTECODE=1  # no __pycache__ in the source tree
    SSPC_EXAMPLE_DATA=${CMAKE_CURRENT_SOURCE_DIR}/../../examples/data
    SSPC_BUILD_DIR=${CMAKE_BINARY_DIR})  # test_cmake_install.py installs from it
if(TARGET sspc_cli)
    list(APPEND environment SSPC_CLI=$<TARGET_FILE:sspc_cli>)
endif()

file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
list(REMOVE_ITEM test_files ${CMAKE_CURRENT_SOURCE_DIR}/test_oidn.py)  # below
foreach(file IN LISTS test_files)
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME python.${name}
        COMMAND ${CMAKE_COMMAND} -E env ${environment}
                ${python} -m pytest -q -p no:cacheprovider ${file}
        WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 300)
endforeach()
# test_readme.py (registered above) runs every code block of README.md, Blender's included where
# Blender is installed: about a minute on 2 cores.
set_tests_properties(python.test_readme PROPERTIES TIMEOUT 600)

# The stubs' option regions and the add-on's option table are made from the module's tables
# (scripts/generate_schema.py): this fails when a checked-in copy is out of date.
add_test(NAME python.generated_schema
    COMMAND ${CMAKE_COMMAND} -E env ${environment}
            ${python} ${PROJECT_SOURCE_DIR}/scripts/generate_schema.py --check)
set_tests_properties(python.generated_schema PROPERTIES LABELS python TIMEOUT 60)

# sspc.oidn needs pyoidn, which Debian lacks: in the project's .venv (made from this Python with
# its site packages, so the module, numpy and pytest are the same).
execute_process(COMMAND ${SSPC_BPY_PYTHON} -c "import pyoidn, pytest"
    RESULT_VARIABLE no_pyoidn OUTPUT_QUIET ERROR_QUIET)
if(no_pyoidn)
    message(WARNING "${SSPC_BPY_PYTHON} does not import pyoidn (scripts/install_deps.sh makes "
                    ".venv with it): python.test_oidn is not registered")
else()
    add_test(NAME python.test_oidn
        COMMAND ${CMAKE_COMMAND} -E env ${environment} SSPC_PLAIN_PYTHON=${python}
                ${SSPC_BPY_PYTHON} -m pytest -q -p no:cacheprovider
                ${CMAKE_CURRENT_SOURCE_DIR}/test_oidn.py
        WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.test_oidn PROPERTIES LABELS python TIMEOUT 300)
endif()
