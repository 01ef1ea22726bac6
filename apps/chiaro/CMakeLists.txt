# The commands as an object library: the chiaro program (main.cpp) and the tests, which
# parse arguments through the very option tables the program registers (cli_options_test).
add_library(chiaro_cli OBJECT commands.cpp cli_common.cpp progress.cpp interrupt.cpp cmd_pattern.cpp cmd_soften.cpp
  cmd_animate.cpp cmd_render.cpp cmd_shot.cpp cmd_shade.cpp cmd_composite.cpp cmd_studio.cpp cmd_farm.cpp)
target_link_libraries(chiaro_cli PUBLIC chiaro_farm chiaro_composite chiaro_render chiaro_motion chiaro_soften chiaro_pattern chiaro_core CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE chiaro_warnings)
target_include_directories(chiaro_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(chiaro main.cpp huge_pages.cpp)  # huge_pages.cpp: the program's operator new
target_link_libraries(chiaro PRIVATE chiaro_cli chiaro_warnings)
set_target_properties(chiaro PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Each command's file includes CLI11 (header-only in Debian's 2.1), whose validators and the
# code behind them every translation unit compiles anew (~8 CPU-s each at -O3): a unity build
# compiles the commands in two batches instead. On by default where no compiler launcher
# (ccache) is set, as in CI; with ccache an edit would rebuild a whole batch, so it is off.
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(_chiaro_cli_unity OFF)
else()
  set(_chiaro_cli_unity ON)
endif()
option(CHIARO_CLI_UNITY_BUILD "Compile the chiaro program's commands as a unity build (two batches)" ${_chiaro_cli_unity})
if(CHIARO_CLI_UNITY_BUILD)
  set_target_properties(chiaro_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
endif()
