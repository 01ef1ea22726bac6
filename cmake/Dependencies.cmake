# Every dependency is a Debian package; a missing one stops with the package to install.
# `make setup` installs all of them.
macro(chiaro_require pkg_found debian_pkg)
  if(NOT ${pkg_found})
    message(FATAL_ERROR "chiaro: missing dependency; install the Debian package '${debian_pkg}' (or run `make setup`).")
  endif()
endmacro()

find_package(Threads REQUIRED)

find_package(OpenImageIO CONFIG QUIET)
chiaro_require(OpenImageIO_FOUND libopenimageio-dev)
# Debian 12's OpenImageIO config names /usr/include/opencv4 (from its build) even when
# OpenCV is not installed; CMake then refuses the target. Drop paths that do not exist.
foreach(_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(_dirs OpenImageIO::OpenImageIO ${_prop})
  if(_dirs)
    set(_kept "")
    foreach(_d IN LISTS _dirs)
      if(EXISTS "${_d}")
        list(APPEND _kept "${_d}")
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${_prop} "${_kept}")
  endif()
endforeach()

find_package(PkgConfig QUIET)
chiaro_require(PkgConfig_FOUND pkg-config)
pkg_check_modules(FFTW3F QUIET IMPORTED_TARGET fftw3f)
chiaro_require(FFTW3F_FOUND libfftw3-dev)
pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)  # double precision: the tests' reference FFT
chiaro_require(FFTW3_FOUND libfftw3-dev)

find_package(ZLIB QUIET)  # PNG chunk CRCs, checked before libpng reads a file
chiaro_require(ZLIB_FOUND zlib1g-dev)

find_package(assimp CONFIG QUIET)
chiaro_require(assimp_FOUND libassimp-dev)

find_package(embree 3 CONFIG QUIET)
chiaro_require(embree_FOUND libembree-dev)

find_package(tomlplusplus CONFIG QUIET)
chiaro_require(tomlplusplus_FOUND libtomlplusplus-dev)

find_package(nlohmann_json CONFIG QUIET)
chiaro_require(nlohmann_json_FOUND nlohmann-json3-dev)

find_package(CLI11 CONFIG QUIET)
chiaro_require(CLI11_FOUND libcli11-dev)

if(CHIARO_BUILD_TESTS)
  find_package(GTest QUIET)
  chiaro_require(GTest_FOUND libgtest-dev)
endif()
if(CHIARO_BUILD_BENCH)
  find_package(benchmark CONFIG QUIET)
  chiaro_require(benchmark_FOUND libbenchmark-dev)
endif()
