# A program outside chiaro's build that uses the installed package (tests/find_package/run.cmake).
cmake_minimum_required(VERSION 3.20)
project(chiaro_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(chiaro 0.1 REQUIRED CONFIG)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE chiaro::composite chiaro::render chiaro::motion chiaro::soften
  chiaro::pattern chiaro::material chiaro::core)
# What the package says about the module, for run.cmake to compare with what was loaded.
file(WRITE ${CMAKE_BINARY_DIR}/imageio_module.txt "${chiaro_IMAGEIO_MODULE}")
