// Conservation laws and the energy account of the DEM cycle, in 2D and 3D:
// energy of an elastic gas in a closed box, linear and angular momentum of
// free colliding particles, and the balance of the energy account (DESIGN.md
// section 3; EnergyAccount in dem/simulation.h) with dissipation, gravity and
// a moving wall.
#include <dem/contact/rolling_linear_law.h>
#include <dem/simulation.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class Conservation : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(Conservation, Dimensions);

  constexpr double radius  = 1e-3;
  constexpr double density = 2630;
  constexpr double g       = 9.81;

  /// Mass of a particle of the mean radius.
  template <int dim>
  double reference_mass()
  {
    return density * Dimension<dim>::volume(radius);
  }

  /**
   * Add n particles of radii uniform in [0.8 R, 1.2 R] at random, without
   * overlaps, inside [lower, upper] (centres at least a radius from its faces),
   * with velocity components uniform in [-speed, speed]. Returns false if they
   * do not fit.
   */
  template <int dim>
  bool add_random_particles(Simulation<dim> &sim, std::mt19937 &rng, const std::size_t n,
                            const Vector<dim> &lower, const Vector<dim> &upper, const double speed)
  {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (std::size_t p = 0; p < n; ++p)
      {
        const double r = radius * (0.8 + 0.4 * unit(rng));
        for (int attempt = 0;; ++attempt)
          {
            if (attempt == 100000)
              return false;
            Vector<dim> x;
            for (int d = 0; d < dim; ++d)
              x[d] = lower[d] + r + (upper[d] - lower[d] - 2 * r) * unit(rng);
            bool free = true;
            for (std::size_t q = 0; q < sim.particles.size() && free; ++q)
              free = (sim.particles.position[q] - x).norm() > sim.particles.radius[q] + r;
            if (!free)
              continue;
            const std::size_t i = sim.particles.add(x, r, density, 0, p + 1);
            for (int d = 0; d < dim; ++d)
              sim.particles.velocity[i][d] = speed * (2 * unit(rng) - 1);
            break;
          }
      }
    return true;
  }

  /// Side of a cube [0, side]^dim where n particles of mean radius R have the
  /// solid fraction `fraction` in the region open to their centres (a margin of
  /// the largest radius, 1.2 R, along each face): (side - 2.4 R)^dim =
  /// n V(R) / fraction. (The radius spread adds ~1 % (2D) to 4 % (3D) to the
  /// solid volume.)
  template <int dim>
  double box_side(const std::size_t n, const double fraction)
  {
    return std::pow(n * Dimension<dim>::volume(radius) / fraction, 1.0 / dim) + 2.4 * radius;
  }

  /// kinetic + strain + dissipated - work done = its initial value, so this
  /// difference from the initial value is the error of the account.
  double balance(const EnergyAccount &e)
  {
    return e.kinetic + e.strain + e.slip + e.dashpot + e.damping - e.body_work - e.wall_work;
  }

  /// Total linear momentum sum m v, and the scale sum m |v| to judge it by.
  template <int dim>
  std::pair<Vector<dim>, double> linear_momentum(const ParticleStore<dim> &p)
  {
    Vector<dim> total = Vector<dim>::Zero();
    double      scale = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        total += p.mass[i] * p.velocity[i];
        scale += p.mass[i] * p.velocity[i].norm();
      }
    return {total, scale};
  }

  /// Angular momentum about the origin, sum (m x cross v + I w), and the scale
  /// sum (m |x| |v| + I |w|).
  template <int dim>
  std::pair<Rotation<dim>, double> angular_momentum(const ParticleStore<dim> &p)
  {
    Rotation<dim> total = Rotation<dim>::Zero();
    double        scale = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        total += p.mass[i] * Dimension<dim>::cross(p.position[i], p.velocity[i]) + p.inertia[i] * p.spin[i];
        scale += p.mass[i] * p.position[i].norm() * p.velocity[i].norm() + p.inertia[i] * p.spin[i].norm();
      }
    return {total, scale};
  }
} // namespace

