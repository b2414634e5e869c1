# The OpenImageIO layer: the sspc::oiio operator library and the `sspc` command.
find_package(OpenImageIO CONFIG QUIET)
if(NOT OpenImageIO_FOUND)
    message(WARNING "OpenImageIO not found: skipping oiio_plugin (the sspc command)")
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
    src/blender_passes.cpp
    src/channel_selection.cpp
    src/exr_header_check.cpp
    src/float_planes.cpp
    src/image_size_limit.cpp
    src/post_correct.cpp
)
add_library(sspc::oiio ALIAS sspc_oiio)
target_include_directories(sspc_oiio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(sspc_oiio PUBLIC sspc::core OpenImageIO::OpenImageIO)
target_compile_options(sspc_oiio PRIVATE -Wall -Wextra)

# The command's logic as a library, so that the Python module's sspc.correct_files() runs the
# very same file route (pass rules, atomic write, output) as the `sspc` command.
add_library(sspc_command STATIC
    tools/atomic_output_file.cpp
    tools/checked_output_proxy.cpp
    tools/command_line.cpp
    tools/corrected_output.cpp
    tools/frame_inputs.cpp
    tools/interrupt_guard.cpp
    tools/json_text.cpp
    tools/native_image.cpp
    tools/progress_bar.cpp
    tools/reference_metrics.cpp
    tools/run_report.cpp
    tools/sspc_command.cpp
)
add_library(sspc::command ALIAS sspc_command)
target_include_directories(sspc_command PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/tools>)
target_link_libraries(sspc_command PUBLIC sspc::oiio)
target_compile_options(sspc_command PRIVATE -Wall -Wextra)

add_executable(sspc_cli tools/sspc_main.cpp)
if(OpenColorIO_FOUND)
    target_sources(sspc_command PRIVATE tools/color_management.cpp tools/preview_image.cpp)
    target_compile_definitions(sspc_command PRIVATE SSPC_HAVE_OCIO=1)
    target_link_libraries(sspc_command PRIVATE OpenColorIO::OpenColorIO)
    set_target_properties(sspc_cli PROPERTIES SSPC_HAVE_OCIO ON)  # read by the tests
else()
    message(STATUS "OpenColorIO not found: sspc is built without --colorspace and --preview")
endif()
target_link_libraries(sspc_cli PRIVATE sspc::command)
target_compile_options(sspc_cli PRIVATE -Wall -Wextra)
set_target_properties(sspc_cli PROPERTIES
    OUTPUT_NAME sspc
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
