// Shares of mass and contact stiffness (Simulation::set_shares, a coupled
// model's overlap band): a uniform share changes neither the motion nor the
// time step and scales the energies, with damped contacts, friction, rolling
// resistance and walls; unequal shares weight each contact by their mean and
// keep momentum; checkpoints keep the shares and the external work.
#include <dem/simulation.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class Shares : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(Shares, Dimensions);

  constexpr double radius = 1e-3;

  /// A box of particles on a lattice (touching their neighbours a little)
  /// with random velocities, under gravity, in walls.
  template <int dim>
  void build(Simulation<dim> &sim, const std::string &law, const bool walls, const bool gravity,
             const double damping_ratio = 0.3)
  {
    SimulationSettings<dim> s;
    s.contact_law = law;
    if (gravity)
      s.gravity[dim - 1] = -9.81;
    const double k = 1e4;
    const double m = 2630 * Dimension<dim>::volume(radius);
    s.time_step    = 0.05 * std::sqrt(m / k);
    sim.set_settings(s);
    if (law == "hertz")
      sim.materials.push_back(hertz_material(1e8, 0.25, 0.5));
    else
      {
        Material mat = linear_material(k, 0.7 * k, 0.5, damping_ratio);
        if (law == "rrlinear")
          {
            mat.contact.set("rolling friction", 0.2);
            mat.contact.fill_defaults(RollingLinearLaw::entries());
          }
        sim.materials.push_back(mat);
      }
    const int                              n_side = dim == 2 ? 8 : 4;
    std::mt19937                           rng(11);
    std::uniform_real_distribution<double> speed(-0.05, 0.05);
    std::uint64_t                          id = 1;
    for (const auto &x : lattice_sites<dim>(n_side, 2 * radius, 1.98 * radius))
      {
        const double      r = radius * (0.97 + 0.01 * (id % 4));
        const std::size_t i = sim.particles.add(x, r, 2630, 0, id++);
        for (int d = 0; d < dim; ++d)
          sim.particles.velocity[i][d] = speed(rng);
      }
    if (walls)
      {
        const Vector<dim> upper = Vector<dim>::Constant((n_side + 2) * 2.0 * radius);
        for (auto &w : box_walls<dim>(Vector<dim>::Constant(0.5 * radius), upper, 0))
          sim.walls.push_back(w);
      }
  }

  template <int dim>
  double largest_difference(const Simulation<dim> &a, const Simulation<dim> &b)
  {
    double d = 0;
    for (std::size_t i = 0; i < a.particles.size(); ++i)
      d = std::max(d, (a.particles.position[i] - b.particles.position[i]).norm());
    return d;
  }
} // namespace

TYPED_TEST(Shares, UniformShareKeepsTheMotionAndScalesTheEnergies)
{
  constexpr int dim = TypeParam::value;
  for (const std::string law : {"linear", "hertz", "rrlinear"})
    {
      Simulation<dim> whole, third;
      build(whole, law, true, true);
      build(third, law, true, true);
      third.set_shares(std::vector<double>(third.particles.size(), 0.3));
      whole.initialize();
      third.initialize();
      const double e_whole = whole.kinetic_energy();
      EXPECT_NEAR(third.kinetic_energy(), 0.3 * e_whole, 1e-14 * e_whole) << law;
      whole.run(400);
      third.run(400);
      ASSERT_GT(whole.n_touching(), 0u) << law;
      EXPECT_LT(largest_difference(whole, third), 1e-9 * radius) << law;
      const EnergyAccount a = whole.energy(), b = third.energy();
      EXPECT_NEAR(b.kinetic, 0.3 * a.kinetic, 1e-8 * a.kinetic) << law;
      EXPECT_NEAR(b.strain, 0.3 * a.strain, 1e-8 * a.strain) << law;
      EXPECT_GT(a.dashpot + a.slip, 0) << law;
      EXPECT_NEAR(b.dashpot + b.slip, 0.3 * (a.dashpot + a.slip), 1e-8 * (a.dashpot + a.slip)) << law;
      EXPECT_NEAR(b.wall_work, 0.3 * a.wall_work, 1e-8 * std::abs(a.wall_work) + 1e-20) << law;
    }
}