// (a) An elastic, frictionless gas: 300 particles (radii 0.8 to 1.2 mm, solid
// fraction about 0.4 (2D) and 0.25 (3D)) with random velocities up to 1 m/s per
// component in a closed box of fixed walls (four segments in 2D, six facets in
// 3D); linear law, no damping, no gravity. Nothing dissipates and nothing
// works on the particles, so kinetic + strain energy must stay constant, up to
// the error of the central difference scheme: the kinetic energy is of the
// mid-step velocities and the strain of the full-step positions, which differ
// by O(omega dt) of the colliding pairs' energy during each contact, and a
// contact starting or ending between steps leaves a small residue. The contact
// stiffness gives a peak overlap of 5 % of R at 1 m/s; the step is 1/100 of the
// shortest collision (pi sqrt(m_c / k)).
// Measured over 6000 steps (about 8 (2D) and 10 (3D) collisions per
// particle): the largest |E - E0| / E0 at any step is 5.3e-4 (2D) and 4.0e-4
// (3D), fluctuating about 0 without a trend (it halves with the step); the
// bound is 1e-3 (0.1 %). The fixed walls do no work (exactly 0), and nothing
// slips against zero friction (exactly 0).
TYPED_TEST(Conservation, ElasticGasInAClosedBoxConservesEnergy)
{
  constexpr int     dim = TypeParam::value;
  const std::size_t n   = 300;
  const double      m_c = 0.5 * reference_mass<dim>();
  // Peak overlap u = v sqrt(m_c / k) = 0.05 R at v = 1 m/s.
  const double k = m_c * std::pow(1.0 / (0.05 * radius), 2);
  // Shortest collision: the smallest particles, m = 0.8^dim of the reference.
  const double            t_collision = pi * std::sqrt(std::pow(0.8, dim) * m_c / k);
  SimulationSettings<dim> s;
  s.time_step = t_collision / 100;
  Simulation<dim> sim(s);
  // Bodies of 2k in series: contacts (and walls) of k.
  sim.materials.push_back(linear_material(2 * k, 2 * k, 0.0, 0.0, density));
  const double side = box_side<dim>(n, dim == 2 ? 0.4 : 0.25);
  sim.walls         = box_walls<dim>(Vector<dim>::Zero(), Vector<dim>::Constant(side), 0);
  std::mt19937 rng(dim == 2 ? 17 : 23);
  ASSERT_TRUE(add_random_particles<dim>(sim, rng, n, Vector<dim>::Zero(), Vector<dim>::Constant(side), 1.0));
  sim.initialize();

  const EnergyAccount start = sim.energy();
  ASSERT_EQ(start.strain, 0.0);
  const double e0    = start.kinetic;
  double       worst = 0, contact_time = 0;
  for (int step = 0; step < 6000; ++step)
    {
      sim.step();
      const EnergyAccount e = sim.energy();
      worst                 = std::max(worst, std::abs(e.kinetic + e.strain - e0) / e0);
      contact_time += sim.n_touching() * sim.time_step();
    }
  const EnergyAccount e = sim.energy();
  // Many collisions: each lasts about pi sqrt(m_c / k) at the mean size, and
  // each involves two particles (a wall contact one).
  const double collisions_per_particle = 2 * contact_time / (pi * std::sqrt(m_c / k)) /
                                         static_cast<double>(n);
  EXPECT_GT(collisions_per_particle, 5.0);
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(e.wall_work, 0.0);
  // (The slip energy taken as the elastic energy above the Coulomb limit,
  // (|F_trial|^2 - (mu F_n)^2) / (2 k_s), counted k_s (v_t dt)^2 / 2 at every
  // step of every contact here: 21 % of E0 in 2D.)
  EXPECT_EQ(e.slip, 0.0);
  EXPECT_EQ(e.dashpot, 0.0);
  EXPECT_EQ(e.damping, 0.0);
  EXPECT_EQ(e.body_work, 0.0);
}

