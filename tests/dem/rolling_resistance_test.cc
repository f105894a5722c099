// The rolling resistance linear law (PFC rrlinear) against closed forms.
#include <dem/contact/rolling_linear_law.h>
#include <dem/simulation.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class RollingResistance : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(RollingResistance, Dimensions);

  Material rolling_material(const double kn, const double ks, const double friction,
                            const double rolling_friction)
  {
    Material m = linear_material(kn, ks, friction);
    m.name     = "rolling";
    m.contact.set("rolling friction", rolling_friction);
    m.contact.fill_defaults(RollingLinearLaw::entries());
    return m;
  }

  /// A bending spin about the axis perpendicular to the contact normal e_x:
  /// z in 2D; y in 3D, plus a twist about the normal that the law ignores.
  template <int dim>
  Rotation<dim> bending_spin(const double w)
  {
    Rotation<dim> s = Rotation<dim>::Zero();
    if constexpr (dim == 2)
      s[0] = w;
    else
      {
        s[1] = w;
        s[0] = 5 * w; // twist
      }
    return s;
  }
} // namespace

// Within the limit the rolling spring gives M = k_r dtheta with k_r = k_s R^2,
// R = R_1 R_2 / (R_1 + R_2) (R_1 against a wall); beyond it, |M| = mu_r R F_n
// along the bending rotation (PFC rrlinear model documentation).
TYPED_TEST(RollingResistance, RollingStiffnessAndMomentLimit)
{
  constexpr int     dim = TypeParam::value;
  const Material    a = rolling_material(2e6, 1e6, 0.5, 0.3), b = rolling_material(2e6, 3e6, 0.5, 0.2);
  const auto        p = RollingLinearLaw::combine(a, b, false);
  ContactInput<dim> in;
  in.normal            = Vector<dim>::Unit(0);
  in.overlap           = 1e-5;
  in.relative_velocity = Vector<dim>::Zero();
  in.effective_mass    = 1e-3;
  in.radius_i          = 1e-3;
  in.radius_j          = 3e-3;
  in.dt                = 1e-6;
  const double r_eff   = 1e-3 * 3e-3 / 4e-3;
  const double k_s     = 1e6 * 3e6 / 4e6;
  const double k_r     = k_s * r_eff * r_eff;
  const double f_n     = (2e6 / 2) * in.overlap;
  const double limit   = 0.2 * r_eff * f_n; // the smaller rolling friction
  EXPECT_DOUBLE_EQ(RollingLinearLaw::rolling_stiffness<dim>(p, in.radius_i, in.radius_j), k_r);

  // Two small steps: the spring builds up linearly, the twist is not resisted.
  in.relative_spin     = bending_spin<dim>(0.1 * limit / (k_r * in.dt));
  Rotation<dim> moment = Rotation<dim>::Zero();
  for (int step = 0; step < 2; ++step)
    {
      const auto out = RollingLinearLaw::rolling_moment<dim>(p, in, f_n, moment);
      EXPECT_EQ(out.slip_dissipation, 0.0);
    }
  const int bend = dim == 2 ? 0 : 1;
  EXPECT_NEAR(moment[bend], 2 * 0.1 * limit, 1e-12 * limit);
  if constexpr (dim == 3)
    {
      EXPECT_EQ(moment[0], 0.0);
      EXPECT_EQ(moment[2], 0.0);
    }
  // Twenty more: the moment stops at the limit and the excess slips.
  double slipped = 0;
  for (int step = 0; step < 20; ++step)
    slipped += RollingLinearLaw::rolling_moment<dim>(p, in, f_n, moment).slip_dissipation;
  EXPECT_NEAR(moment.norm(), limit, 1e-12 * limit);
  EXPECT_GT(moment[bend], 0.0);
  EXPECT_GT(slipped, 0.0);

  // Against a wall the effective radius is the particle's.
  const auto pw = RollingLinearLaw::combine(a, b, true);
  EXPECT_DOUBLE_EQ(RollingLinearLaw::rolling_stiffness<dim>(pw, 1e-3, wall_radius), k_s * 1e-6);
}

