include(GoogleTest)

# Unit tests per library, and CLI tests that run the built `chiaro`.
add_executable(chiaro_tests
  core_config_test.cpp
  core_parameters_test.cpp
  core_error_test.cpp
  core_json_reader_test.cpp
  core_frames_test.cpp
  core_atomic_file_test.cpp
  farm_test.cpp
  core_image_test.cpp
  core_mesh_test.cpp
  core_rng_test.cpp
  core_context_test.cpp
  context_stages_test.cpp
  pattern_coverage_test.cpp
  pattern_shape_test.cpp
  pattern_optimizer_test.cpp
  pattern_stop_test.cpp
  pattern_region_test.cpp
  pattern_weight_test.cpp
  pattern_lock_test.cpp
  pattern_soft_test.cpp
  pattern_merge_test.cpp
  pattern_assembly_test.cpp
  pattern_file_test.cpp
  pattern_memory_test.cpp
  pattern_versions_test.cpp
  pattern_coarse_test.cpp
  cli_pattern_test.cpp
  cli_pattern_continue_test.cpp
  cli_pattern_weight_test.cpp
  soften_test.cpp
  cli_soften_test.cpp
  soften_setup_test.cpp
  motion_test.cpp
  motion_animation_test.cpp
  cli_animate_test.cpp
  render_test.cpp
  cli_render_test.cpp
  shade_test.cpp
  render_strokes_file_test.cpp
  render_light_view_file_test.cpp
  render_gobo_uv_test.cpp
  render_shot_test.cpp
  cli_shot_test.cpp
  cli_pattern_shot_test.cpp
  cli_pattern_shot_soft_test.cpp
  material_test.cpp
  composite_test.cpp
  cli_composite_test.cpp
  cli_readers_test.cpp
  cli_outputs_test.cpp
  cli_flags_test.cpp
  cli_options_test.cpp
  cli_hostile_test.cpp
  image_module_test.cpp
  studio_model_test.cpp
  studio_material_test.cpp
  studio_culling_test.cpp
  studio_shot_test.cpp
  helpers.cpp
)
target_link_libraries(chiaro_tests PRIVATE chiaro_cli chiaro_farm chiaro_studio chiaro_composite chiaro_render chiaro_material chiaro_motion chiaro_soften chiaro_pattern chiaro_core GTest::gtest_main chiaro_warnings
  PkgConfig::FFTW3F PkgConfig::FFTW3 nlohmann_json::nlohmann_json
  OpenImageIO::OpenImageIO  # render_test reads EXR headers as oiiotool would (chiaro's own code loads it as a module)
  ZLIB::ZLIB)  # core_image_test inflates a PNG's rows to see their filters
target_compile_definitions(chiaro_tests PRIVATE
  CHIARO_BIN="$<TARGET_FILE:chiaro>"
  CHIARO_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  CHIARO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(chiaro_tests chiaro)
gtest_discover_tests(chiaro_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
# Label "slow" on the tests named in slow_tests.cmake (over ~4 s under ASan): make check runs
# them, make check-asan leaves them out. ctest reads the file after the discovered tests.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/slow_tests.cmake)

# The installed package, used by an external project (tests/find_package/run.cmake). Release
# builds only: a sanitizer build's static libraries need the sanitizer runtime to link.
if(NOT CHIARO_SANITIZE AND NOT CHIARO_FUZZ)
  add_test(NAME package.find_package
    COMMAND ${CMAKE_COMMAND} -DCHIARO_BUILD=${PROJECT_BINARY_DIR}
      -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/find_package -DWORK=${CMAKE_CURRENT_BINARY_DIR}/find_package
      -DCXX=${CMAKE_CXX_COMPILER} -DCONFIG=$<CONFIG> -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.cmake)
  set_tests_properties(package.find_package PROPERTIES LABELS package TIMEOUT 180)
endif()

# The studio app (apps/studio): replayed logs under Xvfb, label "studio".
add_subdirectory(studio)
# The docs: pictures, tutorials that run (label "docs").
add_subdirectory(docs)
