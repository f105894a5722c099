# One GoogleTest executable per module; CMake finds the test files by folder.
# Tiers are ctest labels: unit (seconds), regression (short decks), validation
# (long runs, not in CI), mpi.

function(demfem_test_executable name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cc)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  # Passive waiting: with ctest -j on a small machine, spinning OpenMP threads of
  # parallel test processes starve each other.
  gtest_discover_tests(${name} PROPERTIES LABELS unit ENVIRONMENT OMP_WAIT_POLICY=PASSIVE
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

demfem_test_executable(dem_tests dem demfem_dem)
if(TARGET dem_tests)
  # Test data (tests/dem/data) is read from the source tree.
  target_compile_definitions(dem_tests PRIVATE DEMFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
demfem_test_executable(studies_tests studies demfem_studies)
if(TARGET studies_tests)
  target_compile_definitions(studies_tests PRIVATE DEMFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
