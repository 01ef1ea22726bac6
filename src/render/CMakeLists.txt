add_library(chiaro_render STATIC
  src/transform.cpp
  src/light_mask.cpp
  src/primitives.cpp
  src/scene.cpp
  src/renderer.cpp
  src/paint.cpp
  src/light_view_file.cpp
  src/light_view.cpp
  src/shot.cpp
)
target_include_directories(chiaro_render PUBLIC include)
target_link_libraries(chiaro_render
  PUBLIC chiaro_material chiaro_core
  PRIVATE chiaro_pattern chiaro_warnings embree nlohmann_json::nlohmann_json)
