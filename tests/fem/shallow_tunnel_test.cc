// A shallow circular tunnel under a level ground surface: the mesh, and the
// opening dug out of a deep one, against Kirsch's plate.
#include <fem/closed_forms.h>
#include <fem/far_field.h>
#include <fem/meshes.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace
{
  using namespace dealii;

  double mesh_area(const parallel::distributed::Triangulation<2> &mesh, unsigned int material)
  {
    double area = 0;
    for (const auto &cell : mesh.active_cell_iterators())
      if (cell->is_locally_owned() && cell->material_id() == material)
        area += cell->measure();
    return Utilities::MPI::sum(area, MPI_COMM_WORLD);
  }
} // namespace

TEST(ShallowOpening, MeshFillsTheGroundAndTheTunnel)
{
  const double a = 2, depth = 8, width = 40, bottom = 30;
  for (const unsigned int hoop : {16u, 24u, 32u})
    {
      parallel::distributed::Triangulation<2> with(MPI_COMM_WORLD), without(MPI_COMM_WORLD);
      fem::shallow_opening(with, a, depth, width, bottom, hoop, true);
      fem::shallow_opening(without, a, depth, width, bottom, hoop, false);
      // The opening is a polygon with its corners on the circle: its area
      // from the triangles its faces make with the centre.
      double polygon = 0;
      for (const auto &cell : without.active_cell_iterators())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == 4)
            {
              const Tensor<1, 2> u = cell->face(f)->vertex(0) - Point<2>(0, -depth),
                                 v = cell->face(f)->vertex(1) - Point<2>(0, -depth);
              polygon += 0.5 * std::abs(u[0] * v[1] - u[1] * v[0]);
            }
      EXPECT_GT(polygon, 0.99 * M_PI * a * a / 2);
      EXPECT_NEAR(mesh_area(with, 0) + mesh_area(with, 1), width * bottom, 1e-9 * width * bottom);
      EXPECT_NEAR(mesh_area(with, 1), polygon, 1e-10 * polygon);
      EXPECT_NEAR(mesh_area(without, 0), width * bottom - polygon, 1e-9 * width * bottom);
      EXPECT_EQ(with.n_global_active_cells() - without.n_global_active_cells(), hoop * hoop / 8);
      // The opening's faces (id 4) lie on the circle, with `hoop` of them.
      unsigned int faces = 0;
      for (const auto &cell : without.active_cell_iterators())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == 4)
            {
              ++faces;
              for (unsigned int v = 0; v < 2; ++v)
                EXPECT_NEAR((cell->face(f)->vertex(v) - Point<2>(0, -depth)).norm(), a, 1e-12 * a);
            }
      EXPECT_EQ(faces, hoop);
    }
  parallel::distributed::Triangulation<2> mesh(MPI_COMM_WORLD);
  EXPECT_THROW(fem::shallow_opening(mesh, 2, 1.5, 40, 30, 16, true), std::invalid_argument);
  EXPECT_THROW(fem::shallow_opening(mesh, 2, 8, 40, 30, 10, true), std::invalid_argument);
  EXPECT_THROW(fem::shallow_opening(mesh, 2, 8, 3, 30, 16, true), std::invalid_argument);
}

TEST(ShallowOpening, DeepOpeningDugOutMatchesKirsch)
{
  // Deep below the surface, loaded on its outer sides by a uniform in-situ
  // stress (no gravity), the opening dug out of the mesh (its cells left
  // with 1e-6 of their stiffness) and the mesh without them both move as
  // Kirsch's plate: wall displacements within 2 %.
  const double    a = 1, h = 30, width = 30, bottom = 60, p = 1e6;
  const fem::Zone ground{"ground", 1e9, 0.25, 2600};
  fem::Stress     in_situ;
  in_situ[0][0] = -0.5 * p;
  in_situ[1][1] = -p;
  in_situ[2][2] = -0.5 * p;
  const fem::closed_form::Kirsch exact{a, in_situ[0][0], in_situ[1][1], ground.shear_modulus(),
                                       ground.poisson_ratio};
  const Point<2>                 centre(0, -h);
  // Kirsch's displacement at a point, Cartesian components.
  auto kirsch = [&](const Point<2> &x) {
    const Tensor<1, 2> d = x - centre;
    const double       r = d.norm(), t = std::atan2(d[1], d[0]);
    const double       ur = exact.radial_displacement(r, t), ut = exact.hoop_displacement(r, t);
    return Tensor<1, 2>({ur * std::cos(t) - ut * std::sin(t), ur * std::sin(t) + ut * std::cos(t)});
  };
  for (const bool interior : {true, false})
    {
      fem::FarField<2> field(MPI_COMM_WORLD, 2);
      fem::shallow_opening(field.triangulation(), a, h, width, bottom, 32, interior);
      field.set_zone(0, ground);
      field.set_zone(1, ground);
      field.fix(0, {0});
      field.prescribe(2, kirsch, {1}); // the base moves as in the plate
      for (const types::boundary_id b : {1, 3})
        field.set_traction(b, [in_situ](const Point<2> &, const Tensor<1, 2> &n) {
          return Tensor<1, 2>({in_situ[0][0] * n[0], in_situ[1][1] * n[1]});
        });
      field.setup();
      field.set_initial_stress([in_situ](const Point<2> &) { return in_situ; });
      if (interior)
        {
          field.excavate([&](const Point<2> &c) { return (c - centre).norm() < a; });
          EXPECT_EQ(field.n_excavated_cells(), 128u);
          field.set_release(1);
        }
      // (Without the interior the opening's faces are free from the start.)
      ASSERT_TRUE(field.solve_static(1e-11).converged);
      // Crown, invert (vertical) and sidewall (horizontal).
      const double crown  = field.displacement_at(centre + Tensor<1, 2>({0, a}))[1];
      const double invert = field.displacement_at(centre - Tensor<1, 2>({0, a}))[1];
      const double side   = field.displacement_at(centre + Tensor<1, 2>({a, 0}))[0];
      std::printf("%s: crown %.5e (Kirsch %.5e), invert %.5e, sidewall %.5e (%.5e); %u dofs\n",
                  interior ? "dug out" : "opening", crown, exact.radial_displacement(a, M_PI / 2), invert,
                  side, exact.radial_displacement(a, 0), unsigned(field.n_dofs()));
      const double u_crown = exact.radial_displacement(a, M_PI / 2); // inward: down at the crown
      EXPECT_NEAR(crown, u_crown, 0.02 * std::abs(u_crown));
      EXPECT_NEAR(invert, -u_crown, 0.02 * std::abs(u_crown));
      EXPECT_NEAR(side, exact.radial_displacement(a, 0), 0.02 * std::abs(exact.radial_displacement(a, 0)));
    }
}
