# Install rules for morsim, included as the last line of the top-level
# CMakeLists.txt. Everything goes below CMAKE_INSTALL_PREFIX, in the
# GNUInstallDirs layout (multiarch libdir on Debian):
#
#   <libdir>/libmorsim.so.<version>, .so.<SOVERSION>, .so     (library)
#   <includedir>/morsim/*.h                                   (headers)
#   <libdir>/pkgconfig/morsim.pc                              (pkg-config)
#   <libdir>/cmake/morsim/morsim{Config,ConfigVersion,Targets*}.cmake
#   <bindir>/morsim-server, <mandir>/man1/morsim-server.1
#
# Components: "Runtime" (the versioned library and the server) and
# "Development" (the namelink, headers, .pc and CMake package), so that
# `cmake --install build --component Runtime` gives only what users run.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(MORSIM_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/morsim"
    CACHE STRING "Where morsimConfig.cmake goes, relative to the prefix")
set(MORSIM_INSTALL_PKGCONFIGDIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig"
    CACHE STRING "Where morsim.pc goes, relative to the prefix")
mark_as_advanced(MORSIM_INSTALL_CMAKEDIR MORSIM_INSTALL_PKGCONFIGDIR)

# ------------------------------------------------------------ the library

install(TARGETS morsim
  EXPORT morsimTargets
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
          COMPONENT Runtime
          NAMELINK_COMPONENT Development
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT Development
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT Runtime
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/morsim"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
  COMPONENT Development
  FILES_MATCHING PATTERN "*.h")

# ------------------------------------------------------- the CMake package

# For the shared library, the private dependencies (libuv, ODE, cJSON,
# double-conversion) do not appear in the exported target's interface, so
# the config needs no find_dependency(). Should morsim ever be built as a
# static library, its link interface names PkgConfig::LIBUV & co., and the
# config then finds them again (MORSIM_CONFIG_STATIC below).
get_target_property(_morsim_type morsim TYPE)
if(_morsim_type STREQUAL "STATIC_LIBRARY")
  set(MORSIM_CONFIG_STATIC 1)
else()
  set(MORSIM_CONFIG_STATIC 0)
endif()
unset(_morsim_type)

install(EXPORT morsimTargets
  NAMESPACE morsim::
  FILE morsimTargets.cmake
  DESTINATION "${MORSIM_INSTALL_CMAKEDIR}"
  COMPONENT Development)

configure_package_config_file(
  "${CMAKE_CURRENT_LIST_DIR}/morsimConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/cmake/morsimConfig.cmake"
  INSTALL_DESTINATION "${MORSIM_INSTALL_CMAKEDIR}"
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR)

# 0.x: a minor release may change the API, so only the same MAJOR.MINOR
# satisfies a request; from 1.0 on, the same major version does.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_morsim_compat SameMinorVersion)
else()
  set(_morsim_compat SameMajorVersion)
endif()
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/cmake/morsimConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY ${_morsim_compat})
unset(_morsim_compat)

install(FILES
  "${PROJECT_BINARY_DIR}/cmake/morsimConfig.cmake"
  "${PROJECT_BINARY_DIR}/cmake/morsimConfigVersion.cmake"
  DESTINATION "${MORSIM_INSTALL_CMAKEDIR}"
  COMPONENT Development)

# ------------------------------------------------------------- pkg-config

# Relocatable: every path is relative to the .pc file's own directory
# (${pcfiledir}), so the tree can be moved or unpacked under any prefix.
foreach(_dir LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${_dir}}")
    message(FATAL_ERROR "morsim: CMAKE_INSTALL_${_dir} must be relative to "
            "the prefix for a relocatable morsim.pc (got ${CMAKE_INSTALL_${_dir}})")
  endif()
endforeach()
if(IS_ABSOLUTE "${MORSIM_INSTALL_PKGCONFIGDIR}")
  message(FATAL_ERROR "morsim: MORSIM_INSTALL_PKGCONFIGDIR must be relative to the prefix")
endif()
# "lib/x86_64-linux-gnu/pkgconfig" -> "../../.."
set(_morsim_up "")
set(_morsim_rest "${MORSIM_INSTALL_PKGCONFIGDIR}")
while(NOT _morsim_rest STREQUAL "" AND NOT _morsim_rest STREQUAL ".")
  get_filename_component(_morsim_rest "${_morsim_rest}" DIRECTORY)
  if(_morsim_up STREQUAL "")
    set(_morsim_up "..")
  else()
    string(APPEND _morsim_up "/..")
  endif()
endwhile()
set(MORSIM_PC_PREFIX "\${pcfiledir}/${_morsim_up}")
unset(_morsim_up)
unset(_morsim_rest)

# Static linking against libmorsim needs Embree too when it is built in.
if(MORSIM_EMBREE)
  set(MORSIM_PC_EMBREE "-lembree3 ")
else()
  set(MORSIM_PC_EMBREE "")
endif()
# And libwebsockets when the live view is built in (MORSIM_VIEW).
if(MORSIM_VIEW)
  set(MORSIM_PC_VIEW " libwebsockets >= 4.1")
else()
  set(MORSIM_PC_VIEW "")
endif()
configure_file("${CMAKE_CURRENT_LIST_DIR}/morsim.pc.in"
               "${PROJECT_BINARY_DIR}/morsim.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/morsim.pc"
  DESTINATION "${MORSIM_INSTALL_PKGCONFIGDIR}"
  COMPONENT Development)

# ------------------------------------------------------------- the server

install(TARGETS morsim-server
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT Runtime)
install(FILES "${PROJECT_SOURCE_DIR}/doc/morsim-server.1"
  DESTINATION "${CMAKE_INSTALL_MANDIR}/man1"
  COMPONENT Runtime)
