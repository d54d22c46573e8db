cmake_minimum_required(VERSION 3.25)
project(morsim VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Headless, embeddable re-implementation of the MORSE simulator's socket middleware")

# The library's ABI version: bump when a public signature or struct changes.
set(MORSIM_SOVERSION 0)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CTest)

# Off by default: a source release must build with whatever warnings a newer
# compiler adds. CI (scripts/test-all.sh) turns it on for every build.
option(MORSIM_WERROR "Treat warnings as errors" OFF)
option(MORSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MORSIM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(MORSIM_BUILD_TESTS "Build the test suite" ON)
option(MORSIM_BUILD_BENCH "Build the benchmarks" ON)
# Scene queries (lib/physics/query.c) through Embree 3; OFF: ODE's rays, slower.
option(MORSIM_EMBREE "Scene queries through Embree 3 (libembree-dev)" ON)
# Passive objects' triangle meshes from Wavefront OBJ files (tinyobjloader's
# header, compiled into lib/cxx/objmesh.cc).
option(MORSIM_OBJ "Triangle meshes from OBJ files (libtinyobjloader-dev)" ON)

set(MORSIM_WARNINGS -Wall -Wextra -Wshadow -Wno-unused-parameter)
if(MORSIM_WERROR)
  list(APPEND MORSIM_WARNINGS -Werror)
endif()
if(MORSIM_SANITIZE)
  # float-cast-overflow is not part of gcc's `undefined` set.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUV REQUIRED IMPORTED_TARGET libuv>=1.44)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode>=0.16)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson>=1.7.15)
# WGS-84 geodesy (lib/cxx/geodesy.cc): Debian 12's libgeographiclib-dev 2.1 ships geographiclib.pc.
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib>=2.1)
# MCAP recording (lib/cxx/mcap_writer.cc): chunk compression.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd>=1.4)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4>=1.9)
# The live view (lib/net/view.c): libwebsockets 4.1 with its libuv event
# library (Debian 12: libwebsockets-dev, libwebsockets-evlib-uv, loaded at
# run time). ON when found, like MORSIM_EMBREE; OFF builds without it.
pkg_check_modules(LWS QUIET IMPORTED_TARGET libwebsockets>=4.1)
find_library(LWS_EVLIB_UV NAMES websockets-evlib_uv)
if(LWS_FOUND AND LWS_EVLIB_UV)
  set(_morsim_view_default ON)
else()
  set(_morsim_view_default OFF)
endif()
option(MORSIM_VIEW "Live view over the Foxglove WebSocket protocol (libwebsockets-dev, libwebsockets-evlib-uv)"
       ${_morsim_view_default})
if(MORSIM_VIEW AND NOT (LWS_FOUND AND LWS_EVLIB_UV))
  message(FATAL_ERROR "libwebsockets 4.1 with its libuv plugin not found: install libwebsockets-dev and libwebsockets-evlib-uv, or configure with -DMORSIM_VIEW=OFF (no live view)")
endif()
# Scale-out over several processes (lib/cluster/, doc/cluster.md): Cyclone
# DDS 0.10's C API (Debian 12: cyclonedds-dev) and its IDL compiler
# (cyclonedds-tools' idlc) for the topic types.
find_package(CycloneDDS 0.10 REQUIRED)
find_program(MORSIM_IDLC idlc REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(double-conversion REQUIRED)
if(MORSIM_EMBREE)
  find_package(embree 3.13 CONFIG)
  if(NOT embree_FOUND)
    message(FATAL_ERROR "Embree 3 not found: install libembree-dev, or configure with -DMORSIM_EMBREE=OFF (scene queries then use ODE's rays)")
  endif()
endif()

if(MORSIM_OBJ)
  find_path(TINYOBJLOADER_INCLUDE_DIR tiny_obj_loader.h)
  if(NOT TINYOBJLOADER_INCLUDE_DIR)
    message(FATAL_ERROR "tiny_obj_loader.h not found: install libtinyobjloader-dev, or configure with -DMORSIM_OBJ=OFF (no mesh passive objects)")
  endif()
endif()

add_subdirectory(lib)
add_subdirectory(tools)
if(MORSIM_BUILD_TESTS AND BUILD_TESTING)
  pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check>=0.15)
  add_subdirectory(tests)
endif()
if(MORSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/install.cmake)
