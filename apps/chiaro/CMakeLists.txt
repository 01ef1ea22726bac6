# The commands as an object library: the chiaro program (main.cpp) and the tests, which
# parse arguments through the very option tables the program registers (cli_options_test).
add_library(chiaro_cli OBJECT commands.cpp cli_common.cpp progress.cpp interrupt.cpp cmd_pattern.cpp cmd_soften.cpp
  cmd_animate.cpp cmd_render.cpp cmd_shot.cpp cmd_shade.cpp cmd_composite.cpp cmd_studio.cpp cmd_farm.cpp)
target_link_libraries(chiaro_cli PUBLIC chiaro_farm chiaro_composite chiaro_render chiaro_motion chiaro_soften chiaro_pattern chiaro_core CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE chiaro_warnings)
target_include_directories(chiaro_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(chiaro main.cpp)
target_link_libraries(chiaro PRIVATE chiaro_cli chiaro_warnings)
set_target_properties(chiaro PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
