# A downstream C project that finds an installed morsim through its CMake
# package. Point CMake at a non-system install with
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/prefix
cmake_minimum_required(VERSION 3.16)
project(morsim_downstream VERSION 0.1.0 LANGUAGES C)

find_package(morsim 0.1 REQUIRED)

add_executable(downstream main.c)
set_target_properties(downstream PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(downstream PRIVATE -Wall -Wextra -Werror)
target_link_libraries(downstream PRIVATE morsim::morsim m)

enable_testing()
add_test(NAME downstream COMMAND downstream)