// (b) Free particles (no walls, no gravity) colliding with friction 0.5 and
// normal and shear dashpots at 30 % of critical: every contact force acts
// equally and oppositely on its two particles at one contact point, so
// sum m v and sum (m x cross v + I w) about the origin are conserved. In the
// central difference scheme both are conserved exactly (up to rounding) by
// the discrete step: x_{n+1} cross v_{n+1/2} = x_n cross v_{n+1/2}, and the
// kick adds dt sum (x cross F + M) = 0. (Local and viscous damping act on the
// absolute velocities and would not conserve momentum: they are off.)
// 200 particles in a cloud centred off the origin, with random velocities and
// spins plus a converging part -(x - centre) / 0.01 s, so that they collide.
// Measured, the largest over 2000 steps: |P - P0| / sum m|v| = 4e-16 (2D) and
// 2.5e-16 (3D), |L - L0| / sum (m|x||v| + I|w|) = 1.3e-15 (2D) and 2.2e-15
// (3D), rounding; bounds 1e-12.
TYPED_TEST(Conservation, FreeParticlesConserveLinearAndAngularMomentum)
{
  constexpr int           dim = TypeParam::value;
  const std::size_t       n   = 200;
  const double            m_c = 0.5 * reference_mass<dim>();
  const double            k   = m_c * std::pow(1.0 / (0.05 * radius), 2);
  SimulationSettings<dim> s;
  s.time_step = pi * std::sqrt(std::pow(0.8, dim) * m_c / k) / 50;
  Simulation<dim> sim(s);
  sim.materials.push_back(linear_material(2 * k, 2 * k, 0.5, 0.3, density));
  const double side        = box_side<dim>(n, 0.25);
  Vector<dim>  lower       = Vector<dim>::Constant(0.02);
  lower[0]                 = -0.05;
  const Vector<dim> upper  = lower + Vector<dim>::Constant(side);
  const Vector<dim> centre = 0.5 * (lower + upper);
  std::mt19937      rng(dim == 2 ? 5 : 6);
  ASSERT_TRUE(add_random_particles<dim>(sim, rng, n, lower, upper, 0.3));
  std::uniform_real_distribution<double> spin(-300.0, 300.0);
  for (std::size_t i = 0; i < n; ++i)
    {
      sim.particles.velocity[i] -= (sim.particles.position[i] - centre) / 0.01;
      for (int r = 0; r < n_rotations<dim>; ++r)
        sim.particles.spin[i][r] = spin(rng);
    }
  sim.initialize();

  const auto [p0, p_scale] = linear_momentum(sim.particles);
  const auto [l0, l_scale] = angular_momentum(sim.particles);
  double worst_p = 0, worst_l = 0;
  for (int step = 0; step < 2000; ++step)
    {
      sim.step();
      worst_p = std::max(worst_p, (linear_momentum(sim.particles).first - p0).norm() / p_scale);
      worst_l = std::max(worst_l, (angular_momentum(sim.particles).first - l0).norm() / l_scale);
    }
  // They did collide, slip and dissipate.
  const EnergyAccount e = sim.energy();
  EXPECT_GT(e.slip, 0.0);
  EXPECT_GT(e.dashpot, 0.0);
  EXPECT_GT(sim.n_touching(), n / 10);
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_LT(worst_l, 1e-12);
}

/// Run `steps` steps; the largest |change| of the energy account at any step.
template <int dim>
double largest_balance_error(Simulation<dim> &sim, const int steps)
{
  const double e0    = balance(sim.energy());
  double       worst = 0;
  for (int step = 0; step < steps; ++step)
    {
      sim.step();
      worst = std::max(worst, std::abs(balance(sim.energy()) - e0));
    }
  return worst;
}

// (c) The energy account of a settling pile with everything on: gravity,
// friction 0.5, contact dashpots at 10 % of critical and PFC local damping
// alpha = 0.2. 200 particles start at rest, at random in the lower half of a
// box (floor and side walls, open top; solid fraction 0.3 there), fall and
// settle. The account
//   kinetic + strain + slip + dashpot + damping - body_work - wall_work
// must stay at its initial value (the initial kinetic energy, 0). What is
// left is the time discretisation: the kinetic energy is of the mid-step
// velocities, the works of the full-step positions (a boundary term of order
// m g v dt, which vanishes at rest), and the dashpots dissipate c v^2 dt with
// the velocity of the start of the step (first order in dt overall: halving
// the step halves it). Measured over 3000 steps (0.1 s; the particles fall and
// come to rest, dissipating 12-18 % by slip, 25-27 % by dashpots and 57-61 % by
// local damping): the largest |error| at any step is 5.0e-3 (2D) and 4.5e-3
// (3D) of the total body work; the bound is 1 %. (The former slip energy, the
// elastic energy above the Coulomb limit, made it 6 % (2D) and 10 % (3D);
// damping power taken with the start-of-step velocity, 0.9 % and 0.8 %.)
namespace
{
  /// The settling pile of the test below with contact law `law` and material
  /// `material` (its stiffness scaled by k): the largest balance error over
  /// 3000 steps, relative to the body work, and the final account.
  template <int dim>
  std::pair<double, EnergyAccount> settling_pile(const std::string &law, const Material &material)
  {
    const std::size_t n = 200;
    const double      m = reference_mass<dim>();
    // The weight alone compresses a contact by 0.1 % of R.
    const double            k = m * g / (1e-3 * radius);
    SimulationSettings<dim> s;
    s.contact_law      = law;
    s.gravity[up<dim>] = -g;
    s.local_damping    = 0.2;
    s.time_step        = 0.1 * std::sqrt(m / k);
    Simulation<dim> sim(s);
    sim.materials.push_back(material);
    sim.materials[0].contact.set("normal stiffness", 2 * k);
    sim.materials[0].contact.set("shear stiffness", 2 * k);
    const double side  = box_side<dim>(n, 0.15);
    Vector<dim>  upper = Vector<dim>::Constant(side);
    sim.walls          = box_walls<dim>(Vector<dim>::Zero(), upper, 0, {"upper " + std::to_string(up<dim>)});
    upper[up<dim>]     = 0.5 * side;
    std::mt19937 rng(dim == 2 ? 41 : 43);
    EXPECT_TRUE(add_random_particles<dim>(sim, rng, n, Vector<dim>::Zero(), upper, 0.0));
    sim.initialize();
    const double worst = largest_balance_error(sim, 3000);
    const auto   e     = sim.energy();
    return {worst / e.body_work, e};
  }
} // namespace

