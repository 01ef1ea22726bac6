cmake_minimum_required(VERSION 3.20)
project(chiaro VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static libraries link into the Python module

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CHIARO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CHIARO_BUILD_TESTS "Build the test suite" ON)
option(CHIARO_BUILD_BENCH "Build the benchmarks" ON)
option(CHIARO_BUILD_APPS "Build the chiaro program" ON)
option(CHIARO_STUDIO "Build the studio app chiaro-studio (Dear ImGui, GLFW, OpenGL 3.3; apps/studio)" ON)
option(CHIARO_PYTHON "Build the Python module chiaro (pybind11; python/)" ON)
option(CHIARO_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see tests/fuzz/README.md)" OFF)

include(cmake/Dependencies.cmake)
include(GNUInstallDirs)

# Position-independent code everywhere: the static libraries are also linked into shared
# objects (the Python extension, a host's plug-in).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# x86-64-v2 (SSE4.2, every x86-64 CPU since ~2009) gives the rasterizer single-instruction
# floor/ceil. No FMA is enabled, so results do not depend on the machine.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(CHIARO_ARCH "x86-64-v2" CACHE STRING "-march for chiaro's code (empty: the compiler's default)")
  if(CHIARO_ARCH)
    add_compile_options(-march=${CHIARO_ARCH})
  endif()
endif()

# Warnings for our own targets only (third-party headers are included as SYSTEM).
add_library(chiaro_warnings INTERFACE)
target_compile_options(chiaro_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)  # GCC 12 false positives in std::string concatenation (GCC bug 105329)

if(CHIARO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CHIARO_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++): libFuzzer is part of clang")
  endif()
  # Coverage instrumentation for libFuzzer in every target of ours; the fuzz executables
  # add the libFuzzer runtime and its main().
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(CHIARO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src/core)
add_subdirectory(src/pattern)
add_subdirectory(src/soften)
add_subdirectory(src/motion)
add_subdirectory(src/material)
add_subdirectory(src/render)
add_subdirectory(src/composite)
add_subdirectory(src/farm)
add_subdirectory(src/studio)
if(CHIARO_BUILD_APPS)
  add_subdirectory(apps/chiaro)
  if(CHIARO_STUDIO AND EXISTS "${PROJECT_SOURCE_DIR}/apps/studio/CMakeLists.txt")
    add_subdirectory(apps/studio)
  endif()
endif()

# chiaro:: aliases, `make install` and the exported CMake package (find_package(chiaro)).
include(cmake/Packaging.cmake)

if(CHIARO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CHIARO_PYTHON)
  add_subdirectory(python)
endif()
if(CHIARO_BUILD_TESTS OR CHIARO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(CHIARO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
