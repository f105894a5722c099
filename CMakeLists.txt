cmake_minimum_required(VERSION 3.20)
project(demfem VERSION 0.1.0 LANGUAGES C CXX)

# Release unless told otherwise: the DEM kernels are useless at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DEMFEM_NATIVE "Optimise for the processor of the build machine (-march=native)" ON)
option(DEMFEM_BUILD_TESTS "Build the test suite" ON)
option(DEMFEM_BUILD_BENCH "Build the benchmarks in bench/" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(DemfemDependencies)

# Flags for our own code. No -ffast-math: results must be reproducible, and NaN
# checks must work.
add_library(demfem_flags INTERFACE)
target_compile_options(demfem_flags INTERFACE -Wall -Wextra -Wno-unknown-pragmas
  $<$<CONFIG:Release>:-O3>)
if(DEMFEM_NATIVE)
  target_compile_options(demfem_flags INTERFACE -march=native)
endif()
target_include_directories(demfem_flags INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# Eigen's fixed-size types aligned alike in every file, whatever instructions the
# file is compiled for (by default Eigen aligns a 32-byte Matrix2d to 16 bytes
# for SSE2 and to 32 for AVX; the bound makes it 16 for all): the contact-force
# kernels compiled for the baseline processor share the model's arrays and
# structs with the rest of a DEMFEM_NATIVE build (docs/adr/0012-kernel-dispatch.md).
target_compile_definitions(demfem_flags INTERFACE EIGEN_MAX_ALIGN_BYTES=16)

add_subdirectory(dem)
add_subdirectory(fem)
add_subdirectory(coupling)
add_subdirectory(studies)

if(DEMFEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEMFEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