TYPED_TEST(Conservation, SettlingPileBalancesItsEnergyAccount)
{
  constexpr int dim     = TypeParam::value;
  const auto [worst, e] = settling_pile<dim>("linear", linear_material(1, 1, 0.5, 0.1, density));
  // Every term took part.
  EXPECT_GT(e.body_work, 0.0);
  EXPECT_GT(e.slip, 0.0);
  EXPECT_GT(e.dashpot, 0.0);
  EXPECT_GT(e.damping, 0.0);
  EXPECT_GT(e.strain, 0.0);
  // The fixed walls do no work.
  EXPECT_EQ(e.wall_work, 0.0);
  EXPECT_LT(worst, 1e-2);
}

// The same pile with rolling resistance (rrlinear, mu_r = 0.2): the rolling
// springs store and their slip dissipates energy, counted like the shear
// springs' (trapezoidal work of the moment), and the account balances to the
// same bound.
TYPED_TEST(Conservation, SettlingPileWithRollingResistanceBalancesItsEnergyAccount)
{
  constexpr int dim     = TypeParam::value;
  Material      rolling = linear_material(1, 1, 0.5, 0.1, density);
  rolling.contact.set("rolling friction", 0.2);
  rolling.contact.fill_defaults(RollingLinearLaw::entries());
  const auto [worst, e] = settling_pile<dim>("rrlinear", rolling);
  const auto linear     = settling_pile<dim>("linear", linear_material(1, 1, 0.5, 0.1, density));
  EXPECT_GT(e.slip, 0.0);
  EXPECT_NE(e.slip, linear.second.slip); // the rolling part took part
  EXPECT_LT(worst, 1e-2);
}

// (d) A moving wall does work: the same kind of assembly, without gravity and
// at rest, in a closed box whose wall at x = side moves inwards and pushes the
// particles (friction 0.5, dashpots at 10 %, local damping 0.2).
// The wall's work on the particles is positive, and the account
//   kinetic + strain + slip + dashpot + damping - wall_work
// stays at its initial value (0). Measured over 3000 steps (the wall moves a
// third of the box at constant speed, 0.18 (2D) and 0.06 (3D) m/s): the
// largest |error| at any step is 2.9e-3 (2D) and 3.1e-3 (3D) of the total
// wall work; the bound is 1 %.
TYPED_TEST(Conservation, MovingWallWorkEntersTheEnergyAccount)
{
  constexpr int           dim = TypeParam::value;
  const std::size_t       n   = 200;
  const double            m   = reference_mass<dim>();
  const double            k   = m * g / (1e-3 * radius);
  SimulationSettings<dim> s;
  s.local_damping = 0.2;
  s.time_step     = 0.1 * std::sqrt(m / k);
  Simulation<dim> sim(s);
  sim.materials.push_back(linear_material(2 * k, 2 * k, 0.5, 0.1, density));
  const double side = box_side<dim>(n, 0.25);
  sim.walls         = box_walls<dim>(Vector<dim>::Zero(), Vector<dim>::Constant(side), 0);
  std::mt19937 rng(dim == 2 ? 3 : 4);
  ASSERT_TRUE(add_random_particles<dim>(sim, rng, n, Vector<dim>::Zero(), Vector<dim>::Constant(side), 0.0));
  // Speed: a third of the box in 3000 steps.
  const double speed  = side / 3 / (3000 * s.time_step);
  Wall<dim>   &piston = sim.walls[sim.wall_index("upper 0")];
  piston.velocity[0]  = -speed;
  sim.initialize();

  double              worst = largest_balance_error(sim, 3000);
  const EnergyAccount e     = sim.energy();
  worst /= e.wall_work;
  EXPECT_GT(e.wall_work, 0.0);
  EXPECT_EQ(e.body_work, 0.0);
  EXPECT_GT(e.slip + e.dashpot + e.damping, 0.0);
  // The piston pushed: it moved and carries a load against its motion.
  EXPECT_NEAR(piston.displacement[0], -side / 3, 1e-9 * side);
  EXPECT_GT(piston.force[0], 0.0);
  EXPECT_LT(worst, 1e-2);
}
