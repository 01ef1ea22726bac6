add_library(chiaro_pattern STATIC
  src/params.cpp
  src/shape.cpp
  src/coverage.cpp
  src/optimizer.cpp
  src/coarse_to_fine.cpp
  src/soft_layers.cpp
  src/pattern_file.cpp
  src/assembly.cpp
  src/memory.cpp
)
target_include_directories(chiaro_pattern PUBLIC include)
target_link_libraries(chiaro_pattern
  PUBLIC chiaro_core nlohmann_json::nlohmann_json
  PRIVATE chiaro_warnings)
