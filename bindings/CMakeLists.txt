# SPDX-License-Identifier: GPL-3.0-or-later
# The `sspc` Python package: the pybind11 extension sspc._sspc plus the pure-Python files of
# bindings/python/sspc. Built for Debian's /usr/bin/python3 (the Python that Blender 3.4 from
# Debian embeds) unless -DPython3_EXECUTABLE=... names another interpreter.
#
# Build tree:  <build>/python/sspc/        (PYTHONPATH=<build>/python python3 -c "import sspc")
# Install:     <prefix>/${SSPC_PYTHON_INSTALL_DIR}/sspc/   (cmake --install <build>)

if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
        "The Python the sspc module is built for (default: Debian's, which Blender embeds)")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
    message(WARNING "Python 3 development files not found: skipping the sspc Python module")
    return()
endif()
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
    message(WARNING "pybind11 not found (Debian: pybind11-dev): skipping the sspc Python module")
    return()
endif()

pybind11_add_module(sspc_python MODULE
    src/array_views.cpp
    src/correct_binding.cpp
    src/errors.cpp
    src/metrics_binding.cpp
    src/model_state_binding.cpp
    src/module.cpp
    src/options_binding.cpp
    src/progress_bridge.cpp
    src/record_python.cpp
)
target_link_libraries(sspc_python PRIVATE sspc::core)
if(TARGET sspc::command)
    # sspc.correct_files() runs the `sspc` command's file route.
    target_sources(sspc_python PRIVATE src/file_route_binding.cpp)
    target_link_libraries(sspc_python PRIVATE sspc::command)
    target_compile_definitions(sspc_python PRIVATE SSPC_PYTHON_HAVE_FILES=1)
else()
    message(STATUS "sspc Python module without correct_files(): oiio_plugin is not built")
endif()
target_compile_options(sspc_python PRIVATE -Wall -Wextra)

set(SSPC_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python)
set(package_files __init__.py __init__.pyi metrics.py metrics.pyi oidn.py py.typed)
set_target_properties(sspc_python PROPERTIES
    OUTPUT_NAME _sspc
    LIBRARY_OUTPUT_DIRECTORY ${SSPC_PYTHON_BUILD_DIR}/sspc
    SSPC_PYTHON_EXECUTABLE "${Python3_EXECUTABLE}"  # read by tests/python
    SSPC_PYTHON_BUILD_DIR "${SSPC_PYTHON_BUILD_DIR}")
foreach(file IN LISTS package_files)
    # configure_file re-runs CMake when a source file changes, so the copy stays current.
    configure_file(python/sspc/${file} ${SSPC_PYTHON_BUILD_DIR}/sspc/${file} COPYONLY)
endforeach()

# Where `cmake --install` puts the package, relative to the install prefix: the first
# site-packages directory of the interpreter under that prefix (Debian with prefix /usr/local:
# lib/python3.11/dist-packages, which /usr/bin/python3 and Blender search), else
# lib/python3.X/site-packages (then add it to PYTHONPATH).
execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
        "import os, site, sys
prefix = os.path.realpath(sys.argv[1])
for p in site.getsitepackages():
    rel = os.path.relpath(os.path.realpath(p), prefix)
    if rel.startswith('lib' + os.sep):
        print(rel, end='')
        break
else:
    print('lib/python%d.%d/site-packages' % sys.version_info[:2], end='')"
        "${CMAKE_INSTALL_PREFIX}"
    OUTPUT_VARIABLE default_install_dir
    RESULT_VARIABLE install_dir_status)
if(NOT install_dir_status EQUAL 0 OR default_install_dir STREQUAL "")
    set(default_install_dir "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
endif()
if(SKBUILD)
    # pip (pyproject.toml): scikit-build-core installs into the wheel's site-packages root.
    set(default_install_dir .)
endif()
set(SSPC_PYTHON_INSTALL_DIR "${default_install_dir}" CACHE STRING
    "Where cmake --install puts the sspc package (relative to the install prefix, or absolute)")
install(TARGETS sspc_python LIBRARY DESTINATION ${SSPC_PYTHON_INSTALL_DIR}/sspc COMPONENT python)
list(TRANSFORM package_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/python/sspc/)
install(FILES ${package_files} DESTINATION ${SSPC_PYTHON_INSTALL_DIR}/sspc COMPONENT python)
message(STATUS "sspc Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}); "
               "installs into <prefix>/${SSPC_PYTHON_INSTALL_DIR}")

# The wheel (pyproject.toml installs the components python and wheel): the `sspc` command
# inside the package, sspc/bin/sspc, where auditwheel's repair can point it at the libraries
# it bundles (a script in the wheel's .data/scripts moves to <env>/bin on install, away from
# them), and sspc/_command.py, which the console script `sspc` runs to start it.
if(SKBUILD AND TARGET sspc_cli)
    install(TARGETS sspc_cli RUNTIME DESTINATION sspc/bin COMPONENT wheel)
    install(FILES python/sspc/_command.py DESTINATION sspc COMPONENT wheel)
endif()
