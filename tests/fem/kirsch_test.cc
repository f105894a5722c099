// A circular opening excavated in a pre-stressed elastic plate (plane
// strain): hoop and radial stress and the wall displacement against Kirsch's
// closed form, hydrostatic and with K0 = 0.5; the error falls with the mesh.
#include <fem/closed_forms.h>
#include <fem/far_field.h>
#include <fem/meshes.h>

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>

namespace
{
  using namespace dealii;

  struct Errors
  {
    double stress       = 0; ///< largest |sigma_FE - sigma_exact| / p within r < 5 a
    double displacement = 0; ///< largest |u_FE - u_exact| at the wall / largest |u_exact|
  };

  Errors kirsch_errors(double k0, unsigned int degree, unsigned int refinements)
  {
    const double     a = 1.0, outer = 20.0, p = 1.0e6; // vertical in-situ stress [Pa]
    fem::FarField<2> field(MPI_COMM_WORLD, degree);
    fem::quarter_opening(field.triangulation(), a, outer, 8, 4);
    field.triangulation().refine_global(refinements);
    const fem::Zone rock{"rock", 1.0e9, 0.25, 2600};
    field.set_zone(0, rock);
    field.fix(2, {1}); // y = 0
    field.fix(3, {0}); // x = 0
    fem::Stress in_situ;
    in_situ[0][0] = -k0 * p;
    in_situ[1][1] = -p;
    in_situ[2][2] = -k0 * p;
    const fem::closed_form::Kirsch exact{a, in_situ[0][0], in_situ[1][1], rock.shear_modulus(),
                                         rock.poisson_ratio};
    // The outer arc carries the closed-form traction, so that the truncated
    // plate is the infinite one cut out and the error is the mesh's alone.
    field.set_traction(1, [exact](const Point<2> &x, const Tensor<1, 2> &n) {
      const double r = x.norm(), t = std::atan2(x[1], x[0]), c = std::cos(t), s = std::sin(t);
      const double srr = exact.radial_stress(r, t), stt = exact.hoop_stress(r, t),
                   srt = exact.shear_stress(r, t);
      const double sxx = srr * c * c + stt * s * s - 2 * srt * s * c;
      const double syy = srr * s * s + stt * c * c + 2 * srt * s * c;
      const double sxy = (srr - stt) * s * c + srt * (c * c - s * s);
      return Tensor<1, 2>({sxx * n[0] + sxy * n[1], sxy * n[0] + syy * n[1]});
    });
    field.setup();
    field.set_initial_stress([in_situ](const Point<2> &) { return in_situ; });
    field.solve_static();

    Errors e;
    field.for_each_quadrature_point([&](const Point<2> &x, const fem::Stress &s, double) {
      const double r = x.norm(), t = std::atan2(x[1], x[0]);
      if (r > 5 * a)
        return;
      const double c = std::cos(t), sn = std::sin(t);
      const double srr = s[0][0] * c * c + s[1][1] * sn * sn + 2 * s[0][1] * sn * c;
      const double stt = s[0][0] * sn * sn + s[1][1] * c * c - 2 * s[0][1] * sn * c;
      const double srt = (s[1][1] - s[0][0]) * sn * c + s[0][1] * (c * c - sn * sn);
      e.stress         = std::max({e.stress, std::abs(srr - exact.radial_stress(r, t)) / p,
                                   std::abs(stt - exact.hoop_stress(r, t)) / p,
                                   std::abs(srt - exact.shear_stress(r, t)) / p});
    });
    double largest = 0;
    for (double t : {0.0, M_PI / 2})
      largest = std::max(largest, std::abs(exact.radial_displacement(a, t)));
    field.for_each_boundary_vertex(0, [&](const Point<2> &x, const Tensor<1, 2> &u) {
      const double       t = std::atan2(x[1], x[0]);
      const Tensor<1, 2> u_exact(
          {exact.radial_displacement(a, t) * std::cos(t) - exact.hoop_displacement(a, t) * std::sin(t),
           exact.radial_displacement(a, t) * std::sin(t) + exact.hoop_displacement(a, t) * std::cos(t)});
      e.displacement = std::max(e.displacement, (u - u_exact).norm() / largest);
    });
    e.stress       = Utilities::MPI::max(e.stress, MPI_COMM_WORLD);
    e.displacement = Utilities::MPI::max(e.displacement, MPI_COMM_WORLD);
    return e;
  }
} // namespace

TEST(Kirsch, HydrostaticWithinTwoPercent)
{
  const Errors e = kirsch_errors(1.0, 2, 2);
  EXPECT_LT(e.stress, 0.02);
  EXPECT_LT(e.displacement, 0.02);
}

TEST(Kirsch, K0HalfWithinTwoPercent)
{
  const Errors e = kirsch_errors(0.5, 2, 2);
  EXPECT_LT(e.stress, 0.02);
  EXPECT_LT(e.displacement, 0.02);
}

TEST(Kirsch, ErrorFallsWithRefinement)
{
  for (unsigned int degree : {1u, 2u})
    {
      Errors previous = kirsch_errors(0.5, degree, 0);
      for (unsigned int level = 1; level <= 2; ++level)
        {
          const Errors e = kirsch_errors(0.5, degree, level);
          std::printf("Q%u level %u: stress %.3e displacement %.3e\n", degree, level, e.stress,
                      e.displacement);
          EXPECT_LT(e.stress, previous.stress) << "Q" << degree << " level " << level;
          EXPECT_LT(e.displacement, previous.displacement) << "Q" << degree << " level " << level;
          previous = e;
        }
    }
}
