// Mohr-Coulomb stress update: returns onto the face, the edges and the apex
// satisfy the yield condition with the flow rule's direction; and a plane
// strain compression test of the far field reaches the closed-form strength.
#include <fem/far_field.h>
#include <fem/meshes.h>
#include <fem/mohr_coulomb.h>

#include <gtest/gtest.h>

#include <cmath>

namespace
{
  using namespace dealii;

  fem::Zone sand(double c = 10e3, double phi = 30, double psi = 10)
  {
    fem::Zone z{"sand", 5.0e7, 0.3, 1900};
    z.plastic        = true;
    z.cohesion       = c;
    z.friction_angle = phi;
    z.dilation_angle = psi;
    return z;
  }

  fem::Stress diagonal(double a, double b, double c)
  {
    fem::Stress s;
    s[0][0] = a;
    s[1][1] = b;
    s[2][2] = c;
    return s;
  }

  /// f of the largest and smallest principal stresses.
  double yield(const fem::Stress &s, const fem::Zone &z)
  {
    const auto   e  = eigenvalues(s);
    const double sp = std::sin(z.friction_angle * M_PI / 180), cp = std::cos(z.friction_angle * M_PI / 180);
    return (e[0] - e[2]) + (e[0] + e[2]) * sp - 2 * z.cohesion * cp;
  }
} // namespace

TEST(MohrCoulomb, InsideIsElastic)
{
  const fem::Zone         z = sand();
  const fem::Stress       s = diagonal(-100e3, -120e3, -150e3);
  const fem::StressUpdate u = fem::mohr_coulomb_update(s, z);
  EXPECT_FALSE(u.plastic);
  EXPECT_EQ((u.stress - s).norm(), 0.0);
}

TEST(MohrCoulomb, FaceReturnFollowsTheDilationAngle)
{
  const fem::Zone z = sand();
  // A trial stress beyond the face, well away from the edges.
  const fem::Stress       trial = diagonal(-50e3, -150e3, -400e3);
  const fem::StressUpdate u     = fem::mohr_coulomb_update(trial, z);
  ASSERT_TRUE(u.plastic);
  EXPECT_EQ(u.surfaces, 1);
  EXPECT_NEAR(yield(u.stress, z), 0, 1e-6);
  // Plastic strain along the potential's gradient: e3 / e1 = -(1 - sin psi) / (1 + sin psi), e2 = 0.
  const double sp = std::sin(z.dilation_angle * M_PI / 180);
  EXPECT_NEAR(u.plastic_strain[2][2] / u.plastic_strain[0][0], -(1 - sp) / (1 + sp), 1e-9);
  EXPECT_NEAR(u.plastic_strain[1][1], 0, 1e-12 * std::abs(u.plastic_strain[0][0]));
  // Rotated, the same return (the update is isotropic).
  const double c = std::cos(0.4), s = std::sin(0.4);
  Tensor<2, 3> r;
  r[0][0] = c, r[0][1] = -s, r[1][0] = s, r[1][1] = c, r[2][2] = 1;
  const fem::Stress       rotated = symmetrize(r * Tensor<2, 3>(trial) * transpose(r));
  const fem::StressUpdate ur      = fem::mohr_coulomb_update(rotated, z);
  const fem::Stress       back    = symmetrize(transpose(r) * Tensor<2, 3>(ur.stress) * r);
  EXPECT_LT((back - u.stress).norm(), 1e-8 * u.stress.norm());
}

TEST(MohrCoulomb, EdgesAndApex)
{
  const fem::Zone z = sand();
  // Triaxial compression (s1 = s2 > s3): the return stays on the edge.
  const fem::StressUpdate compression = fem::mohr_coulomb_update(diagonal(-50e3, -50e3, -600e3), z);
  EXPECT_EQ(compression.surfaces, 2);
  EXPECT_NEAR(compression.stress[0][0], compression.stress[1][1], 1e-6);
  EXPECT_NEAR(yield(compression.stress, z), 0, 1e-6);
  // Triaxial extension (s1 > s2 = s3).
  const fem::StressUpdate extension = fem::mohr_coulomb_update(diagonal(50e3, -300e3, -300e3), z);
  EXPECT_EQ(extension.surfaces, 2);
  EXPECT_NEAR(extension.stress[1][1], extension.stress[2][2], 1e-6);
  EXPECT_NEAR(yield(extension.stress, z), 0, 1e-6);
  // Hydrostatic tension beyond the apex c cot(phi).
  const double            apex = z.cohesion / std::tan(z.friction_angle * M_PI / 180);
  const fem::StressUpdate t    = fem::mohr_coulomb_update(diagonal(2 * apex, 2 * apex, 1.5 * apex), z);
  EXPECT_EQ(t.surfaces, 3);
  EXPECT_NEAR((t.stress - apex * unit_symmetric_tensor<3>()).norm(), 0, 1e-6 * apex);
}

TEST(MohrCoulomb, TensionCutoff)
{
  fem::Zone z               = sand(50e3, 30, 0);
  z.tensile_strength        = 5e3;
  const fem::StressUpdate u = fem::mohr_coulomb_update(diagonal(20e3, -10e3, -20e3), z);
  ASSERT_TRUE(u.plastic);
  EXPECT_NEAR(eigenvalues(u.stress)[0], 5e3, 1e-6);
}

TEST(MohrCoulomb, PlaneStrainCompressionReachesTheStrength)
{
  // A box of sand under a confining traction, compressed by a prescribed
  // top displacement: the vertical stress levels off at the Mohr-Coulomb
  // strength s1 = s3 N + 2 c sqrt(N), N = (1 + sin phi) / (1 - sin phi).
  const fem::Zone  z = sand(10e3, 30, 0);
  fem::FarField<2> field(MPI_COMM_WORLD, 2);
  fem::box<2>(field.triangulation(), Point<2>(1, 2), {2, 4});
  field.set_zone(0, z);
  const double confining = 100e3;
  field.fix(0, {0});
  field.fix(2, {1});
  field.set_traction(1, [&](const Point<2> &, const Tensor<1, 2> &n) { return -confining * n; });
  double top = 0;
  // A smooth platen: only the vertical displacement is prescribed.
  field.prescribe(3, [&](const Point<2> &) { return Tensor<1, 2>({0.0, top}); }, {1});
  field.setup();
  fem::Stress start = diagonal(-confining, -confining, -confining);
  field.set_initial_stress([start](const Point<2> &) { return start; });
  const double n        = (1 + std::sin(M_PI / 6)) / (1 - std::sin(M_PI / 6));
  const double strength = confining * n + 2 * z.cohesion * std::sqrt(n);
  double       vertical = 0;
  for (unsigned int step = 1; step <= 30; ++step)
    {
      top                      = -2e-3 * step;
      const fem::SolveReport r = field.solve_static(1e-9);
      ASSERT_TRUE(r.converged) << "step " << step;
      double force = 0, area = 0;
      field.for_each_quadrature_point([&](const Point<2> &, const fem::Stress &s, double w) {
        force += s[1][1] * w;
        area += w;
      });
      vertical = -force / area;
      EXPECT_LT(vertical, strength * (1 + 1e-6)) << "step " << step;
    }
  EXPECT_NEAR(vertical, strength, 1e-6 * strength);
}
