add_library(chiaro_composite STATIC
  src/exif.cpp
  src/linear_image.cpp
  src/weights.cpp
  src/blend.cpp
  src/composite.cpp
)
target_include_directories(chiaro_composite PUBLIC include)
target_link_libraries(chiaro_composite
  PUBLIC chiaro_core
  PRIVATE chiaro_warnings)
