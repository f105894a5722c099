// A Gmsh mesh: physical tags become boundary ids and zones (material ids),
// and a bad file names itself.
#include <fem/far_field.h>
#include <fem/meshes.h>

#include <gtest/gtest.h>

#include <set>

TEST(Gmsh, PhysicalTagsBecomeBoundariesAndZones)
{
  using namespace dealii;
  fem::FarField<2> field(MPI_COMM_WORLD, 1);
  fem::read_gmsh(field.triangulation(), std::string(DEMFEM_SOURCE_DIR) + "/tests/fem/data/strip.msh");
  std::set<types::material_id> zones;
  std::set<types::boundary_id> boundaries;
  for (const auto &cell : field.triangulation().active_cell_iterators())
    {
      zones.insert(cell->material_id());
      for (const unsigned int f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          boundaries.insert(cell->face(f)->boundary_id());
    }
  EXPECT_EQ(zones, (std::set<types::material_id>{7, 8}));
  EXPECT_EQ(boundaries, (std::set<types::boundary_id>{0, 1, 2, 3}));
  // Two zones in series under a load on top: the strains follow the moduli.
  field.set_zone(7, fem::Zone{"soft", 1e7, 0.0, 2000});
  field.set_zone(8, fem::Zone{"stiff", 4e7, 0.0, 2000});
  field.fix(0, {0}); // the untagged left side has id 0
  field.fix(2, {1}); // the bottom
  field.set_traction(3, [](const Point<2> &, const Tensor<1, 2> &) { return Tensor<1, 2>({0, -1e5}); });
  field.setup();
  field.solve_static(1e-12);
  const double top = field.displacement_at(Point<2>(1, 2))[1];
  const double mid = field.displacement_at(Point<2>(1, 1))[1];
  EXPECT_LT(std::abs(mid), std::abs(top));
  EXPECT_NEAR(top - mid, mid * 0.25, 1e-9 * std::abs(mid)); // the stiff half strains a quarter as much
  EXPECT_NEAR(mid, -1e5 / 1e7, 1e-12);
}

TEST(Gmsh, MissingFileIsNamed)
{
  fem::FarField<2> field(MPI_COMM_WORLD, 1);
  try
    {
      fem::read_gmsh(field.triangulation(), "/nonexistent/mesh.msh");
      FAIL() << "no error";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("/nonexistent/mesh.msh"), std::string::npos);
    }
}
