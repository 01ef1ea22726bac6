# chiaro's Python module (pybind11 from Debian's pybind11-dev; Debian's python3 with numpy).
# Built into ${CMAKE_BINARY_DIR}/python/chiaro (importable with PYTHONPATH=<build>/python)
# and installed under <prefix>/lib/python3/dist-packages/chiaro (CHIARO_PYTHON_INSTALL_DIR).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # the first python3 on PATH may lack numpy
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND)
  message(FATAL_ERROR "chiaro: the Python module needs python3-dev and python3-numpy (or -DCHIARO_PYTHON=OFF)")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
chiaro_require(pybind11_FOUND pybind11-dev)

set(CHIARO_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "")
# NO_EXTRAS: no link-time optimisation (minutes of serial LTRANS on a busy machine for no
# measurable gain: the time is spent in the static libraries, built without LTO).
pybind11_add_module(_chiaro NO_EXTRAS
  src/module.cpp
  src/errors.cpp
  src/context.cpp
  src/util.cpp
  src/images.cpp
  src/pattern.cpp
  src/soften.cpp
  src/material.cpp
  src/render.cpp
  src/composite.cpp
  src/parameters.cpp
)
target_link_libraries(_chiaro PRIVATE chiaro_composite chiaro_render chiaro_material chiaro_soften chiaro_motion chiaro_pattern chiaro_core tomlplusplus::tomlplusplus
  nlohmann_json::nlohmann_json chiaro_warnings)
set_target_properties(_chiaro PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CHIARO_PYTHON_DIR}/chiaro
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# The pure-Python part and the stubs, copied next to the extension at build time.
set(_py_files chiaro/__init__.py chiaro/__init__.pyi chiaro/py.typed)
set(_py_out "")
foreach(_f IN LISTS _py_files)
  add_custom_command(OUTPUT ${CHIARO_PYTHON_DIR}/${_f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${_f} ${CHIARO_PYTHON_DIR}/${_f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_f})
  list(APPEND _py_out ${CHIARO_PYTHON_DIR}/${_f})
endforeach()
add_custom_target(chiaro_python_files ALL DEPENDS ${_py_out})
add_dependencies(_chiaro chiaro_python_files)

set(CHIARO_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
  "Where `cmake --install` puts the chiaro package, relative to the prefix")
install(TARGETS _chiaro LIBRARY DESTINATION ${CHIARO_PYTHON_INSTALL_DIR}/chiaro COMPONENT python)
install(FILES ${_py_files} DESTINATION ${CHIARO_PYTHON_INSTALL_DIR}/chiaro COMPONENT python)

# The pytest suite (tests/python) and the examples, in the Release build only: not under
# the sanitizers, which would need CPython preloaded with ASan.
if(CHIARO_BUILD_TESTS AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT CHIARO_SANITIZE)
  set(_py_env "PYTHONPATH=${CHIARO_PYTHON_DIR}" "PYTHONDONTWRITEBYTECODE=1")
  if(TARGET chiaro)
    list(APPEND _py_env "CHIARO_CLI=$<TARGET_FILE:chiaro>")
  endif()
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_tests PROPERTIES LABELS python ENVIRONMENT "${_py_env}" TIMEOUT 300)
endif()
