# Unit tests: tests/unit/test_<module>.c, one Check executable each, linked
# against the static archive so that internal functions can be tested.
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.c)
foreach(src IN LISTS unit_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${MORSIM_WARNINGS})
  target_compile_definitions(${name} PRIVATE _GNU_SOURCE)
  target_link_libraries(${name} PRIVATE morsim_static PkgConfig::CHECK)
  add_test(NAME unit.${name} COMMAND ${name})
  set_tests_properties(unit.${name} PROPERTIES ENVIRONMENT "CK_FORK=no" TIMEOUT 120)
endforeach()

# Every public header compiles on its own, in C and in C++.
file(GLOB public_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/morsim/*.h)
set(header_check_sources "")
foreach(hdr IN LISTS public_headers)
  get_filename_component(hname ${hdr} NAME_WE)
  foreach(lang c cc)
    set(out ${CMAKE_CURRENT_BINARY_DIR}/header_check/${hname}_alone.${lang})
    file(WRITE ${out} "#include <morsim/${hname}.h>\n#include <morsim/${hname}.h>\nint morsim_header_check_${hname}_${lang}(void);\nint morsim_header_check_${hname}_${lang}(void) { return 0; }\n")
    list(APPEND header_check_sources ${out})
  endforeach()
endforeach()
add_library(morsim_header_check STATIC ${header_check_sources})
target_include_directories(morsim_header_check PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(morsim_header_check PRIVATE PkgConfig::LIBUV)
# <uv.h> itself needs POSIX types that strict C11 hides.
target_compile_definitions(morsim_header_check PRIVATE _POSIX_C_SOURCE=200809L)
target_compile_options(morsim_header_check PRIVATE ${MORSIM_WARNINGS} $<$<COMPILE_LANGUAGE:C>:-Wpedantic>)

# Integration tests: pytest files that start the real morsim-server and talk
# to it over real sockets. Each file is one ctest test.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  file(GLOB integ_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_*.py)
  foreach(src IN LISTS integ_sources)
    get_filename_component(name ${src} NAME_WE)
    add_test(NAME integration.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${src})
    set_tests_properties(integration.${name} PROPERTIES
      TIMEOUT 600
      SKIP_RETURN_CODE 5  # pytest: every test of the file skipped at import (no network)
      ENVIRONMENT "MORSIM_SERVER=$<TARGET_FILE:morsim-server>;MORSIM_LIBRARY=$<TARGET_FILE:morsim>;MORSIM_BUILD_DIR=${PROJECT_BINARY_DIR}")
  endforeach()

  # Differential conformance: MORSE's own request code (vendored, Blender
  # stubbed) against morsim-server, byte for byte (tests/conformance/).
  file(GLOB conformance_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/conformance/test_*.py)
  foreach(src IN LISTS conformance_sources)
    get_filename_component(name ${src} NAME_WE)
    add_test(NAME conformance.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -s -p no:cacheprovider ${src})
    set_tests_properties(conformance.${name} PROPERTIES
      TIMEOUT 300
      ENVIRONMENT "MORSIM_SERVER=$<TARGET_FILE:morsim-server>;MORSIM_LIBRARY=$<TARGET_FILE:morsim>;MORSIM_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()

  # The Python package (bindings/python): builder semantics, `morsim run`,
  # morsim.client on every installed CPython, pymorse 1.4 from PyPI.
  file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(src IN LISTS py_tests)
    get_filename_component(name ${src} NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${src})
    set_tests_properties(python.${name} PROPERTIES
      TIMEOUT 900
      SKIP_RETURN_CODE 5
      ENVIRONMENT "MORSIM_SERVER=$<TARGET_FILE:morsim-server>;MORSIM_LIBRARY=$<TARGET_FILE:morsim>;MORSIM_BUILD_DIR=${PROJECT_BINARY_DIR}")
  endforeach()
endif()

# numfmt filter for test_numfmt_repr.py: a line filter that runs the number
# formatter and the JSON writer on requests from Python (see the source).
add_executable(numfmt_filter ${CMAKE_CURRENT_SOURCE_DIR}/tools/numfmt_filter.c)
target_compile_options(numfmt_filter PRIVATE ${MORSIM_WARNINGS})
target_compile_definitions(numfmt_filter PRIVATE _GNU_SOURCE)
target_link_libraries(numfmt_filter PRIVATE morsim_static)
# cmake --install into a temporary prefix, then the downstream example built
# against it with find_package(morsim) and with pkg-config.
add_test(NAME packaging.install_prefix
         COMMAND ${PROJECT_SOURCE_DIR}/tests/packaging/test_install_prefix.sh ${PROJECT_BINARY_DIR})
set_tests_properties(packaging.install_prefix PROPERTIES TIMEOUT 600 LABELS packaging)

add_subdirectory(fuzz)
