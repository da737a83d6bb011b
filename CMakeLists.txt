cmake_minimum_required(VERSION 3.20)
project(granwave LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The plugin builds on the headers shipped inside the pinned lammps wheel and
# on mpich's mpi.h; it links against neither (LAMMPS resolves the symbols
# when it loads the plugin). See docs/building.md.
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

# the LAMMPS plugin: pair gran/ep and its history fix
add_library(granwaveplugin MODULE
  pair_style/granwave_plugin.cpp
  pair_style/pair_gran_ep.cpp
  pair_style/fix_gran_ep_history.cpp
  pair_style/fix_halfsine.cpp)
set_target_properties(granwaveplugin PROPERTIES PREFIX "" SUFFIX ".so")
target_link_libraries(granwaveplugin PRIVATE lammps_headers)
target_compile_definitions(granwaveplugin PRIVATE
  GRANWAVE_LAMMPS_VERSION="${LAMMPS_VERSION_STRING}")
target_compile_options(granwaveplugin PRIVATE -Wall -Wextra)

# the same contact law, callable from Python through ctypes
add_library(granwave_law SHARED pair_style/law_capi.cpp)
target_include_directories(granwave_law PRIVATE pair_style)
set_target_properties(granwave_law PROPERTIES PREFIX "lib")
target_compile_options(granwave_law PRIVATE -Wall -Wextra)

if(SKBUILD)
  install(TARGETS granwaveplugin granwave_law LIBRARY DESTINATION granwave/lib)
  # the LAMMPS inputs travel with the package so that the driver runs the very same scripts
  install(FILES inputs/chain.in inputs/two_bead.in DESTINATION granwave/inputs)
endif()
