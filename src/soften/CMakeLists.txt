add_library(chiaro_soften STATIC
  src/kernel.cpp
  src/convolver.cpp
  src/params.cpp
  src/soften.cpp
  src/outputs.cpp
)
target_include_directories(chiaro_soften PUBLIC include)
target_link_libraries(chiaro_soften
  PUBLIC chiaro_pattern chiaro_core
  PRIVATE chiaro_warnings PkgConfig::FFTW3F)
