add_library(chiaro_core STATIC
  src/error.cpp
  src/image.cpp
  src/guide.cpp
  src/mesh.cpp
  src/config.cpp
  src/parameters.cpp
  src/json_reader.cpp
  src/atomic_file.cpp
  src/hash.cpp
  src/thread_pool.cpp
  src/context.cpp
  src/frames.cpp
  src/fftw_lock.cpp
  src/colour.cpp
  src/quiet.cpp
  src/image_module.cpp
  src/huge_pages.cpp
)
target_include_directories(chiaro_core PUBLIC include)
target_link_libraries(chiaro_core
  PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE chiaro_warnings assimp::assimp ZLIB::ZLIB ${CMAKE_DL_LIBS})
target_compile_definitions(chiaro_core PUBLIC CHIARO_VERSION="${PROJECT_VERSION}")

# OpenImageIO lives in a module of its own, loaded with dlopen() on the first image read or
# written (include/chiaro/core/image_module.h): linking it costs every program ~0.4 s of
# dynamic loading at start-up. Nothing else of chiaro links OpenImageIO.
add_library(chiaro_imageio MODULE imageio/oiio_module.cpp)
target_link_libraries(chiaro_imageio PRIVATE OpenImageIO::OpenImageIO chiaro_warnings)
target_compile_definitions(chiaro_imageio PRIVATE CHIARO_VERSION="${PROJECT_VERSION}")
set_target_properties(chiaro_imageio PROPERTIES
  OUTPUT_NAME chiaro_imageio
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
if(NOT CHIARO_SANITIZE AND NOT CHIARO_FUZZ)  # clang leaves the sanitizer runtime to the program
  target_link_options(chiaro_imageio PRIVATE LINKER:--no-undefined)
endif()
add_dependencies(chiaro_core chiaro_imageio)  # whatever links core can load it
# Where image_module.cpp looks for the module (only that file depends on the prefix).
set_property(SOURCE src/image_module.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  CHIARO_BUILD_LIBDIR="${PROJECT_BINARY_DIR}/lib"
  CHIARO_INSTALL_FULL_LIBDIR="${CMAKE_INSTALL_FULL_LIBDIR}"
  CHIARO_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
