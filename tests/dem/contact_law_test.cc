// Closed-form single-contact checks of the contact laws, in 2D and 3D.
#include <dem/simulation.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class ContactLaw : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(ContactLaw, Dimensions);

  /// Two equal particles approach head-on at relative speed v; returns the
  /// relative speed after they separate, the largest overlap and the contact time.
  template <int dim>
  struct Impact
  {
    double rebound_speed = 0, max_overlap = 0, contact_time = 0;
  };

  template <int dim>
  Impact<dim> head_on_impact(Simulation<dim> &sim, const double v, const double radius)
  {
    const Vector<dim> ex = Vector<dim>::Unit(0);
    sim.particles.add(-1.05 * radius * ex, radius, sim.materials[0].density, 0, 1);
    sim.particles.add(1.05 * radius * ex, radius, sim.materials[0].density, 0, 2);
    sim.particles.velocity[0] = 0.5 * v * ex;
    sim.particles.velocity[1] = -0.5 * v * ex;
    sim.initialize();
    Impact<dim> r;
    bool        touched = false;
    for (int s = 0; s < 2000000; ++s)
      {
        sim.step();
        const double gap = (sim.particles.position[1] - sim.particles.position[0]).norm() - 2 * radius;
        if (gap < 0)
          {
            touched = true;
            r.contact_time += sim.time_step();
            r.max_overlap = std::max(r.max_overlap, -gap);
          }
        else if (touched)
          break;
      }
    // Arrays may have been reordered: use the difference of the two, by id.
    const int a     = sim.particles.id[0] == 1 ? 0 : 1;
    r.rebound_speed = (sim.particles.velocity[1 - a] - sim.particles.velocity[a]).dot(ex) *
                      (sim.particles.position[1 - a] - sim.particles.position[a]).dot(ex) /
                      std::abs((sim.particles.position[1 - a] - sim.particles.position[a]).dot(ex));
    return r;
  }
} // namespace

// Linear spring-dashpot: e = exp(-pi beta / sqrt(1 - beta^2)) for a dashpot
// 2 beta sqrt(m k) in parallel with the spring (any textbook on the damped
// oscillator; PFC 5 linear model documentation).
TYPED_TEST(ContactLaw, LinearRestitutionFromDampingRatio)
{
  constexpr int dim = TypeParam::value;
  for (const double beta : {0.05, 0.2, 0.5})
    {
      SimulationSettings<dim> s;
      s.time_step        = 0; // automatic
      s.time_step_safety = 0.005;
      Simulation<dim> sim(s);
      // Two bodies of k each in series: the contact has k/2.
      sim.materials.push_back(linear_material(2e6, 2e6, 0.0, beta));
      const double v      = 0.5;
      const auto   impact = head_on_impact(sim, v, 1e-3);
      const double e      = std::exp(-pi * beta / std::sqrt(1 - beta * beta));
      EXPECT_NEAR(impact.rebound_speed / v, e, 0.005 * e) << "beta = " << beta;
    }
}

TYPED_TEST(ContactLaw, LinearElasticImpactDurationAndOverlap)
{
  constexpr int           dim = TypeParam::value;
  SimulationSettings<dim> s;
  s.time_step = 1e-8;
  Simulation<dim> sim(s);
  const double    k = 2e6, r = 1e-3, v = 0.5;
  sim.materials.push_back(linear_material(k, k, 0.0));
  const auto   impact = head_on_impact(sim, v, r);
  const double m      = sim.particles.mass[0];
  const double m_c = m / 2, k_c = k / 2;
  // Half a period of the contact oscillator, and amplitude v / omega.
  EXPECT_NEAR(impact.contact_time, pi * std::sqrt(m_c / k_c), 2e-3 * pi * std::sqrt(m_c / k_c));
  EXPECT_NEAR(impact.max_overlap, v * std::sqrt(m_c / k_c), 1e-3 * v * std::sqrt(m_c / k_c));
  EXPECT_NEAR(impact.rebound_speed, v, 1e-4 * v);
}

