cmake_minimum_required(VERSION 3.20)
project(granwave LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The plugin builds on the headers shipped inside the pinned lammps wheel and
# on mpich's mpi.h; it links against neither (LAMMPS resolves the symbols
# when it loads the plugin). See "Building" in docs/pair_gran_ep.md.
find_package(Python COMPONENTS Interpreter REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/cmake/locate_lammps.py"
  OUTPUT_VARIABLE _located OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE _status)
if(NOT _status EQUAL 0)
  message(FATAL_ERROR "granwave: could not locate the lammps wheel: ${_located}")
endif()
string(REPLACE "\n" ";" _located "${_located}")
list(GET _located 0 LAMMPS_INCLUDE_DIR)
list(GET _located 1 MPI_INCLUDE_DIR)
list(GET _located 2 LAMMPS_VERSION_STRING)
message(STATUS "granwave: LAMMPS ${LAMMPS_VERSION_STRING} headers in ${LAMMPS_INCLUDE_DIR}")

add_library(lammps_headers INTERFACE)
target_include_directories(lammps_headers SYSTEM INTERFACE ${LAMMPS_INCLUDE_DIR} ${MPI_INCLUDE_DIR})
target_compile_definitions(lammps_headers INTERFACE LAMMPS_SMALLBIG)

# every source of the two libraries, listed (not globbed): the build id hashes them all
set(GRANWAVE_PLUGIN_SOURCES
  pair_style/granwave_plugin.cpp
  pair_style/pair_gran_ep.cpp
  pair_style/fix_gran_ep_history.cpp
  pair_style/fix_halfsine.cpp
  pair_style/fix_dt_gran_ep.cpp
  pair_style/fix_wall_gran_ep.cpp
  pair_style/fix_samples_gran_ep.cpp)
set(GRANWAVE_LAW_SOURCES
  pair_style/law_capi.cpp
  pair_style/dump_rounding.cpp
  pair_style/dump_parsing.cpp
  pair_style/deposition.cpp
  pair_style/jamming.cpp)
set(GRANWAVE_HEADERS
  pair_style/branch_power.h
  pair_style/contact_law.h
  pair_style/contact_record.h
  pair_style/pair_gran_ep.h
  pair_style/fix_gran_ep_history.h
  pair_style/fix_halfsine.h
  pair_style/halfsine_pulse.h
  pair_style/granwave_warnings.h
  pair_style/fix_dt_gran_ep.h
  pair_style/fix_wall_gran_ep.h
  pair_style/fix_samples_gran_ep.h
  pair_style/simulation_time.h)

# build id: SHA-256 of (path and SHA-256 of each source, in the order above) and the LAMMPS
# version, so that identical sources built on the same wheel give identical ids (gw_build_id()
# in the C API). Editing a source re-runs this configure step (CMAKE_CONFIGURE_DEPENDS).
set(_digests "lammps ${LAMMPS_VERSION_STRING}\n")
foreach(_src IN LISTS GRANWAVE_PLUGIN_SOURCES GRANWAVE_LAW_SOURCES GRANWAVE_HEADERS)
  file(SHA256 "${CMAKE_CURRENT_SOURCE_DIR}/${_src}" _sha)
  string(APPEND _digests "${_src} ${_sha}\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_src}")
endforeach()
string(SHA256 GRANWAVE_BUILD_ID "${_digests}")
message(STATUS "granwave: build id ${GRANWAVE_BUILD_ID}")

# the LAMMPS plugin: pair gran/ep, its history fix, fix halfsine, fix dt/gran_ep and fix
# wall/gran_ep
add_library(granwaveplugin MODULE ${GRANWAVE_PLUGIN_SOURCES})
set_target_properties(granwaveplugin PROPERTIES PREFIX "" SUFFIX ".so")
target_link_libraries(granwaveplugin PRIVATE lammps_headers)
target_compile_definitions(granwaveplugin PRIVATE
  GRANWAVE_LAMMPS_VERSION="${LAMMPS_VERSION_STRING}")
target_compile_options(granwaveplugin PRIVATE -Wall -Wextra)

# the same contact law, callable from Python through ctypes
add_library(granwave_law SHARED ${GRANWAVE_LAW_SOURCES})
target_include_directories(granwave_law PRIVATE pair_style)
target_compile_definitions(granwave_law PRIVATE GRANWAVE_BUILD_ID="${GRANWAVE_BUILD_ID}")
set_target_properties(granwave_law PROPERTIES PREFIX "lib")
target_compile_options(granwave_law PRIVATE -Wall -Wextra)

if(SKBUILD)
  install(TARGETS granwaveplugin granwave_law LIBRARY DESTINATION granwave/lib)
  # the LAMMPS inputs travel with the package so that the package runs the very same scripts
  install(FILES inputs/chain.in inputs/two_bead.in inputs/packing.in inputs/packing_prepare.in
          inputs/packing_deposited.in DESTINATION granwave/inputs)
endif()
