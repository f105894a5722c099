# The finite-element far field (deal.II, PETSc, p4est): DESIGN.md section 4.
file(GLOB FEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(demfem_fem STATIC ${FEM_SOURCES})
target_link_libraries(demfem_fem PUBLIC demfem_flags demfem_dealii)
