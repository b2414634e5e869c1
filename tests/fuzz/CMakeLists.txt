# SPDX-License-Identifier: GPL-3.0-or-later
# The libFuzzer targets (SSPC_BUILD_FUZZERS, clang only): run them with scripts/fuzz.sh.
# The EXR layer and the command's code are compiled with libFuzzer's coverage and
# AddressSanitizer + UBSan (the engine, sspc::core, is not: it is covered by the sanitizer
# build of the unit tests, and instrumenting it would only slow the fuzzer down).
if(NOT TARGET sspc_command)
    message(FATAL_ERROR "SSPC_BUILD_FUZZERS needs the oiio_plugin targets (OpenEXR, libpng)")
endif()
set(SSPC_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)
target_compile_options(sspc_exr PRIVATE ${SSPC_FUZZ_FLAGS})
target_compile_options(sspc_command PRIVATE ${SSPC_FUZZ_FLAGS})

add_executable(fuzz_blender_frame fuzz_blender_frame.cpp)
target_link_libraries(fuzz_blender_frame PRIVATE sspc::command)
target_compile_options(fuzz_blender_frame PRIVATE ${SSPC_FUZZ_FLAGS})
target_link_options(fuzz_blender_frame PRIVATE -fsanitize=fuzzer,address,undefined)
