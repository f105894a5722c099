# All third-party dependencies, from Debian packages (scripts/setup.sh installs them).

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(MPI REQUIRED COMPONENTS C)

# deal.II is built against the OpenMPI flavour of HDF5; the DEM core uses the same
# library so that one executable never loads two HDF5s.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
add_library(demfem_hdf5 INTERFACE)
target_link_libraries(demfem_hdf5 INTERFACE PkgConfig::HDF5 MPI::MPI_C)

# The calibration's derivative-free search (docs/adr/0011-nlopt.md).
find_package(NLopt 2.7 REQUIRED)

find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)

if(DEMFEM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# deal.II as one interface target (the deal_ii_setup_target macro would set
# flags for the whole target and uses the plain link signature).
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})
endif()
add_library(demfem_dealii INTERFACE)
target_include_directories(demfem_dealii SYSTEM INTERFACE ${DEAL_II_INCLUDE_DIRS})
target_link_libraries(demfem_dealii INTERFACE ${DEAL_II_TARGET_RELEASE})
