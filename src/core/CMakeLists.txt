add_library(chiaro_core STATIC
  src/error.cpp
  src/image.cpp
  src/guide.cpp
  src/mesh.cpp
  src/config.cpp
  src/json_reader.cpp
  src/atomic_file.cpp
  src/hash.cpp
  src/thread_pool.cpp
  src/context.cpp
  src/frames.cpp
  src/fftw_lock.cpp
  src/colour.cpp
  src/quiet.cpp
)
target_include_directories(chiaro_core PUBLIC include)
target_link_libraries(chiaro_core
  PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE chiaro_warnings OpenImageIO::OpenImageIO assimp::assimp)
target_compile_definitions(chiaro_core PUBLIC CHIARO_VERSION="${PROJECT_VERSION}")
