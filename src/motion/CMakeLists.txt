add_library(chiaro_motion STATIC
  src/excitation.cpp
  src/oscillator.cpp
  src/fcm.cpp
  src/breeze.cpp
  src/animation.cpp
  src/video.cpp
)
target_include_directories(chiaro_motion PUBLIC include)
target_link_libraries(chiaro_motion
  PUBLIC chiaro_soften chiaro_pattern chiaro_core
  PRIVATE chiaro_warnings PkgConfig::FFTW3F)
