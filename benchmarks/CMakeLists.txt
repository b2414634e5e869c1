# SPDX-License-Identifier: GPL-3.0-or-later
# Benchmarks: Google Benchmark microbenchmarks of the engine and whole-scene corrections.
find_package(benchmark REQUIRED)

add_library(sspc_bench_support STATIC peak_flops.cpp)
target_include_directories(sspc_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sspc_bench_support PUBLIC OpenMP::OpenMP_CXX PRIVATE hwy::hwy)

if(TARGET sspc::oiio)
    add_library(sspc_scene_loader STATIC scene_loader.cpp)
    target_include_directories(sspc_scene_loader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(sspc_scene_loader PUBLIC sspc::core_internals PRIVATE sspc::oiio)
    target_compile_definitions(sspc_scene_loader PRIVATE SSPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

    add_executable(sspc_bench bench_core.cpp)
    target_include_directories(sspc_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # random frames
    target_link_libraries(sspc_bench PRIVATE sspc::core_internals sspc_bench_support sspc_scene_loader
                                             benchmark::benchmark)
endif()
