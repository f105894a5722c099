// Factor of safety of a homogeneous slope by strength reduction against the
// published value: Griffiths and Lane (1999, Geotechnique 49(3), example 1):
// a 2:1 slope (26.57 deg) of height H = 10 m, no foundation (base at the
// toe), phi' = 20 deg, c' / (gamma H) = 0.05, psi = 0, E = 1e5 kPa,
// nu = 0.3, gamma = 20 kN/m3: FoS 1.4 by finite elements; Bishop and
// Morgenstern's charts give 1.380.
//
// Here nu = 0.45. A factor of safety is a limit load, which the elastic
// constants do not set; but with nu = 0.3 gravity gives the level ground
// K0 = nu / (1 - nu) = 0.43, below the active ratio of the reduced friction
// angle, so that it yields under its own weight, and in plane strain with
// sigma_zz = sigma_xx it does so on an edge of the Mohr-Coulomb surface,
// where the Newton iterations of the non-associated (psi = 0) problem stall
// (docs/far_field.md).
#include <fem/far_field.h>
#include <fem/meshes.h>
#include <fem/strength_reduction.h>

#include <gtest/gtest.h>

#include <cstdio>

TEST(StrengthReduction, GriffithsLaneSlopeWithinThreePercent)
{
  using namespace dealii;
  const double     height = 10, gamma = 20e3, g = 9.81;
  fem::FarField<2> field(MPI_COMM_WORLD, 2);
  fem::slope(field.triangulation(), height, 2 * height, 1.2 * height, 0, 0, 1.0);
  fem::Zone soil{"soil", 1.0e8, 0.45, gamma / g};
  soil.plastic        = true;
  soil.cohesion       = 0.05 * gamma * height;
  soil.friction_angle = 20;
  soil.dilation_angle = 0;
  field.set_zone(0, soil);
  field.fix(1, {0});    // the right side on rollers
  field.fix(2, {0, 1}); // a rough base
  field.setup();
  fem::StrengthReductionSettings settings;
  settings.first_factor                = 1.0;
  settings.tolerance                   = 0.01;
  const fem::StrengthReductionResult r = fem::strength_reduction<2>(
      field, {{0, soil}}, Tensor<1, 2>({0, -g}), Point<2>(2 * height, height), settings,
      [](const fem::StrengthReductionTrial &t) {
        std::printf("F = %.4f: %s after %u iterations, crest displacement %.3e m\n", t.factor,
                    t.stable ? "equilibrium" : "no equilibrium", t.newton_iterations, t.displacement);
      });
  std::printf("factor of safety %.3f (stable %.3f, failed %.3f)\n", r.factor_of_safety, r.stable_factor,
              r.failed_factor);
  EXPECT_NEAR(r.factor_of_safety, 1.38, 0.03 * 1.38);
}
