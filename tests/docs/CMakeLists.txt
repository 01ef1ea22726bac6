# The docs' tests (label "docs"): every picture a page shows exists and is small
# (check_images.py), the Python tutorial's blocks run (run_blocks.py), and the studio
# tutorial's blocks and pictures: docs-images' studio part under Xvfb (labels studio and docs;
# it skips without xvfb-run). Release builds with the Python module only, as tests/python.
set(_docs_python /usr/bin/python3)  # Debian's, with numpy (the Makefile's too)
add_test(NAME docs.images COMMAND ${_docs_python} ${CMAKE_CURRENT_SOURCE_DIR}/check_images.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.images PROPERTIES LABELS docs TIMEOUT 60)
if(NOT CHIARO_PYTHON OR NOT TARGET chiaro OR NOT CMAKE_BUILD_TYPE STREQUAL "Release" OR CHIARO_SANITIZE)
  return()
endif()
add_test(NAME docs.tutorial_python
  COMMAND ${_docs_python} ${CMAKE_CURRENT_SOURCE_DIR}/run_blocks.py ${PROJECT_BINARY_DIR}
    ${PROJECT_SOURCE_DIR}/docs/tutorial-python.md)
set_tests_properties(docs.tutorial_python PROPERTIES LABELS docs TIMEOUT 120 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
if(TARGET chiaro-studio)
  add_test(NAME docs.studio_tutorial
    COMMAND sh -c "command -v xvfb-run > /dev/null || { echo 'SKIP: xvfb-run not found'; exit 77; }; exec \"$0\" \"$@\""
      ${_docs_python} ${PROJECT_SOURCE_DIR}/tools/docs_images.py ${PROJECT_BINARY_DIR} studio
      --out ${CMAKE_CURRENT_BINARY_DIR}/studio/img --work ${CMAKE_CURRENT_BINARY_DIR}/studio)
  set_tests_properties(docs.studio_tutorial PROPERTIES LABELS "studio;docs" SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
