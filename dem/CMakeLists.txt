# The DEM core: Eigen, OpenMP and HDF5 only, no deal.II (fast to compile, usable alone).
file(GLOB_RECURSE DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM DEM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/contact/force_model_variants.cc)
add_library(demfem_dem STATIC ${DEM_SOURCES})
target_link_libraries(demfem_dem PUBLIC demfem_flags Eigen3::Eigen OpenMP::OpenMP_CXX demfem_hdf5)

# The contact-force kernels once per instruction set (baseline x86-64, AVX2,
# AVX-512), chosen at run time for the processor (docs/adr/0012-kernel-dispatch.md).
# Their file is compiled for the baseline processor even in a DEMFEM_NATIVE
# build: every function it makes outside the kernels then runs anywhere, and the
# kernels can be compared with each other on one machine. A DEMFEM_NATIVE build
# has a fourth copy, compiled with -march=native in force_model.cc.
add_library(demfem_kernel_variants OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/contact/force_model_variants.cc)
target_include_directories(demfem_kernel_variants PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(demfem_kernel_variants PRIVATE Eigen3::Eigen OpenMP::OpenMP_CXX demfem_hdf5)
#
# -fno-trapping-math: the compiler may compute both sides of a choice in the
# pair loop (a * b ? ... : ...) for every lane, as if no operation raised a
# floating-point exception (nothing in demfem reads the exception flags). Without it
# GCC turns the loop into vector instructions only where it can mask the lanes
# (AVX-512), and the baseline and AVX2 kernels stay scalar. It changes no result:
# each operation is still rounded as written.
target_compile_definitions(demfem_kernel_variants PRIVATE EIGEN_MAX_ALIGN_BYTES=16) # (as demfem_flags)
target_compile_options(demfem_kernel_variants PRIVATE -Wall -Wextra -Wno-unknown-pragmas
  $<$<CONFIG:Release>:-O3> -fno-math-errno -ffp-contract=off -fno-trapping-math)
target_sources(demfem_dem PRIVATE $<TARGET_OBJECTS:demfem_kernel_variants>)
if(DEMFEM_NATIVE)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/contact/force_model.cc
    PROPERTIES COMPILE_DEFINITIONS DEMFEM_NATIVE_KERNELS=1 COMPILE_OPTIONS -fno-trapping-math)
endif()

# No errno from the math functions (nothing in dem/ reads it; results are the
# same): std::sqrt is then the one instruction, without a call on an error path
# in the middle of the contact loops. (Still no -ffast-math: results must be
# reproducible and NaN checks must work.)
target_compile_options(demfem_dem PRIVATE -fno-math-errno)

# Every floating-point operation rounded as written (no fused multiply-adds
# formed by the compiler): the results then do not depend on how the kernels
# are inlined or on whether the CPU has FMA, so the same deck gives the same
# numbers with -march=native and without, and laws that are equal by
# construction (linear and rrlinear without rolling friction) give equal bits.
target_compile_options(demfem_dem PRIVATE -ffp-contract=off)
