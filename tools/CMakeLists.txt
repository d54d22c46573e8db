add_executable(morsim-server morsim-server.c)
target_compile_options(morsim-server PRIVATE ${MORSIM_WARNINGS})
target_compile_definitions(morsim-server PRIVATE _GNU_SOURCE)
target_link_libraries(morsim-server PRIVATE morsim)
