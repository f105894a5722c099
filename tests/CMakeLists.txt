# One GoogleTest executable per module; CMake finds the test files by folder.
# Tiers are ctest labels: unit (seconds), regression (short decks), validation
# (long runs, not in CI), mpi.

function(demfem_test_executable name folder label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cc)
  if(NOT sources)
    return()
  endif()
  # Each test process writes under a temporary folder of its own.
  add_executable(${name} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/common/unique_temporary_directory.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  # Passive waiting: with ctest -j on a small machine, spinning OpenMP threads of
  # parallel test processes starve each other.
  set(timeout 1500)
  if(label STREQUAL "validation")
    set(timeout 7200)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT OMP_WAIT_POLICY=PASSIVE TIMEOUT ${timeout}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

demfem_test_executable(dem_tests dem unit demfem_dem)
if(TARGET dem_tests)
  # Test data (tests/dem/data) is read from the source tree.
  target_compile_definitions(dem_tests PRIVATE DEMFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
demfem_test_executable(studies_tests studies unit demfem_studies)
if(TARGET studies_tests)
  # The restart test runs the executable as a process of its own.
  target_compile_definitions(studies_tests PRIVATE DEMFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             DEMFEM_EXECUTABLE="$<TARGET_FILE:demfem>")
  add_dependencies(studies_tests demfem)
endif()
# Full-size studies (minutes to an hour each): ctest -L validation.
demfem_test_executable(validation_tests validation validation demfem_studies)
if(TARGET validation_tests)
  target_compile_definitions(validation_tests PRIVATE DEMFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# The far field (fem/): tests run inside MPI (their own main).
file(GLOB fem_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fem/*.cc)
if(fem_test_sources)
  add_executable(fem_tests ${fem_test_sources})
  target_link_libraries(fem_tests PRIVATE demfem_fem GTest::gtest)
  target_compile_definitions(fem_tests PRIVATE DEMFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(fem_tests PROPERTIES LABELS unit TIMEOUT 1500
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endif()

# The overlap coupler (coupling/): inside MPI too, with the far field's main.
file(GLOB coupling_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/coupling/*.cc)
if(coupling_test_sources)
  add_executable(coupling_tests ${coupling_test_sources} ${CMAKE_CURRENT_SOURCE_DIR}/fem/fem_main.cc)
  target_link_libraries(coupling_tests PRIVATE demfem_coupling GTest::gtest)
  gtest_discover_tests(coupling_tests PROPERTIES LABELS unit TIMEOUT 1500
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endif()

# The same far-field problems on two MPI ranks and on one (label mpi).
file(GLOB fem_mpi_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fem_mpi/*.cc)
if(fem_mpi_sources)
  find_package(MPI REQUIRED COMPONENTS C)
  add_executable(fem_mpi_tests ${fem_mpi_sources} ${CMAKE_CURRENT_SOURCE_DIR}/fem/fem_main.cc)
  target_link_libraries(fem_mpi_tests PRIVATE demfem_coupling GTest::gtest)
  add_test(NAME fem_two_ranks
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe $<TARGET_FILE:fem_mpi_tests>)
  # Open MPI refuses root unless told; CI containers run as root.
  set_tests_properties(fem_two_ranks PROPERTIES LABELS mpi TIMEOUT 600
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
endif()

# The calibration as one MPI job of two ranks against one process (label mpi).
add_test(NAME calibration_two_ranks
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/studies/calibration_two_ranks.sh $<TARGET_FILE:demfem> ${MPIEXEC_EXECUTABLE}
          ${CMAKE_CURRENT_SOURCE_DIR}/studies/decks/calibration)
set_tests_properties(calibration_two_ranks PROPERTIES LABELS mpi TIMEOUT 600
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")

# The tree is formatted with .clang-format (scripts/format.sh applies it).
find_program(DEMFEM_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(DEMFEM_CLANG_FORMAT)
  add_test(NAME format COMMAND ${CMAKE_SOURCE_DIR}/scripts/check_format.sh ${DEMFEM_CLANG_FORMAT})
  set_tests_properties(format PROPERTIES LABELS unit TIMEOUT 300)
endif()
