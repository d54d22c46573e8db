# Benchmarks: programs that print figures; never timed assertions in tests.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${MORSIM_WARNINGS})
  # Benchmarks may time internal functions, so they link the static archive.
  target_link_libraries(${name} PRIVATE morsim_static PkgConfig::CJSON)
endforeach()

# bench/scale (issue 13): morsim at 100 to 100,000 robots; bench/scale/run.sh
# adds MuJoCo and PyBullet on the same boxes.
add_executable(scale ${CMAKE_CURRENT_SOURCE_DIR}/scale/scale.c)
target_compile_options(scale PRIVATE ${MORSIM_WARNINGS})
target_link_libraries(scale PRIVATE morsim_static PkgConfig::CJSON)
