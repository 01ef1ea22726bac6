# chiaro:: alias targets, `make install` and the exported CMake package.
#
# Every static library chiaro_<name> defined under src/ becomes chiaro::<name> (an alias in
# this build, the exported name when installed); the image module chiaro_imageio becomes
# chiaro::imageio. Found from the targets the src/ folders define, so a new library needs
# no edit here. Installed: headers (include/chiaro/...), the static libraries and the image
# module (lib/), the CLI (bin/), and the package (lib/cmake/chiaro/: chiaroConfig.cmake,
# chiaroConfigVersion.cmake, chiaroTargets*.cmake).
include(CMakePackageConfigHelpers)

set(CHIARO_EXPORTED_LIBRARIES "")
file(GLOB _chiaro_src_dirs LIST_DIRECTORIES true "${PROJECT_SOURCE_DIR}/src/*")
foreach(_dir IN LISTS _chiaro_src_dirs)
  if(NOT EXISTS "${_dir}/CMakeLists.txt")
    continue()
  endif()
  get_property(_targets DIRECTORY "${_dir}" PROPERTY BUILDSYSTEM_TARGETS)
  foreach(_t IN LISTS _targets)
    get_target_property(_type ${_t} TYPE)
    if(NOT _type MATCHES "^(STATIC_LIBRARY|MODULE_LIBRARY)$" OR NOT _t MATCHES "^chiaro_(.+)$")
      continue()
    endif()
    set(_name ${CMAKE_MATCH_1})
    if(NOT TARGET chiaro::${_name})
      add_library(chiaro::${_name} ALIAS ${_t})
    endif()
    set_target_properties(${_t} PROPERTIES EXPORT_NAME ${_name})
    list(APPEND CHIARO_EXPORTED_LIBRARIES ${_t})
    if(NOT _type STREQUAL "STATIC_LIBRARY")
      continue()
    endif()
    # Public include folders: from the source tree when building, include/ when installed.
    get_target_property(_incs ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    set(_new_incs "")
    foreach(_inc IN LISTS _incs)
      string(FIND "${_inc}" "${PROJECT_SOURCE_DIR}/" _in_source)
      string(FIND "${_inc}" "${PROJECT_BINARY_DIR}/" _in_build)
      if((_in_source EQUAL 0 OR _in_build EQUAL 0) AND NOT _inc MATCHES "[$]<")
        list(APPEND _new_incs "$<BUILD_INTERFACE:${_inc}>")
        if(IS_DIRECTORY "${_inc}/chiaro")
          install(DIRECTORY "${_inc}/chiaro" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
        endif()
      elseif(_inc)
        list(APPEND _new_incs "${_inc}")
      endif()
    endforeach()
    list(APPEND _new_incs "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    set_property(TARGET ${_t} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${_new_incs}")
    # chiaro_warnings (our compile flags) is for this build only.
    get_target_property(_links ${_t} INTERFACE_LINK_LIBRARIES)
    if(_links)
      string(REPLACE "$<LINK_ONLY:chiaro_warnings>" "$<LINK_ONLY:$<BUILD_INTERFACE:chiaro_warnings>>" _links "${_links}")
      set_property(TARGET ${_t} PROPERTY INTERFACE_LINK_LIBRARIES "${_links}")
    endif()
  endforeach()
endforeach()

set(CHIARO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/chiaro)
install(TARGETS ${CHIARO_EXPORTED_LIBRARIES} EXPORT chiaroTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(TARGET chiaro)
  install(TARGETS chiaro RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT chiaroTargets NAMESPACE chiaro:: DESTINATION ${CHIARO_CMAKE_DIR})
configure_package_config_file(cmake/chiaroConfig.cmake.in ${PROJECT_BINARY_DIR}/chiaroConfig.cmake
  INSTALL_DESTINATION ${CHIARO_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_LIBDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/chiaroConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/chiaroConfig.cmake ${PROJECT_BINARY_DIR}/chiaroConfigVersion.cmake
  DESTINATION ${CHIARO_CMAKE_DIR})