// A particle rolling on the floor under a rolling moment at its limit
// M* = mu_r R m g slows down at a = mu_r g / (1 + I / (m R^2)): 2/3 mu_r g for a
// disc, 5/7 mu_r g for a sphere (R = the particle radius against a wall),
// stops after v0^2 / (2 a), and then stays: the moment holds it (no creep).
TYPED_TEST(RollingResistance, RollingParticleStopsAtTheClosedFormRate)
{
  constexpr int           dim = TypeParam::value;
  const double            g = 9.81, mu_r = 0.1, r = 5e-3, v0 = 0.2;
  SimulationSettings<dim> s;
  s.contact_law      = "rrlinear";
  s.gravity[up<dim>] = -g;
  s.time_step_safety = 0.1;
  Simulation<dim> sim(s);
  sim.materials.push_back(rolling_material(1e6, 1e6, 0.5, mu_r));
  sim.walls.push_back(floor_wall<dim>(10.0, 0));
  const double m  = 2630 * Dimension<dim>::volume(r);
  Vector<dim>  x0 = Vector<dim>::Zero();
  x0[up<dim>]     = r - m * g / 5e5;
  sim.particles.add(x0, r, 2630, 0, 1);
  sim.particles.velocity[0][0] = v0;
  // Rolling without slip from the start: spin -v/r about z (2D), v/r about y (3D).
  sim.particles.spin[0][dim == 2 ? 0 : 1] = dim == 2 ? -v0 / r : v0 / r;
  sim.initialize();

  const double fraction = dim == 2 ? 2.0 / 3.0 : 5.0 / 7.0;
  const double a        = fraction * mu_r * g;
  // Fit v(t) over the middle of the deceleration.
  const double t_stop = v0 / a;
  double       st = 0, sv = 0, stt = 0, stv = 0, n = 0;
  while (sim.time() < 0.8 * t_stop)
    {
      sim.step();
      if (sim.time() > 0.2 * t_stop)
        {
          const double t = sim.time(), v = sim.particles.velocity[0][0];
          st += t;
          sv += v;
          stt += t * t;
          stv += t * v;
          n += 1;
        }
    }
  const double slope = (n * stv - st * sv) / (n * stt - st * st);
  EXPECT_NEAR(-slope, a, 5e-3 * a);
  while (sim.time() < 1.5 * t_stop)
    sim.step();
  EXPECT_LT(std::abs(sim.particles.velocity[0][0]), 1e-3 * v0);
  const double x_stop = sim.particles.position[0][0];
  EXPECT_NEAR(x_stop, v0 * v0 / (2 * a), 0.01 * v0 * v0 / (2 * a));
  // At rest it rocks on its rolling and shear springs, by about
  // R M* / k_r = mu_r m g / k_s, but does not creep: the mean position of two
  // successive windows is the same.
  const double rocking = mu_r * m * g / 5e5;
  double       mean[2] = {0, 0}, lo = x_stop, hi = x_stop;
  for (int window = 0; window < 2; ++window)
    for (int k = 0; k < 10000; ++k)
      {
        sim.step();
        const double x = sim.particles.position[0][0];
        mean[window] += x / 10000;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
  EXPECT_LT(hi - lo, 4 * rocking);
  EXPECT_NEAR(mean[1], mean[0], 0.05 * rocking);
}

// Without rolling friction, rrlinear is linear: the same run gives the same
// numbers to the last bit.
TYPED_TEST(RollingResistance, ZeroRollingFrictionIsTheLinearLaw)
{
  constexpr int dim = TypeParam::value;
  auto          run = [](const std::string &law) {
    SimulationSettings<dim> s;
    s.contact_law      = law;
    s.gravity[up<dim>] = -9.81;
    s.time_step        = 2e-5;
    Simulation<dim> sim(s);
    sim.materials.push_back(rolling_material(1e5, 1e5, 0.4, 0.0));
    sim.walls.push_back(floor_wall<dim>(1.0, 0));
    for (int k = 0; k < 20; ++k)
      {
        Vector<dim> x = Vector<dim>::Zero();
        x[0]          = 2.1e-3 * (k % 5) + 1e-4 * k;
        x[up<dim>]    = 1.5e-3 + 2.2e-3 * (k / 5);
        sim.particles.add(x, 1e-3, 2630, 0, k + 1);
      }
    sim.run(3000);
    return sim.particles.position;
  };
  const auto a = run("linear"), b = run("rrlinear");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(a[i], b[i]);
}
