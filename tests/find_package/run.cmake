# ctest package.find_package: install this build into a fresh prefix, build a program that
# finds it with find_package(chiaro), run it, and check that the image module it loaded is
# the installed one. Also runs the installed CLI once on an image.
# -D: CHIARO_BUILD (the build folder), SOURCE (this folder), WORK (a scratch folder),
#     CXX (the compiler), CONFIG (the build type).
file(REMOVE_RECURSE "${WORK}")
set(prefix "${WORK}/prefix")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()

run("install" ${CMAKE_COMMAND} --install "${CHIARO_BUILD}" --prefix "${prefix}" --config "${CONFIG}")
foreach(f bin/chiaro include/chiaro/core/image.h lib/cmake/chiaro/chiaroConfig.cmake
          lib/cmake/chiaro/chiaroConfigVersion.cmake lib/libchiaro_imageio.so lib/libchiaro_core.a)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()

run("configure" ${CMAKE_COMMAND} -S "${SOURCE}" -B "${WORK}/build" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_PREFIX_PATH=${prefix}")
run("build" ${CMAKE_COMMAND} --build "${WORK}/build")
file(READ "${WORK}/build/imageio_module.txt" expected)

# Without $CHIARO_IMAGEIO_MODULE, and from another folder, the installed module is found.
set(ENV{CHIARO_IMAGEIO_MODULE} "")
run("consumer" "${WORK}/build/consumer" "${WORK}/out.png")
string(STRIP "${out}" out)
file(REAL_PATH "${expected}" expected)
string(REGEX REPLACE "^module=" "" loaded "${out}")
file(REAL_PATH "${loaded}" loaded)
if(NOT loaded STREQUAL expected)
  message(FATAL_ERROR "the consumer loaded '${loaded}', not the installed '${expected}'")
endif()

# The installed CLI finds the module next to it (prefix/bin -> prefix/lib), and --version
# loads nothing.
run("installed chiaro --version" "${prefix}/bin/chiaro" --version)
run("installed chiaro render" "${prefix}/bin/chiaro" render --size 16x9 --spp 1 --mask "${WORK}/out.png"
    -o "${WORK}/c.png" -q)
if(NOT EXISTS "${WORK}/c.png")
  message(FATAL_ERROR "the installed chiaro wrote no image")
endif()
message(STATUS "package test: ${loaded}")
