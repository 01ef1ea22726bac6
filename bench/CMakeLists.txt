add_executable(pattern_bench pattern_bench.cpp)
target_link_libraries(pattern_bench PRIVATE chiaro_pattern chiaro_core chiaro_warnings)
set_target_properties(pattern_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(soften_bench soften_bench.cpp)
target_link_libraries(soften_bench PRIVATE chiaro_soften chiaro_core benchmark::benchmark chiaro_warnings)
set_target_properties(soften_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(animate_bench animate_bench.cpp)
target_link_libraries(animate_bench PRIVATE chiaro_motion chiaro_soften chiaro_core benchmark::benchmark chiaro_warnings)
set_target_properties(animate_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(composite_bench composite_bench.cpp)
target_link_libraries(composite_bench PRIVATE chiaro_composite chiaro_core benchmark::benchmark chiaro_warnings)
set_target_properties(composite_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(material_bench material_bench.cpp)
target_link_libraries(material_bench PRIVATE chiaro_material chiaro_core benchmark::benchmark chiaro_warnings)
target_compile_definitions(material_bench PRIVATE CHIARO_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
set_target_properties(material_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE chiaro_render chiaro_core chiaro_warnings)
target_compile_definitions(render_bench PRIVATE CHIARO_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
set_target_properties(render_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(studio_bench studio_bench.cpp)
target_link_libraries(studio_bench PRIVATE chiaro_studio chiaro_core chiaro_warnings)
set_target_properties(studio_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# material_view_bench (Issue 14) is defined in apps/studio/CMakeLists.txt, next to the app it draws with.

add_executable(shot_bench shot_bench.cpp)
target_link_libraries(shot_bench PRIVATE chiaro_render chiaro_core chiaro_warnings)
set_target_properties(shot_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
