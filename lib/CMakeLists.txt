# libmorsim: one folder per layer, lowest first (doc/architecture.md). Each
# layer is a library of its own that may use only the layers before it:
# after each layer, a link check (a shared object of that layer and the ones
# below, every symbol resolved) makes the build refuse a call that goes up.
# Sources are globbed, so adding a component is adding a file (plus its row
# in components/types.h).
set(MORSIM_LAYERS core cxx proto physics components world services cluster net api)
set(MORSIM_LAYERS ${MORSIM_LAYERS} PARENT_SCOPE) # tests/fuzz instruments each layer

# What each layer uses from outside (its headers and libraries).
set(MORSIM_DEPS_core "")
set(MORSIM_DEPS_cxx Eigen3::Eigen double-conversion::double-conversion PkgConfig::GEOGRAPHICLIB
    PkgConfig::ZSTD PkgConfig::LZ4)
set(MORSIM_DEPS_proto PkgConfig::CJSON)
set(MORSIM_DEPS_physics PkgConfig::ODE)
if(MORSIM_EMBREE)
  list(APPEND MORSIM_DEPS_physics embree)
endif()
set(MORSIM_DEPS_components PkgConfig::CJSON)
set(MORSIM_DEPS_world PkgConfig::CJSON)
set(MORSIM_DEPS_services PkgConfig::CJSON)
set(MORSIM_DEPS_cluster CycloneDDS::ddsc)
set(MORSIM_DEPS_net PkgConfig::LIBUV PkgConfig::CJSON)
if(MORSIM_VIEW)
  list(APPEND MORSIM_DEPS_net PkgConfig::LWS)
endif()
set(MORSIM_DEPS_api PkgConfig::LIBUV PkgConfig::CJSON)

