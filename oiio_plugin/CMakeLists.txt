# SPDX-License-Identifier: GPL-3.0-or-later
# Blender multilayer EXRs and the sspc command, in three libraries:
#   sspc::exr      passes of OpenEXR files: reading, choosing channels, correcting (OpenEXR only)
#   sspc::command  the `sspc` command's file route (sspc::exr, libpng, OpenColorIO if found);
#                  what the Python module links, so that a wheel carries no OpenImageIO
#   sspc::oiio     the ImageBufAlgo-style operator on OpenImageIO ImageBufs (if OIIO is found)
find_package(OpenEXR CONFIG QUIET)
find_package(PNG QUIET)
if(NOT OpenEXR_FOUND OR NOT PNG_FOUND)
    message(WARNING "OpenEXR or libpng not found (Debian: libopenexr-dev, libpng-dev): "
                    "skipping oiio_plugin (the sspc command)")
    return()
endif()
find_package(OpenColorIO CONFIG QUIET)
if(NOT OpenColorIO_FOUND)
    # Debian puts OpenColorIOConfig.cmake straight into /usr/share/cmake, where CMake does not
    # look; its pkg-config file is where it belongs.
    find_package(PkgConfig QUIET)
    if(PkgConfig_FOUND)
        pkg_check_modules(OCIO QUIET IMPORTED_TARGET OpenColorIO)
        if(OCIO_FOUND)
            add_library(OpenColorIO::OpenColorIO ALIAS PkgConfig::OCIO)
            set(OpenColorIO_FOUND TRUE)
        endif()
    endif()
endif()

add_library(sspc_exr STATIC
    exr/blender_passes.cpp
    exr/channel_selection.cpp
    exr/data_window.cpp
    exr/exr_header_check.cpp
    exr/file_parts.cpp
    exr/float_planes.cpp
    exr/image_size_limit.cpp
    exr/pass_correction.cpp
    exr/pass_image.cpp
)
add_library(sspc::exr ALIAS sspc_exr)
target_include_directories(sspc_exr PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(sspc_exr PUBLIC sspc::core OpenEXR::OpenEXR)
target_compile_options(sspc_exr PRIVATE -Wall -Wextra)

# The file route as a library (file_route/), so that the Python module's sspc.correct_files()
# runs the very same request (pass rules, atomic write, output) as the `sspc` command.
add_library(sspc_command STATIC
    file_route/atomic_output_file.cpp
    file_route/checked_output_proxy.cpp
    file_route/command_line.cpp
    file_route/corrected_output.cpp
    file_route/file_request.cpp
    file_route/external_denoiser.cpp
    file_route/frame_inputs.cpp
    file_route/frame_sequence.cpp
    file_route/interrupt_guard.cpp
    file_route/layer_states.cpp
    file_route/native_image.cpp
    file_route/preview_image.cpp
    file_route/progress_bar.cpp
    file_route/reference_metrics.cpp
    file_route/run_report.cpp
    file_route/sspc_command.cpp
)
add_library(sspc::command ALIAS sspc_command)
target_include_directories(sspc_command PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/file_route>)
target_link_libraries(sspc_command PUBLIC sspc::exr PRIVATE PNG::PNG)
target_compile_options(sspc_command PRIVATE -Wall -Wextra)

add_executable(sspc_cli file_route/sspc_main.cpp)
if(OpenColorIO_FOUND)
    target_sources(sspc_command PRIVATE file_route/color_management.cpp
                                        file_route/request_colour.cpp)
    target_link_libraries(sspc_command PRIVATE OpenColorIO::OpenColorIO)
    set_target_properties(sspc_cli PROPERTIES SSPC_HAVE_OCIO ON)  # read by the tests
else()
    target_sources(sspc_command PRIVATE file_route/request_colour_none.cpp)
    message(STATUS "OpenColorIO not found: sspc is built without --colorspace and --preview")
endif()
target_link_libraries(sspc_cli PRIVATE sspc::command)
target_compile_options(sspc_cli PRIVATE -Wall -Wextra)
set_target_properties(sspc_cli PROPERTIES
    OUTPUT_NAME sspc
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
include(GNUInstallDirs)
install(TARGETS sspc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT command)

# The OpenImageIO operator.
find_package(OpenImageIO CONFIG QUIET)
if(NOT OpenImageIO_FOUND)
    message(STATUS "OpenImageIO not found: skipping the sspc::oiio operator")
    return()
endif()
# Debian's OpenImageIO config lists /usr/include/opencv4 even when OpenCV is not installed;
# CMake refuses imported targets with missing include paths, so drop the ones that don't exist.
foreach(property INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs OpenImageIO::OpenImageIO ${property})
    if(dirs)
        set(existing "")
        foreach(dir IN LISTS dirs)
            if(EXISTS "${dir}")
                list(APPEND existing "${dir}")
            endif()
        endforeach()
        set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${property} "${existing}")
    endif()
endforeach()

add_library(sspc_oiio
    src/image_buffers.cpp
    src/post_correct.cpp
)
add_library(sspc::oiio ALIAS sspc_oiio)
target_include_directories(sspc_oiio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(sspc_oiio PUBLIC sspc::exr OpenImageIO::OpenImageIO)
target_compile_options(sspc_oiio PRIVATE -Wall -Wextra)
