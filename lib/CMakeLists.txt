# libmorsim: one folder per layer (see doc/architecture.md). Sources are
# picked up per layer so that adding a component is adding a file (plus its
# line in components/registry.c).
set(MORSIM_LAYERS core proto cxx physics components world services net api)
set(MORSIM_SOURCES "")
foreach(layer IN LISTS MORSIM_LAYERS)
  file(GLOB layer_sources CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.c
       ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cc)
  list(APPEND MORSIM_SOURCES ${layer_sources})
endforeach()

# Compiled once, linked twice: into libmorsim.so (internal symbols hidden)
# and into a static archive the unit tests use to reach internal functions.
add_library(morsim_objects OBJECT ${MORSIM_SOURCES})
target_include_directories(morsim_objects
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_compile_definitions(morsim_objects PRIVATE MORSIM_BUILDING_LIBRARY _GNU_SOURCE)
target_compile_options(morsim_objects PRIVATE ${MORSIM_WARNINGS})
target_link_libraries(morsim_objects PUBLIC PkgConfig::LIBUV PkgConfig::ODE PkgConfig::CJSON
                                            Eigen3::Eigen double-conversion::double-conversion)
if(MORSIM_EMBREE)
  target_compile_definitions(morsim_objects PRIVATE MORSIM_HAVE_EMBREE)
  target_link_libraries(morsim_objects PUBLIC embree)
endif()

add_library(morsim SHARED $<TARGET_OBJECTS:morsim_objects>)
add_library(morsim::morsim ALIAS morsim)
set_target_properties(morsim PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${MORSIM_SOVERSION}
  LINKER_LANGUAGE CXX)
target_include_directories(morsim PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(morsim PRIVATE PkgConfig::LIBUV PkgConfig::ODE PkgConfig::CJSON
                                     double-conversion::double-conversion m)
if(MORSIM_EMBREE)
  target_link_libraries(morsim PRIVATE embree)
endif()
target_link_options(morsim PRIVATE -Wl,--as-needed)
# Every symbol resolved at link time, except in sanitized builds: clang puts
# its sanitizer runtime into the executable, not into shared objects.
if(NOT MORSIM_SANITIZE)
  target_link_options(morsim PRIVATE -Wl,--no-undefined)
endif()

add_library(morsim_static STATIC $<TARGET_OBJECTS:morsim_objects>)
target_link_libraries(morsim_static PUBLIC morsim_objects m)
set_target_properties(morsim_static PROPERTIES LINKER_LANGUAGE CXX)
