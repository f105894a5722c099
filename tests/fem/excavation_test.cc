// Excavation by removing cells: a square opening dug out of a pre-stressed
// plate gives the displacements of the plate meshed with the opening left
// out (its faces free of traction), and released by halves it moves half as
// far (elastic); geostatic stress under gravity.
#include <fem/far_field.h>
#include <fem/meshes.h>

#include <deal.II/grid/grid_generator.h>

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace
{
  using namespace dealii;
  const fem::Zone rock{"rock", 1.0e9, 0.25, 2600};

  fem::Stress in_situ()
  {
    fem::Stress s;
    s[0][0] = -0.5e6;
    s[1][1] = -1.0e6;
    s[2][2] = -0.5e6;
    return s;
  }

  void load(fem::FarField<2> &field)
  {
    field.set_zone(0, rock);
    field.fix(0, {0});
    field.fix(2, {1});
    const fem::Stress s = in_situ();
    field.set_traction(1, [s](const Point<2> &, const Tensor<1, 2> &n) {
      return Tensor<1, 2>({s[0][0] * n[0], 0.0});
    });
    field.set_traction(3, [s](const Point<2> &, const Tensor<1, 2> &n) {
      return Tensor<1, 2>({0.0, s[1][1] * n[1]});
    });
  }

  bool in_opening(const Point<2> &c) { return c[0] < 2 && c[1] < 2; }

  const std::vector<Point<2>> probes = {Point<2>(2, 0), Point<2>(0, 2), Point<2>(2, 2), Point<2>(4, 1),
                                        Point<2>(1, 5)};
} // namespace

TEST(Excavation, RemovedCellsActAsAnOpening)
{
  // Dug out of the full plate.
  fem::FarField<2> dug(MPI_COMM_WORLD, 2);
  fem::box<2>(dug.triangulation(), Point<2>(20, 20), {20, 20});
  load(dug);
  dug.setup();
  dug.set_initial_stress([](const Point<2> &) { return in_situ(); });
  dug.excavate(in_opening);
  EXPECT_EQ(dug.n_excavated_cells(), 4u);
  dug.set_release(0.5);
  ASSERT_TRUE(dug.solve_static(1e-12).converged);
  std::vector<Tensor<1, 2>> half;
  for (const auto &p : probes)
    half.push_back(dug.displacement_at(p));
  dug.set_release(1);
  ASSERT_TRUE(dug.solve_static(1e-12).converged);

  // Meshed without the opening: its faces are free.
  fem::FarField<2> cut(MPI_COMM_WORLD, 2);
  Triangulation<2> full, holed;
  GridGenerator::subdivided_hyper_rectangle(full, {20, 20}, Point<2>(), Point<2>(20, 20), true);
  std::set<Triangulation<2>::active_cell_iterator> remove;
  for (const auto &c : full.active_cell_iterators())
    {
      c->set_material_id(0);
      if (in_opening(c->center()))
        remove.insert(c);
    }
  GridGenerator::create_triangulation_with_removed_cells(full, remove, holed);
  for (const auto &c : holed.active_cell_iterators())
    for (const unsigned int f : c->face_indices())
      if (c->face(f)->at_boundary())
        {
          const Point<2>     m  = c->face(f)->center();
          types::boundary_id id = m[0] < 1e-9        ? 0
                                  : m[0] > 20 - 1e-9 ? 1
                                  : m[1] < 1e-9      ? 2
                                  : m[1] > 20 - 1e-9 ? 3
                                                     : 9;
          c->face(f)->set_boundary_id(id);
        }
  fem::distribute_coarse_mesh(holed, cut.triangulation());
  load(cut);
  cut.setup();
  cut.set_initial_stress([](const Point<2> &) { return in_situ(); });
  ASSERT_TRUE(cut.solve_static(1e-12).converged);

  for (std::size_t k = 0; k < probes.size(); ++k)
    {
      const Tensor<1, 2> a = dug.displacement_at(probes[k]), b = cut.displacement_at(probes[k]);
      EXPECT_LT((a - b).norm(), 1e-4 * b.norm()) << "at " << probes[k];
      EXPECT_LT((half[k] - 0.5 * b).norm(), 1e-4 * b.norm()) << "half released, at " << probes[k];
    }
  // The opening's corner moves in.
  EXPECT_LT(cut.displacement_at(Point<2>(0, 2))[1], 0);
}

TEST(Geostatic, GravityGivesTheWeightAndK0)
{
  // Level ground between lateral rollers on a fixed base: sigma_v = rho g depth,
  // sigma_h = nu / (1 - nu) sigma_v.
  fem::FarField<2> ground(MPI_COMM_WORLD, 2);
  fem::box<2>(ground.triangulation(), Point<2>(4, 10), {2, 5});
  const fem::Zone soil{"soil", 5e7, 0.3, 2000};
  ground.set_zone(0, soil);
  ground.fix(0, {0});
  ground.fix(1, {0});
  ground.fix(2, {0, 1});
  ground.set_gravity(Tensor<1, 2>({0, -9.81}));
  ground.setup();
  ASSERT_TRUE(ground.solve_static(1e-12).converged);
  double error = 0;
  ground.for_each_quadrature_point([&](const Point<2> &x, const fem::Stress &s, double) {
    const double v = -2000 * 9.81 * (10 - x[1]);
    error = std::max({error, std::abs(s[1][1] - v), std::abs(s[0][0] - 0.3 / 0.7 * v), std::abs(s[0][1])});
  });
  EXPECT_LT(error, 1e-6 * 2000 * 9.81 * 10);

  // A prescribed in-situ stress with any K0 that balances the weight moves nothing.
  fem::FarField<2> k0(MPI_COMM_WORLD, 2);
  fem::box<2>(k0.triangulation(), Point<2>(4, 10), {2, 5});
  k0.set_zone(0, soil);
  k0.fix(0, {0});
  k0.fix(1, {0});
  k0.fix(2, {0, 1});
  k0.set_gravity(Tensor<1, 2>({0, -9.81}));
  k0.setup();
  k0.set_initial_stress([](const Point<2> &x) {
    fem::Stress s;
    s[1][1] = -2000 * 9.81 * (10 - x[1]);
    s[0][0] = s[2][2] = 0.7 * s[1][1];
    return s;
  });
  ASSERT_TRUE(k0.solve_static(1e-12).converged);
  EXPECT_LT(k0.displacement_at(Point<2>(2, 10)).norm(), 1e-12);
}
