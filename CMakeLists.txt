cmake_minimum_required(VERSION 3.25)
project(volscene VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(VOLSCENE_WERROR "Treat compiler warnings as errors" OFF)
option(VOLSCENE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VOLSCENE_TESTS "Build the tests" ON)
option(VOLSCENE_BENCHMARKS "Build the Google Benchmark programs" ON)
option(VOLSCENE_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
set(VOLSCENE_CORPUS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/corpus"
    CACHE PATH "The shared test corpus of worlds and volumes")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(glm REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(BZip2 REQUIRED)
# The X3D XML encoding (Debian libexpat1-dev).
find_package(EXPAT REQUIRED)
# DICOM through GDCM (Debian libgdcm-dev): gdcmMSFF reads, decodes and writes images.
find_package(GDCM REQUIRED)
# Debian 12's OpenImageIO CMake config names /usr/include/opencv4, which only exists with
# OpenCV installed; its pkg-config file has no such dependency.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
# OSMesa is the headless GL backend; GLFW (windows) is optional. Neither libGL nor
# libOSMesa's gl* exports are called directly: render/gl loads entry points per context.
pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)
# Text: fontconfig finds a system font, FreeType reads its outlines.
pkg_check_modules(FreeType REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(Fontconfig REQUIRED IMPORTED_TARGET fontconfig)
find_package(glfw3 3.3 QUIET)
if(NOT glfw3_FOUND)
  message(WARNING "GLFW not found: the GL renderer is built without windows")
endif()
# EGL (libegl-dev) is the optional second headless platform: a GPU without a display, or
# Mesa's llvmpipe through its device or surfaceless platform.
option(VOLSCENE_EGL "Build the EGL headless platform where libEGL is found" ON)
if(VOLSCENE_EGL)
  pkg_check_modules(EGL QUIET IMPORTED_TARGET egl)
  if(NOT EGL_FOUND)
    message(WARNING "EGL not found: the GL renderer is built without the EGL platform")
  endif()
endif()

# Compiler flags are carried by INTERFACE targets, so every target gets the same ones.
add_library(volscene_warnings INTERFACE)
target_compile_options(volscene_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion
                       -Wno-missing-field-initializers)  # tables omit trailing members
if(VOLSCENE_WERROR)
  target_compile_options(volscene_warnings INTERFACE -Werror)
endif()
add_library(volscene_sanitizers INTERFACE)
if(VOLSCENE_SANITIZE)
  target_compile_options(volscene_sanitizers INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(volscene_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

# One library from the four source folders; sources are found by glob so that adding a
# file needs no edit here.
file(GLOB_RECURSE VOLSCENE_SOURCES CONFIGURE_DEPENDS
     parser/*.cpp nodes/*.cpp runtime/*.cpp render/*.cpp)
# render/volpack/ is the optional VolPack piece, a library of its own (below).
list(FILTER VOLSCENE_SOURCES EXCLUDE REGEX "/render/volpack/")
add_library(volscene STATIC ${VOLSCENE_SOURCES})
add_library(volscene::volscene ALIAS volscene)
target_include_directories(volscene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Vectors start at zero and matrices at the identity, as the field defaults assume.
target_compile_definitions(volscene PUBLIC GLM_FORCE_CTOR_INIT GLM_ENABLE_EXPERIMENTAL)
target_link_libraries(volscene PUBLIC glm::glm Threads::Threads
                      PRIVATE ZLIB::ZLIB BZip2::BZip2 EXPAT::EXPAT gdcmMSFF PkgConfig::OpenImageIO
                              volscene_warnings)
target_link_libraries(volscene PUBLIC volscene_sanitizers)
target_link_libraries(volscene PRIVATE PkgConfig::OSMesa)
target_link_libraries(volscene PRIVATE PkgConfig::FreeType PkgConfig::Fontconfig)
if(glfw3_FOUND)
  target_link_libraries(volscene PRIVATE glfw)
  target_compile_definitions(volscene PRIVATE VOLSCENE_HAVE_GLFW)
endif()
if(VOLSCENE_EGL AND EGL_FOUND)
  target_link_libraries(volscene PRIVATE PkgConfig::EGL)
  # Only the EGL platform looks at it: the other sources build the same with or without.
  set_source_files_properties(render/gl/gl_platform_egl.cpp PROPERTIES
                              COMPILE_DEFINITIONS VOLSCENE_HAVE_EGL)
endif()
if(VOLSCENE_FUZZERS)
  # libFuzzer steers by the coverage of the code under test, so the library is instrumented
  # too (the fuzz targets add the fuzzer's main).
  target_compile_options(volscene PRIVATE -fsanitize=fuzzer-no-link)
endif()

# The interactive viewer (`volscene view`) is its own library, so the core never depends
# on Dear ImGui; it is built when GLFW and Debian's libimgui-dev are there.
pkg_check_modules(imgui QUIET IMPORTED_TARGET imgui)
if(glfw3_FOUND AND imgui_FOUND)
  file(GLOB VOLSCENE_VIEWER_SOURCES CONFIGURE_DEPENDS viewer/*.cpp)
  add_library(volscene_viewer STATIC ${VOLSCENE_VIEWER_SOURCES})
  target_link_libraries(volscene_viewer PUBLIC volscene
                        PRIVATE PkgConfig::imgui glfw ${CMAKE_DL_LIBS} volscene_warnings)
  target_compile_definitions(volscene_viewer PUBLIC VOLSCENE_HAVE_VIEWER)
else()
  message(WARNING "GLFW or imgui (libimgui-dev) not found: `volscene view` is not built")
endif()
# VolPack (Lacroute's shear-warp library, Debian libvolpack1-dev) is optional: where found,
# the bench sets our shear-warp beside it. The core library never depends on it.
find_path(VOLPACK_INCLUDE_DIR volpack.h)
find_library(VOLPACK_LIBRARY volpack)
if(VOLPACK_INCLUDE_DIR AND VOLPACK_LIBRARY)
  add_library(volscene_volpack STATIC render/volpack/volpack_render.cpp
                                      render/volpack/volpack_bench.cpp)
  target_include_directories(volscene_volpack SYSTEM PRIVATE ${VOLPACK_INCLUDE_DIR})
  target_link_libraries(volscene_volpack PUBLIC volscene PRIVATE ${VOLPACK_LIBRARY} volscene_warnings)
  target_compile_definitions(volscene_volpack PUBLIC VOLSCENE_HAVE_VOLPACK)
else()
  message(WARNING "VolPack not found: the bench runs without its VolPack comparison")
endif()

file(GLOB VOLSCENE_TOOL_SOURCES CONFIGURE_DEPENDS tools/*.cpp)
if(VOLSCENE_TOOL_SOURCES)
  # The command line's one argument parser (Debian libcli11-dev, header-only).
  find_package(CLI11 CONFIG REQUIRED)
  add_executable(volscene_cli ${VOLSCENE_TOOL_SOURCES})
  set_target_properties(volscene_cli PROPERTIES OUTPUT_NAME volscene)
  target_link_libraries(volscene_cli PRIVATE volscene volscene_warnings CLI11::CLI11)
  target_compile_definitions(volscene_cli PRIVATE VOLSCENE_VERSION="${PROJECT_VERSION}")
  if(TARGET volscene_viewer)
    target_link_libraries(volscene_cli PRIVATE volscene_viewer)
endif()
  if(TARGET volscene_volpack)
    target_link_libraries(volscene_cli PRIVATE volscene_volpack)
  endif()
endif()

# The embedding example: a program that uses only the public header volscene.h.
add_executable(volscene_embed_example tools/example/embed_example.cpp)
target_link_libraries(volscene_embed_example PRIVATE volscene volscene_warnings)

# The example worlds are copied into the build folder beside the volumes generated for them
# (example data is made, not shipped): build/worlds/NAME.wrl reads build/worlds/data/*.nrrd.
if(TARGET volscene_cli)
  set(VOLSCENE_WORLDS_DIR ${PROJECT_BINARY_DIR}/worlds)
  file(GLOB_RECURSE VOLSCENE_WORLD_FILES CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/worlds
       worlds/*.wrl worlds/*.x3dv)
  foreach(world ${VOLSCENE_WORLD_FILES})
    configure_file(worlds/${world} ${VOLSCENE_WORLDS_DIR}/${world} COPYONLY)
  endforeach()
  # name kind dims
  set(VOLSCENE_WORLD_VOLUMES
      "engine-block engine-block 128" "shepp-logan shepp-logan 128" "blobs blobs 128"
      "marschner-lobb marschner-lobb 64" "sphere-distance sphere-distance 64")
  set(generated)
  foreach(entry ${VOLSCENE_WORLD_VOLUMES})
    separate_arguments(entry)
    list(GET entry 0 name)
    list(GET entry 1 kind)
    list(GET entry 2 dims)
    set(out ${VOLSCENE_WORLDS_DIR}/data/${name}.nrrd)
    add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${VOLSCENE_WORLDS_DIR}/data
      COMMAND volscene_cli generate ${kind} ${out} --dims ${dims}
      DEPENDS volscene_cli COMMENT "Generating ${name}.nrrd")
    list(APPEND generated ${out})
  endforeach()
  add_custom_target(worlds ALL DEPENDS ${generated})
endif()

if(VOLSCENE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VOLSCENE_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(VOLSCENE_FUZZERS)
  add_subdirectory(fuzz)
endif()
