add_library(chiaro_material STATIC
  src/shading_curve.cpp
  src/interpolative.cpp
  src/interpolative_material.cpp
  src/mesh_colors.cpp
  src/sample_index.cpp
  src/brush.cpp
  src/brightness.cpp
  src/brightness_file.cpp
  src/hsv.cpp
)
target_include_directories(chiaro_material PUBLIC include)
target_link_libraries(chiaro_material
  PUBLIC chiaro_core
  PRIVATE chiaro_warnings)
