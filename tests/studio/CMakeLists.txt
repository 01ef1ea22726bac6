# The studio app's tests: replayed logs under a virtual display (Xvfb + Mesa llvmpipe) or
# headless. Label "studio"; not added in sanitizer builds (the app is not built there).
if(NOT TARGET chiaro-studio)
  return()
endif()

add_test(NAME studio.screenshots
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/screenshots.sh $<TARGET_FILE:chiaro-studio>
    ${CMAKE_CURRENT_SOURCE_DIR}/screenshots.json ${CMAKE_CURRENT_SOURCE_DIR}/ref
    ${CMAKE_CURRENT_BINARY_DIR}/screenshots guide leaves optimise soft)
# The light view under the guide (the "lightview" action: the built-in scene from the sun).
add_test(NAME studio.screenshots_lightview
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/screenshots.sh $<TARGET_FILE:chiaro-studio>
    ${CMAKE_CURRENT_SOURCE_DIR}/screenshots_lightview.json ${CMAKE_CURRENT_SOURCE_DIR}/ref
    ${CMAKE_CURRENT_BINARY_DIR}/screenshots_lightview lightview)
# The Shot workspace: the built-in scene's camera painted, then the lit shot live (shot_*).
add_test(NAME studio.screenshots_shot
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/screenshots.sh $<TARGET_FILE:chiaro-studio>
    ${CMAKE_CURRENT_SOURCE_DIR}/screenshots_shot.json ${CMAKE_CURRENT_SOURCE_DIR}/ref
    ${CMAKE_CURRENT_BINARY_DIR}/screenshots_shot shot_painting shot_lit)
add_test(NAME studio.corrupt_inputs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/corrupt_inputs.sh $<TARGET_FILE:chiaro-studio>
    ${CMAKE_CURRENT_BINARY_DIR}/corrupt_inputs)
add_test(NAME studio.cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli.sh $<TARGET_FILE:chiaro-studio> ${CMAKE_CURRENT_BINARY_DIR}/cli)
add_test(NAME studio.ui_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ui_input.sh $<TARGET_FILE:chiaro-studio> ${CMAKE_CURRENT_BINARY_DIR}/ui_input)
add_test(NAME studio.close_dialog
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/close_dialog.sh $<TARGET_FILE:chiaro-studio> ${CMAKE_CURRENT_BINARY_DIR}/close_dialog)
add_test(NAME studio.leaf_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/leaf_input.sh $<TARGET_FILE:chiaro-studio> ${CMAKE_CURRENT_BINARY_DIR}/leaf_input)
add_test(NAME studio.breeze_playback
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/breeze_playback.sh $<TARGET_FILE:chiaro-studio> ${CMAKE_CURRENT_BINARY_DIR}/breeze_playback)
add_test(NAME studio.examples
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples.sh $<TARGET_FILE:chiaro-studio> ${PROJECT_SOURCE_DIR}/examples/studio
    ${CMAKE_CURRENT_BINARY_DIR}/examples)
add_test(NAME studio.material
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/material.sh $<TARGET_FILE:chiaro-studio> $<TARGET_FILE:chiaro>
    ${CMAKE_CURRENT_SOURCE_DIR}/material.json ${CMAKE_CURRENT_SOURCE_DIR}/ref ${CMAKE_CURRENT_BINARY_DIR}/material)
add_test(NAME studio.material_textured
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/material_textured.sh $<TARGET_FILE:chiaro-studio> $<TARGET_FILE:chiaro>
    ${CMAKE_CURRENT_SOURCE_DIR}/ref ${CMAKE_CURRENT_BINARY_DIR}/material_textured)
add_test(NAME studio.material_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/material_input.sh $<TARGET_FILE:chiaro-studio> ${CMAKE_CURRENT_BINARY_DIR}/material_input)
set_tests_properties(studio.examples studio.material studio.material_textured studio.material_input studio.screenshots studio.screenshots_lightview studio.screenshots_shot studio.corrupt_inputs studio.cli studio.ui_input studio.close_dialog studio.leaf_input studio.breeze_playback PROPERTIES
  LABELS studio SKIP_RETURN_CODE 77 TIMEOUT 180)
