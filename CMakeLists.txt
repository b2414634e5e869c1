# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.22)
project(sspc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # for clang-tidy (scripts/test.sh)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SSPC_BUILD_OIIO "Build oiio_plugin: the sspc command and (with OpenImageIO) the operator" ON)
option(SSPC_BUILD_PYTHON "Build the sspc Python module" ON)
option(SSPC_BUILD_TESTS "Build the tests" ON)
option(SSPC_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SSPC_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SSPC_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang; scripts/fuzz.sh)" OFF)

if(SSPC_SANITIZE)
    # -fno-sanitize-recover: UBSan otherwise prints its finding and carries on, and the test
    # passes; this way every finding fails the test that triggered it.
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()
if(SSPC_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SSPC_BUILD_FUZZERS needs clang (libFuzzer), e.g. "
                        "-DCMAKE_CXX_COMPILER=clang++-14; scripts/fuzz.sh configures one")
endif()

find_package(OpenMP REQUIRED)
find_package(hwy REQUIRED)
find_package(dnnl REQUIRED)

add_subdirectory(core)
if(SSPC_BUILD_OIIO AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/oiio_plugin/CMakeLists.txt)
    add_subdirectory(oiio_plugin)
endif()
if(SSPC_BUILD_PYTHON AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/CMakeLists.txt)
    add_subdirectory(bindings)
endif()
if(SSPC_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(SSPC_BUILD_FUZZERS)
    add_subdirectory(tests/fuzz)
endif()
if(SSPC_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
    add_subdirectory(benchmarks)
endif()
