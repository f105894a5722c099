// Patch test: a uniform strain imposed on the boundary of a distorted mesh is
// reproduced inside to round-off, for Q1 and Q2 in 2D and 3D; and a uniform
// stress applied as tractions gives the uniform strain.
#include <fem/far_field.h>
#include <fem/meshes.h>

#include <gtest/gtest.h>

#include <cmath>

namespace
{
  using namespace dealii;

  template <int dim>
  Tensor<2, dim> strain_gradient()
  {
    // A general displacement gradient (strain plus rotation).
    Tensor<2, dim> g;
    for (unsigned int i = 0; i < dim; ++i)
      for (unsigned int j = 0; j < dim; ++j)
        g[i][j] = 1e-3 * (1 + i + 2 * j) * (i == j ? 1.0 : -0.5);
    return g;
  }

  template <int dim>
  void imposed_strain(unsigned int degree)
  {
    fem::FarField<dim> field(MPI_COMM_WORLD, degree);
    Point<dim>         size;
    for (unsigned int d = 0; d < dim; ++d)
      size[d] = 1.0 + 0.5 * d;
    fem::box<dim>(field.triangulation(), size, std::vector<unsigned int>(dim, 3), 0.25);
    fem::Zone rock{"rock", 2.0e9, 0.27, 2500};
    field.set_zone(0, rock);
    const Tensor<2, dim> g = strain_gradient<dim>();
    for (unsigned int b = 0; b < 2 * dim; ++b)
      field.prescribe(b, [g](const Point<dim> &x) { return g * x; });
    field.setup();
    const fem::SolveReport report = field.solve_static(1e-13);
    EXPECT_LT(report.relative_residual, 1e-10);

    fem::Stress strain;
    for (unsigned int i = 0; i < dim; ++i)
      for (unsigned int j = i; j < dim; ++j)
        strain[i][j] = 0.5 * (g[i][j] + g[j][i]);
    const fem::Stress expected = rock.elastic_stress(strain);
    double            error    = 0;
    field.for_each_quadrature_point([&](const Point<dim> &, const fem::Stress &s, double) {
      error = std::max(error, (s - expected).norm() / expected.norm());
    });
    EXPECT_LT(error, 1e-9) << dim << "D Q" << degree;

    // An interior point (not a node) moves with the uniform gradient.
    Point<dim> p;
    for (unsigned int d = 0; d < dim; ++d)
      p[d] = 0.37 * size[d];
    const Tensor<1, dim> u = field.displacement_at(p);
    EXPECT_LT((u - g * p).norm(), 1e-9 * (g * p).norm());
  }

  template <int dim>
  void uniform_traction(unsigned int degree)
  {
    fem::FarField<dim> field(MPI_COMM_WORLD, degree);
    Point<dim>         size;
    for (unsigned int d = 0; d < dim; ++d)
      size[d] = 2.0;
    fem::box<dim>(field.triangulation(), size, std::vector<unsigned int>(dim, 4), 0.2);
    fem::Zone soil{"soil", 5.0e7, 0.3, 1800};
    field.set_zone(0, soil);
    // Rollers on the lower faces, the normal stresses on the upper ones.
    fem::Stress sigma;
    for (unsigned int d = 0; d < dim; ++d)
      {
        field.fix(2 * d, {d});
        sigma[d][d] = -1e5 * (1 + d);
      }
    for (unsigned int d = 0; d < dim; ++d)
      field.set_traction(2 * d + 1, [sigma](const Point<dim> &, const Tensor<1, dim> &n) {
        Tensor<1, dim> t;
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            t[i] += sigma[i][j] * n[j];
        return t;
      });
    field.setup();
    field.solve_static(1e-13);
    // Plane strain in 2D: the out-of-plane stress follows from zero strain.
    fem::Stress expected = sigma;
    if (dim == 2)
      expected[2][2] = soil.poisson_ratio * (sigma[0][0] + sigma[1][1]);
    double error = 0;
    field.for_each_quadrature_point([&](const Point<dim> &, const fem::Stress &s, double) {
      error = std::max(error, (s - expected).norm() / expected.norm());
    });
    EXPECT_LT(error, 1e-9) << dim << "D Q" << degree;
  }
} // namespace

TEST(PatchTest, ImposedUniformStrain2DQ1) { imposed_strain<2>(1); }
TEST(PatchTest, ImposedUniformStrain2DQ2) { imposed_strain<2>(2); }
TEST(PatchTest, ImposedUniformStrain3DQ1) { imposed_strain<3>(1); }
TEST(PatchTest, ImposedUniformStrain3DQ2) { imposed_strain<3>(2); }
TEST(PatchTest, UniformTraction2DQ1) { uniform_traction<2>(1); }
TEST(PatchTest, UniformTraction2DQ2) { uniform_traction<2>(2); }
TEST(PatchTest, UniformTraction3DQ1) { uniform_traction<3>(1); }
TEST(PatchTest, UniformTraction3DQ2) { uniform_traction<3>(2); }