TYPED_TEST(Shares, UniformShareKeepsTheAutomaticTimeStep)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> whole, half;
  build(whole, "linear", true, false);
  build(half, "linear", true, false);
  auto s      = whole.settings();
  s.time_step = 0;
  whole.set_settings(s);
  half.set_settings(s);
  half.set_shares(std::vector<double>(half.particles.size(), 0.5));
  whole.initialize();
  half.initialize();
  whole.run(5);
  half.run(5);
  EXPECT_NEAR(half.time_step(), whole.time_step(), 1e-12 * whole.time_step());
}

TYPED_TEST(Shares, UnequalSharesWeightEachContactByTheirMeanAndKeepMomentum)
{
  constexpr int dim = TypeParam::value;
  // Undamped: the dashpot of a contact of unequal shares sees the mean of
  // its particles' whole masses only approximately.
  Simulation<dim> whole, shared;
  build(whole, "linear", false, false, 0.0);
  build(shared, "linear", false, false, 0.0);
  std::vector<double> shares(shared.particles.size());
  for (std::size_t i = 0; i < shares.size(); ++i)
    shares[i] = 0.05 + 0.9 * ((i * 7) % 10) / 9.0;
  shared.set_shares(shares);
  whole.initialize();
  shared.initialize();
  whole.run(1);
  shared.run(1);
  // One step from the same state: each pair's force is the mean share times
  // the whole contact's.
  std::size_t checked = 0;
  const auto &cw = whole.contacts(), &cs = shared.contacts();
  for (std::size_t k = 0; k < cw.pairs.n_pairs(); ++k)
    if (cw.touching[k])
      {
        const std::uint32_t i = cw.pairs.row_of[k], j = cw.pairs.column[k];
        const double        w = 0.5 * (shares[i] + shares[j]);
        EXPECT_LT((cs.force[k] - w * cw.force[k]).norm(), 1e-12 * cw.force[k].norm());
        ++checked;
      }
  EXPECT_GT(checked, 10u);
  const Vector<dim> p0 = shared.linear_momentum();
  shared.run(500);
  EXPECT_LT((shared.linear_momentum() - p0).norm(), 1e-13 * p0.norm() + 1e-20);
}

TYPED_TEST(Shares, CheckpointKeepsSharesAndExternalWork)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> a;
  build(a, "linear", true, true);
  std::vector<double> shares(a.particles.size());
  for (std::size_t i = 0; i < shares.size(); ++i)
    shares[i] = 0.1 + 0.8 * (i % 5) / 4.0;
  a.set_shares(shares);
  a.initialize();
  a.run(100);
  a.add_external_work(1.5e-7);
  const std::string file = ::testing::TempDir() + "/shares_checkpoint_" + std::to_string(dim) + ".bin";
  a.save_checkpoint(file);
  Simulation<dim> b;
  b.restore_checkpoint(file);
  std::remove(file.c_str());
  EXPECT_EQ(b.particles.share, a.particles.share);
  EXPECT_TRUE(b.particles.shared);
  EXPECT_EQ(b.energy().external_work, 1.5e-7);
  a.run(100);
  b.run(100);
  EXPECT_EQ(largest_difference(a, b), 0.0);
}

TYPED_TEST(Shares, BadSharesAreRefused)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  build(sim, "linear", false, false);
  const auto message = [&](const std::vector<double> &s) {
    try
      {
        sim.set_shares(s);
      }
    catch (const std::invalid_argument &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  EXPECT_NE(message({0.5}).find("one share per particle expected"), std::string::npos);
  std::vector<double> s(sim.particles.size(), 1.0);
  s[3] = 0;
  EXPECT_NE(message(s).find("the share of particle 3 is 0; it must lie in (0, 1]"), std::string::npos);
}