// Hertz: for F = K u^(3/2), u_max = (5 m* v^2 / (4 K))^(2/5) and
// t_c = 2 (u_max / v) int_0^1 dx / sqrt(1 - x^(5/2)) = (4/5) B(2/5, 1/2) u_max / v
// (Johnson, Contact Mechanics, 1985, section 11.4), with K = 4/3 E* sqrt(R*).
TYPED_TEST(ContactLaw, HertzImpactDurationAndMaxOverlap)
{
  constexpr int           dim = TypeParam::value;
  SimulationSettings<dim> s;
  s.contact_law = "hertz";
  s.time_step   = 2e-9;
  Simulation<dim> sim(s);
  const double    g = 1e8, nu = 0.3, r = 1e-3, v = 1.0;
  sim.materials.push_back(hertz_material(g, nu, 0.0));
  const auto   impact = head_on_impact(sim, v, r);
  const double e      = 2 * g * (1 + nu);
  const double e_star = 1.0 / (2 * (1 - nu * nu) / e);
  const double r_star = r / 2;
  const double k      = 4.0 / 3.0 * e_star * std::sqrt(r_star);
  const double m_star = sim.particles.mass[0] / 2;
  const double u_max  = std::pow(5 * m_star * v * v / (4 * k), 0.4);
  const double beta   = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  const double t_c    = 0.8 * beta * u_max / v;
  EXPECT_NEAR(impact.max_overlap, u_max, 1e-3 * u_max);
  EXPECT_NEAR(impact.contact_time, t_c, 2e-3 * t_c);
  EXPECT_NEAR(impact.rebound_speed, v, 1e-4 * v);
}

// Hertz with its dashpot 2 beta sqrt(m* k_t), k_t = dF/du: the restitution
// depends on beta alone (the damping scales as u^(1/4), Tsuji et al., Powder
// Technology 71, 1992), and is the table of docs/theory/contact_laws.md, from
// a fine Runge-Kutta integration of m* u'' + 2 beta sqrt(m* k_t(u)) u' + K u^(3/2)
// = 0 to the end of the contact: the same at two impact speeds.
TYPED_TEST(ContactLaw, HertzRestitutionIsTheTableOfTheDampingRatio)
{
  constexpr int dim = TypeParam::value;
  const struct
  {
    double beta, e;
  } table[] = {{0.05, 0.8417}, {0.2, 0.4939}, {0.5, 0.1279}};
  for (const auto &row : table)
    for (const double v : {0.1, 1.0})
      {
        SimulationSettings<dim> s;
        s.contact_law      = "hertz";
        s.time_step        = 0;
        s.time_step_safety = 0.01;
        Simulation<dim> sim(s);
        Material        m = hertz_material(1e8, 0.3, 0.0);
        m.contact.set("normal damping ratio", row.beta);
        sim.materials.push_back(m);
        const auto impact = head_on_impact(sim, v, 1e-3);
        EXPECT_NEAR(impact.rebound_speed / v, row.e, 0.01 * row.e) << "beta = " << row.beta << ", v = " << v;
      }
}

// A particle sliding on a plane with no spin: friction slows it and spins it up
// until it rolls, at v = v0 / (1 + m r^2 / I): 5/7 v0 for a sphere, 2/3 v0 for a disc.
TYPED_TEST(ContactLaw, SlidingParticleStartsRollingAtTheClassicalFraction)
{
  constexpr int           dim = TypeParam::value;
  SimulationSettings<dim> s;
  s.gravity[up<dim>] = -9.81;
  s.time_step_safety = 0.1;
  Simulation<dim> sim(s);
  sim.materials.push_back(linear_material(1e6, 1e6, 0.3));
  const double r = 5e-3, v0 = 1.0;
  sim.walls.push_back(floor_wall<dim>(10.0, 0));
  // Start in static equilibrium overlap under gravity.
  const double m  = 2630 * Dimension<dim>::volume(r);
  Vector<dim>  x0 = Vector<dim>::Zero();
  x0[up<dim>]     = r - m * 9.81 / 1e6;
  sim.particles.add(x0, r, 2630, 0, 1);
  sim.particles.velocity[0][0] = v0;
  sim.initialize();
  const double fraction = dim == 2 ? 2.0 / 3.0 : 5.0 / 7.0;
  // Sliding lasts v0 (1 - fraction) / (mu g); run well past it.
  const double t_end = 3 * v0 * (1 - fraction) / (0.3 * 9.81);
  while (sim.time() < t_end)
    sim.step();
  EXPECT_NEAR(sim.particles.velocity[0][0] / v0, fraction, 2e-3);
  // Rolling: v = w r (w about -z for motion along +x).
  const double w = dim == 2 ? sim.particles.spin[0][0] : sim.particles.spin[0][dim == 3 ? 1 : 0];
  if constexpr (dim == 2)
    EXPECT_NEAR(-w * r, sim.particles.velocity[0][0], 2e-3 * v0);
  else
    EXPECT_NEAR(-w * r, -sim.particles.velocity[0][0], 2e-3 * v0);
}

