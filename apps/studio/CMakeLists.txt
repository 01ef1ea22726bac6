# chiaro-studio: the studio app (Dear ImGui 1.86 + GLFW 3.3 + OpenGL 3.3 core) over the
# studio's model (src/studio). Not built in sanitizer or fuzz builds: Mesa, GLFW and X11
# are not instrumented and the app's tests need a display (Xvfb); the library it draws is
# tested there through chiaro_tests.
if(CHIARO_SANITIZE OR CHIARO_FUZZ)
  message(STATUS "chiaro: chiaro-studio is not built with CHIARO_SANITIZE or CHIARO_FUZZ")
  return()
endif()

pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
chiaro_require(IMGUI_FOUND libimgui-dev)
# Third-party headers: no warnings of ours in them.
get_target_property(_imgui_inc PkgConfig::IMGUI INTERFACE_INCLUDE_DIRECTORIES)
set_target_properties(PkgConfig::IMGUI PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_imgui_inc}")
find_package(glfw3 3.3 CONFIG QUIET)
chiaro_require(glfw3_FOUND libglfw3-dev)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL QUIET)
chiaro_require(OPENGL_FOUND libgl-dev)

add_executable(chiaro-studio main.cpp app.cpp workers.cpp gl_util.cpp material_view.cpp shot_view.cpp)
target_link_libraries(chiaro-studio PRIVATE chiaro_studio chiaro_soften chiaro_motion chiaro_pattern chiaro_core
  PkgConfig::IMGUI glfw OpenGL::GL CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads chiaro_warnings)
set_target_properties(chiaro-studio PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The material workspace's viewport, dab and curve figures (bench/material_view.sh):
# the app's viewport code over the model, without ImGui windows.
if(CHIARO_BUILD_BENCH)
  add_executable(material_view_bench ${PROJECT_SOURCE_DIR}/bench/material_view_bench.cpp material_view.cpp gl_util.cpp)
  target_include_directories(material_view_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(material_view_bench PRIVATE chiaro_studio chiaro_core PkgConfig::IMGUI glfw OpenGL::GL
    nlohmann_json::nlohmann_json chiaro_warnings)
  set_target_properties(material_view_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
