add_library(chiaro_farm STATIC src/farm.cpp)
target_include_directories(chiaro_farm PUBLIC include)
target_link_libraries(chiaro_farm PUBLIC chiaro_core PRIVATE chiaro_warnings)
