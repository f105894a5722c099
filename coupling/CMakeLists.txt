# The overlap coupler (COUPLING.md): depends on dem/ and fem/, neither depends on it.
file(GLOB COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(demfem_coupling STATIC ${COUPLING_SOURCES})
target_link_libraries(demfem_coupling PUBLIC demfem_dem demfem_fem)
