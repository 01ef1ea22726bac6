add_executable(chiaro main.cpp cli_common.cpp progress.cpp interrupt.cpp cmd_pattern.cpp cmd_soften.cpp cmd_animate.cpp cmd_render.cpp cmd_shade.cpp
  cmd_composite.cpp cmd_studio.cpp cmd_farm.cpp)
target_link_libraries(chiaro PRIVATE chiaro_farm chiaro_composite chiaro_render chiaro_motion chiaro_soften chiaro_pattern chiaro_core CLI11::CLI11 nlohmann_json::nlohmann_json chiaro_warnings)
set_target_properties(chiaro PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
