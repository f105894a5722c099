# The deck layer (deal.II ParameterHandler), the studies and the one executable.
file(GLOB_RECURSE STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM STUDY_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
add_library(demfem_studies STATIC ${STUDY_SOURCES})
target_link_libraries(demfem_studies PUBLIC demfem_dem demfem_fem demfem_coupling demfem_dealii NLopt::nlopt)
# Plot scripts are found in the source tree.
target_compile_definitions(demfem_studies PRIVATE DEMFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")


add_executable(demfem main.cc)
target_link_libraries(demfem PRIVATE demfem_studies)

set_target_properties(demfem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
