# liggghts-sinter superbuild: LIGGGHTS-PUBLIC 3.8.0 + our plugin (src_plugin/) -> one MPI `liggghts` binary.
#   cmake -S . -B build [-DLIGGGHTS_SOURCE=<tarball|folder>] && cmake --build build -j2
# The LIGGGHTS tree is unpacked and mended inside the build folder (cmake/LiggghtsSource.cmake);
# our headers are linked into it so LIGGGHTS' own style generator (Make.sh) registers them.
cmake_minimum_required(VERSION 3.18)
project(liggghts_sinter C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Same optimisation as LIGGGHTS' own CMakeLists (C++11: LIGGGHTS does not build as C++17 cleanly);
# another set for a build beside it: -DSINTER_OPT_FLAGS="-O3 -march=native" (docs/performance.md).
set(SINTER_OPT_FLAGS "-O2 -funroll-loops -fstrict-aliasing" CACHE STRING "optimisation flags of the Release build")
set(CMAKE_CXX_FLAGS_RELEASE "${SINTER_OPT_FLAGS}" CACHE STRING "" FORCE)
set(CMAKE_CXX_STANDARD 11)
set(CMAKE_CXX_EXTENSIONS OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  message(STATUS "Using ccache: ${CCACHE_PROGRAM}")
endif()

find_package(MPI COMPONENTS CXX)
if(NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "ERROR: no MPI C++ compiler found (mpicxx). Install Open MPI: apt-get install libopenmpi-dev openmpi-bin")
endif()

include(cmake/LiggghtsSource.cmake)
include(cmake/ContactLayout.cmake)

# contact states and history slots: generated from the one table the Python package reads too
set(SINTER_LAYOUT_JSON "${CMAKE_SOURCE_DIR}/postproc/src/liggghts_sinter/data/contact_layout.json")
sinter_contact_layout("${SINTER_LAYOUT_JSON}" "${CMAKE_BINARY_DIR}/generated/sinter_contact_layout.h")

# --- our plugin: headers are linked into LIGGGHTS' src/ so Make.sh finds them --------------------
file(GLOB PLUGIN_HEADERS CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src_plugin/*.h")
file(GLOB PLUGIN_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src_plugin/*.cpp")
file(GLOB _old_links "${LIGGGHTS_SRC_DIR}/*.h")
foreach(l ${_old_links})          # drop links to plugin headers that no longer exist
  if(IS_SYMLINK "${l}")
    file(REMOVE "${l}")
  endif()
endforeach()
foreach(h ${PLUGIN_HEADERS})
  get_filename_component(_n "${h}" NAME)
  if(EXISTS "${LIGGGHTS_SRC_DIR}/${_n}" AND NOT IS_SYMLINK "${LIGGGHTS_SRC_DIR}/${_n}")
    message(FATAL_ERROR "ERROR: src_plugin/${_n} has the name of a LIGGGHTS file; rename it")
  endif()
  file(CREATE_LINK "${h}" "${LIGGGHTS_SRC_DIR}/${_n}" SYMBOLIC)
endforeach()
# Our curated list of optimised contact-model instantiations (others still work, unoptimised).
configure_file("${CMAKE_SOURCE_DIR}/cmake/style_contact_model.whitelist"
               "${LIGGGHTS_SRC_DIR}/style_contact_model.whitelist" COPYONLY)

set(_styles_stamp "${CMAKE_BINARY_DIR}/styles.stamp")
add_custom_command(OUTPUT "${_styles_stamp}"
  COMMAND sh Make.sh style > /dev/null
  COMMAND sh Make.sh models > /dev/null
  COMMAND ${CMAKE_COMMAND} -E touch "${_styles_stamp}"
  DEPENDS ${PLUGIN_HEADERS} "${LIGGGHTS_SRC_DIR}/style_contact_model.whitelist"
  WORKING_DIRECTORY "${LIGGGHTS_SRC_DIR}"
  COMMENT "Registering styles and contact models (LIGGGHTS Make.sh style/models)")
add_custom_target(liggghts_styles DEPENDS "${_styles_stamp}")
if(NOT EXISTS "${LIGGGHTS_SRC_DIR}/style_fix.h")   # first configure: generate now so globbing sees them
  execute_process(COMMAND sh Make.sh style WORKING_DIRECTORY "${LIGGGHTS_SRC_DIR}" OUTPUT_QUIET)
  execute_process(COMMAND sh Make.sh models WORKING_DIRECTORY "${LIGGGHTS_SRC_DIR}" OUTPUT_QUIET)
endif()

# --- the executable ---------------------------------------------------------------------------
file(GLOB LIGGGHTS_SOURCES "${LIGGGHTS_SRC_DIR}/*.cpp")
find_package(VTK QUIET NO_MODULE)
if(VTK_FOUND AND VTK_USE_FILE)        # VTK 5-8 only (VTK 9 dropped VTK_USE_FILE, LIGGGHTS needs it)
  include(${VTK_USE_FILE})
  set(_vtk_defs LAMMPS_VTK)
  message(STATUS "VTK ${VTK_VERSION} found: VTK dump styles enabled")
else()
  message(STATUS "VTK not used: dump */vtk styles are compiled out (use dump custom + postproc instead)")
endif()

# plugin sources first: their compile errors show within seconds of a fresh build
add_executable(liggghts ${PLUGIN_SOURCES} ${LIGGGHTS_SOURCES})
add_dependencies(liggghts liggghts_styles)
set_target_properties(liggghts PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
target_include_directories(liggghts PRIVATE "${LIGGGHTS_SRC_DIR}" "${CMAKE_SOURCE_DIR}/src_plugin"
                           "${CMAKE_BINARY_DIR}/generated")
target_link_libraries(liggghts PRIVATE MPI::MPI_CXX)
target_compile_definitions(liggghts PRIVATE ${_vtk_defs})
if(_vtk_defs)
  target_link_libraries(liggghts PRIVATE ${VTK_LIBRARIES})
endif()
find_package(JPEG QUIET)
if(JPEG_FOUND)
  target_compile_definitions(liggghts PRIVATE LAMMPS_JPEG)
  target_link_libraries(liggghts PRIVATE JPEG::JPEG)
endif()
# LIGGGHTS' own sources are not ours to warn about; ours get strict warnings.
set_source_files_properties(${LIGGGHTS_SOURCES} PROPERTIES COMPILE_OPTIONS "-w")
set_source_files_properties(${PLUGIN_SOURCES} PROPERTIES COMPILE_OPTIONS "-Wall;-Wextra;-Wno-unused-parameter")

# --- the reduced model's kernel for Python (liggghts_sinter.loop.reduced, ctypes): the plugin's
# own contact-law headers behind a C ABI, no LIGGGHTS, no MPI -> build/lib/libsinter_kernel.so
# and the force-biased packer of the dense specimen (liggghts_sinter.specimen.force_biased)
add_library(sinter_kernel SHARED "${CMAKE_SOURCE_DIR}/src_plugin/c_api/sinter_kernel.cpp"
            "${CMAKE_SOURCE_DIR}/src_plugin/c_api/force_biased_packing.cpp")
set_target_properties(sinter_kernel PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
target_include_directories(sinter_kernel PRIVATE "${CMAKE_SOURCE_DIR}/src_plugin" "${CMAKE_BINARY_DIR}/generated")
target_compile_options(sinter_kernel PRIVATE -Wall -Wextra)
