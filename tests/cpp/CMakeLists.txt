# Unit tests of the plugin's headers that have no LIGGGHTS types (the law, the contact's life, the
# pair constants, the piecewise program, the density measure, the census geometry, the force-biased
# packer). Built without LIGGGHTS, as LAMMPS tests its granular kernels apart from its pair
# styles; run by tests/test_cpp_units.py (so by ./run-tests.sh):
#   cmake -S tests/cpp -B build/unit && cmake --build build/unit && ctest --test-dir build/unit
cmake_minimum_required(VERSION 3.18)
project(liggghts_sinter_unit_tests CXX)
set(CMAKE_CXX_STANDARD 11)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

get_filename_component(REPO "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
include("${REPO}/cmake/ContactLayout.cmake")
sinter_contact_layout("${REPO}/postproc/src/liggghts_sinter/data/contact_layout.json"
                      "${CMAKE_BINARY_DIR}/generated/sinter_contact_layout.h")

enable_testing()
file(GLOB UNIT_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
foreach(src ${UNIT_TESTS})
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_include_directories(${name} PRIVATE "${REPO}/src_plugin" "${CMAKE_BINARY_DIR}/generated"
                             "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  add_test(NAME ${name} COMMAND ${name})
endforeach()