// Rolling without slip down an incline: a = g sin(theta) / (1 + I/(m r^2)),
// 5/7 g sin(theta) (sphere), 2/3 g sin(theta) (disc). The incline is the floor
// with gravity turned by theta.
TYPED_TEST(ContactLaw, RollingDownAnInclineAcceleratesAtTheClassicalRate)
{
  constexpr int           dim   = TypeParam::value;
  const double            theta = 20.0 * pi / 180.0, g = 9.81;
  SimulationSettings<dim> s;
  s.gravity[0]       = g * std::sin(theta);
  s.gravity[up<dim>] = -g * std::cos(theta);
  s.time_step_safety = 0.1;
  Simulation<dim> sim(s);
  sim.materials.push_back(linear_material(1e6, 1e6, 0.5, 0.3));
  const double r = 5e-3;
  sim.walls.push_back(floor_wall<dim>(10.0, 0));
  const double m  = 2630 * Dimension<dim>::volume(r);
  Vector<dim>  x0 = Vector<dim>::Zero();
  x0[up<dim>]     = r - m * g * std::cos(theta) / 5e5;
  sim.particles.add(x0, r, 2630, 0, 1);
  sim.initialize();
  // Fit v(t) = a t + b over the second half of 0.2 s.
  double st = 0, sv = 0, stt = 0, stv = 0, n = 0;
  while (sim.time() < 0.2)
    {
      sim.step();
      if (sim.time() > 0.1)
        {
          const double t = sim.time(), v = sim.particles.velocity[0][0];
          st += t;
          sv += v;
          stt += t * t;
          stv += t * v;
          n += 1;
        }
    }
  const double a        = (n * stv - st * sv) / (n * stt - st * st);
  const double fraction = dim == 2 ? 2.0 / 3.0 : 5.0 / 7.0;
  EXPECT_NEAR(a, fraction * g * std::sin(theta), 3e-3 * g * std::sin(theta));
}

// PFC local damping: F_d = -alpha |F| sign(v) turns free fall into
// a = g (1 - alpha) once the body moves.
TYPED_TEST(ContactLaw, LocalDampingSlowsFreeFall)
{
  constexpr int dim = TypeParam::value;
  for (const double alpha : {0.0, 0.3, 0.7})
    {
      SimulationSettings<dim> s;
      s.gravity[up<dim>] = -9.81;
      s.local_damping    = alpha;
      s.time_step        = 1e-4;
      Simulation<dim> sim(s);
      sim.materials.push_back(linear_material(1e6, 1e6, 0.5));
      sim.particles.add(Vector<dim>::Zero(), 1e-3, 2630, 0, 1);
      sim.particles.velocity[0][up<dim>] = -1e-3; // already falling
      sim.initialize();
      const double v0 = sim.particles.velocity[0][up<dim>];
      sim.run(1000);
      const double a = (sim.particles.velocity[0][up<dim>] - v0) / sim.time();
      EXPECT_NEAR(a, -9.81 * (1 - alpha), 1e-9 * 9.81) << "alpha = " << alpha;
    }
}

// A wall acts as a particle partner of infinite mass and radius: an oblique,
// spinning impact on the floor and on a fixed sphere of huge radius give the
// same rebound.
TYPED_TEST(ContactLaw, WallContactEqualsInfiniteMassParticleContact)
{
  constexpr int dim = TypeParam::value;
  const double  r = 1e-3, big = 1e4 * r;
  auto          run = [&](const bool with_wall) {
    SimulationSettings<dim> s;
    s.time_step = 2e-7;
    Simulation<dim> sim(s);
    sim.materials.push_back(linear_material(1e6, 1e6, 0.3, 0.1));
    Vector<dim> x = Vector<dim>::Zero();
    x[up<dim>]    = 1.02134 * r;
    sim.particles.add(x, r, 2630, 0, 1);
    sim.particles.velocity[0][0]       = 0.3;
    sim.particles.velocity[0][up<dim>] = -0.5;
    sim.particles.spin[0][0]           = 100.0;
    if (with_wall)
      sim.walls.push_back(floor_wall<dim>(1.0, 0));
    else
      {
        Vector<dim> c = Vector<dim>::Zero();
        c[up<dim>]    = -big;
        sim.particles.add(c, big, 2630, 0, 2);
        sim.particles.fixity[1] = fixity::all;
      }
    sim.initialize();
    sim.run(dim == 2 ? 5000 : 1000);
    const int i = sim.particles.id[0] == 1 ? 0 : 1;
    return std::make_pair(Vector<dim>(sim.particles.velocity[i]), Rotation<dim>(sim.particles.spin[i]));
  };
  const auto [v_wall, w_wall] = run(true);
  const auto [v_ball, w_ball] = run(false);
  EXPECT_GT(v_wall[up<dim>], 0.1); // it bounced
  EXPECT_LT((v_wall - v_ball).norm(), 1e-3 * v_wall.norm());
  EXPECT_LT((w_wall - w_ball).norm(), 1e-3 * w_wall.norm());
}
