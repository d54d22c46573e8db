# Fuzz targets (tests/fuzz/README in tests/README.md):
#
#   fuzz_request  the service tokenizer in arbitrary chunks + dispatch
#   fuzz_params   the parameter decoder and binder, real signatures
#   fuzz_stream   stream line framing + the actuator merge and tick
#   fuzz_scene    the scene loader, start and a few ticks
#   fuzz_fleet    a fleet's command stream (framing, members' records) and
#                 its aggregate sensor line
#   fuzz_cluster  what another node of a cluster sends (robot records,
#                 messages, stream lines) into lib/cluster/'s receive side
#
# replay_<target> (always built) runs a corpus through the target without
# libFuzzer; ctest runs each seed corpus that way (fuzz.replay.<target>).
# With MORSIM_FUZZ=ON (clang only) fuzz_<target> are libFuzzer binaries and
# the library is compiled with coverage instrumentation; combine with
# MORSIM_SANITIZE=ON for ASan+UBSan (tests/fuzz/run_fuzzers.sh does both).

set(MORSIM_FUZZ_TARGETS request params stream scene fleet cluster)
set(MORSIM_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

if(MORSIM_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MORSIM_FUZZ=ON needs clang (libFuzzer): configure with -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage feedback for libFuzzer in the library itself, not only in the
  # harness.
  foreach(layer IN LISTS MORSIM_LAYERS)
    target_compile_options(morsim_${layer} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

foreach(t IN LISTS MORSIM_FUZZ_TARGETS)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.c)

  add_executable(replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/replay.c ${src})
  target_compile_options(replay_${t} PRIVATE ${MORSIM_WARNINGS})
  target_compile_definitions(replay_${t} PRIVATE _GNU_SOURCE)
  target_link_libraries(replay_${t} PRIVATE morsim_static PkgConfig::CJSON)
  if(MORSIM_FUZZ)
    # The instrumented library needs the coverage hooks' default bodies.
    target_compile_options(replay_${t} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_options(replay_${t} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
  add_test(NAME fuzz.replay.${t} COMMAND replay_${t} ${MORSIM_FUZZ_CORPUS}/${t})
  set_tests_properties(fuzz.replay.${t} PROPERTIES TIMEOUT 300 ENVIRONMENT "CK_FORK=no")
  # fuzz_cluster reaches into lib/cluster/ (its internal.h and idlc's types).
  set(extra_inc "")
  set(extra_lib "")
  if(t STREQUAL "cluster")
    set(extra_inc ${PROJECT_BINARY_DIR}/lib/cluster_idl)
    set(extra_lib CycloneDDS::ddsc)
    target_include_directories(replay_${t} PRIVATE ${extra_inc})
    target_link_libraries(replay_${t} PRIVATE ${extra_lib})
  endif()

  if(MORSIM_FUZZ)
    add_executable(fuzz_${t} ${src})
    target_compile_options(fuzz_${t} PRIVATE ${MORSIM_WARNINGS} -fsanitize=fuzzer)
    target_compile_definitions(fuzz_${t} PRIVATE _GNU_SOURCE)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${t} PRIVATE morsim_static PkgConfig::CJSON ${extra_lib})
    if(extra_inc)
      target_include_directories(fuzz_${t} PRIVATE ${extra_inc})
    endif()
  endif()
endforeach()