set(MORSIM_LAYER_OBJECTS "")
set(MORSIM_LAYER_DEPS m)
set(previous "")
foreach(layer IN LISTS MORSIM_LAYERS)
  file(GLOB layer_sources CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.c
       ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cc)
  if(layer STREQUAL "cluster")
    # The DDS topic types, compiled from IDL by Cyclone's idlc.
    set(_idl ${CMAKE_CURRENT_SOURCE_DIR}/cluster/morsim_cluster.idl)
    set(_idl_out ${CMAKE_CURRENT_BINARY_DIR}/cluster_idl)
    add_custom_command(OUTPUT ${_idl_out}/morsim_cluster.c ${_idl_out}/morsim_cluster.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${_idl_out}
      COMMAND ${MORSIM_IDLC} -o ${_idl_out} ${_idl}
      DEPENDS ${_idl}
      COMMENT "Compiling the cluster's DDS types (idlc)")
    list(APPEND layer_sources ${_idl_out}/morsim_cluster.c)
  endif()
  add_library(morsim_${layer} OBJECT ${layer_sources})
  if(layer STREQUAL "cluster")
    target_include_directories(morsim_cluster PRIVATE ${_idl_out})
    # idlc's output is not ours to keep warning-free.
    set_source_files_properties(${_idl_out}/morsim_cluster.c PROPERTIES COMPILE_OPTIONS "-w")
  endif()
  target_include_directories(morsim_${layer}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
  target_compile_definitions(morsim_${layer} PRIVATE MORSIM_BUILDING_LIBRARY _GNU_SOURCE)
  target_compile_options(morsim_${layer} PRIVATE ${MORSIM_WARNINGS})
  set_target_properties(morsim_${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # A layer sees the headers of the layers below it (through theirs) and
  # of its own dependencies, nothing above.
  target_link_libraries(morsim_${layer} PUBLIC ${previous} ${MORSIM_DEPS_${layer}})
  if((layer STREQUAL "net" OR layer STREQUAL "api") AND MORSIM_VIEW)
    target_compile_definitions(morsim_${layer} PRIVATE MORSIM_HAVE_VIEW)
  endif()
  if(layer STREQUAL "physics" AND MORSIM_EMBREE)
    target_compile_definitions(morsim_physics PRIVATE MORSIM_HAVE_EMBREE)
  endif()
  if(layer STREQUAL "cxx" AND MORSIM_OBJ)
    target_compile_definitions(morsim_cxx PRIVATE MORSIM_HAVE_OBJ)
    target_include_directories(morsim_cxx SYSTEM PRIVATE ${TINYOBJLOADER_INCLUDE_DIR})
  endif()
  if(layer STREQUAL "cxx")
    # The MCAP C++ library (header-only, vendored): lib/cxx/mcap_writer.cc.
    target_include_directories(morsim_cxx SYSTEM PRIVATE ${PROJECT_SOURCE_DIR}/third_party/mcap/include)
  endif()
  list(APPEND MORSIM_LAYER_OBJECTS $<TARGET_OBJECTS:morsim_${layer}>)
  list(APPEND MORSIM_LAYER_DEPS ${MORSIM_DEPS_${layer}})
  set(previous morsim_${layer})

  # The link check. Sanitized builds leave it out (clang's runtime lives in
  # the executable); the normal CI build runs it.
  if(NOT MORSIM_SANITIZE AND NOT layer STREQUAL "api")
    add_library(morsim_layer_check_${layer} SHARED ${MORSIM_LAYER_OBJECTS})
    target_link_libraries(morsim_layer_check_${layer} PRIVATE ${MORSIM_LAYER_DEPS})
    target_link_options(morsim_layer_check_${layer} PRIVATE -Wl,--no-undefined)
    set_target_properties(morsim_layer_check_${layer} PROPERTIES LINKER_LANGUAGE CXX)
  endif()
endforeach()

# Environments are data (lib/api/environments/*.json), embedded into the
# api layer at build time: the library needs no data directory, so it
# stays relocatable.
file(GLOB_RECURSE MORSIM_ENV_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/api/environments/*.json)
set(MORSIM_ENV_C ${CMAKE_CURRENT_BINARY_DIR}/environments_data.c)
add_custom_command(OUTPUT ${MORSIM_ENV_C}
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR}/api/environments -DOUT=${MORSIM_ENV_C}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_environments.cmake
  DEPENDS ${MORSIM_ENV_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_environments.cmake
  COMMENT "Embedding the environments' data")
target_sources(morsim_api PRIVATE ${MORSIM_ENV_C})

# The live view's browser page (lib/net/view_page/: HTML, JS, CSS), embedded
# into the net layer the same way: served by lib/net/view.c, no install path.
if(MORSIM_VIEW)
  file(GLOB MORSIM_PAGE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/net/view_page/*)
  set(MORSIM_PAGE_C ${CMAKE_CURRENT_BINARY_DIR}/view_page_data.c)
  add_custom_command(OUTPUT ${MORSIM_PAGE_C}
    COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR}/net/view_page -DOUT=${MORSIM_PAGE_C}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_view_page.cmake
    DEPENDS ${MORSIM_PAGE_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_view_page.cmake
    COMMENT "Embedding the live view's browser page")
  target_sources(morsim_net PRIVATE ${MORSIM_PAGE_C})
endif()

# Every layer's objects, linked twice: into libmorsim.so (internal symbols
# hidden; its own --no-undefined is the check of the top layer) and into a
# static archive the unit tests, fuzzers and benches use to reach internal
# functions.
# morsim_objects: what code built against the internals (the static
# archive's users) needs: the headers and every layer's dependencies.
add_library(morsim_objects INTERFACE)
target_include_directories(morsim_objects INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(morsim_objects INTERFACE ${MORSIM_LAYER_DEPS})

add_library(morsim SHARED ${MORSIM_LAYER_OBJECTS})
add_library(morsim::morsim ALIAS morsim)
set_target_properties(morsim PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${MORSIM_SOVERSION}
  LINKER_LANGUAGE CXX)
target_include_directories(morsim PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(morsim PRIVATE PkgConfig::LIBUV PkgConfig::ODE PkgConfig::CJSON CycloneDDS::ddsc
                                     double-conversion::double-conversion
                                     PkgConfig::GEOGRAPHICLIB PkgConfig::ZSTD PkgConfig::LZ4 m)
if(MORSIM_EMBREE)
  target_link_libraries(morsim PRIVATE embree)
endif()
if(MORSIM_VIEW)
  target_link_libraries(morsim PRIVATE PkgConfig::LWS)
endif()
target_link_options(morsim PRIVATE -Wl,--as-needed
                    -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/libmorsim.map)
set_property(TARGET morsim APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/libmorsim.map)
# Every symbol resolved at link time, except in sanitized builds: clang puts
# its sanitizer runtime into the executable, not into shared objects.
if(NOT MORSIM_SANITIZE)
  target_link_options(morsim PRIVATE -Wl,--no-undefined)
endif()

add_library(morsim_static STATIC ${MORSIM_LAYER_OBJECTS})
target_link_libraries(morsim_static PUBLIC morsim_objects m)
set_target_properties(morsim_static PROPERTIES LINKER_LANGUAGE CXX)
