# The studio's model (no windowing): projects, actions, their log, undo and the live
# optimisation. The app (apps/studio) draws it.
add_library(chiaro_studio STATIC
  src/studio.cpp
  src/brush.cpp
  src/material_workspace.cpp
  src/culling.cpp
  src/shot.cpp
)
target_include_directories(chiaro_studio PUBLIC include)
target_link_libraries(chiaro_studio
  PUBLIC chiaro_render chiaro_material chiaro_pattern chiaro_soften chiaro_motion chiaro_core nlohmann_json::nlohmann_json
  PRIVATE chiaro_warnings)
