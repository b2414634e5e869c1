# SPDX-License-Identifier: GPL-3.0-or-later
add_library(sspc_core
    src/adam.cpp
    src/blocked_convolution.cpp
    src/buffer_kind.cpp
    src/combination.cpp
    src/correct.cpp
    src/error_estimate.cpp
    src/half_frame.cpp
    src/metrics.cpp
    src/model_selection.cpp
    src/model_state.cpp
    src/model_training.cpp
    src/option_table.cpp
    src/options.cpp
    src/parameter_network.cpp
    src/patch_grid.cpp
    src/record.cpp
    src/report.cpp
    src/temporal_history.cpp
    src/weight_gradient.cpp
)
add_library(sspc::core ALIAS sspc_core)
target_include_directories(sspc_core
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # Highway re-includes combination.cpp by name
target_compile_definitions(sspc_core
    PRIVATE SSPC_VERSION="${PROJECT_VERSION}"
    # SSSE3 adds compile time and nothing over SSE4 on any CPU that runs Cycles. Public, so
    # that code testing every target sees the same target list as the engine.
    PUBLIC HWY_DISABLED_TARGETS=HWY_SSSE3)
if(SSPC_SANITIZE)
    # Only Highway's baseline target under the sanitizers: with ASan + UBSan, GCC spends over
    # ten CPU minutes per target on combination.cpp's kernel instantiations, and the kernel's
    # indexing, which the sanitizers check, is the same code for every target. Public, as above.
    target_compile_definitions(sspc_core PUBLIC HWY_COMPILE_ONLY_STATIC=1)
endif()
target_link_libraries(sspc_core PUBLIC OpenMP::OpenMP_CXX PRIVATE hwy::hwy hwy::hwy_contrib DNNL::dnnl)
target_compile_options(sspc_core PRIVATE -Wall -Wextra)

# The engine's internal headers (core/src), for its own tests and benchmarks only: users of
# the library include sspc/sspc.hpp.
add_library(sspc_core_internals INTERFACE)
add_library(sspc::core_internals ALIAS sspc_core_internals)
target_include_directories(sspc_core_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sspc_core_internals INTERFACE sspc::core)
