// Agglomerates: grains replaced by bonded clusters of pebbles
// (dem/generate/agglomerate.h) and their fragments
// (dem/measure/agglomerate_fragments.h; docs/breakage.md).
#include <dem/generate/agglomerate.h>
#include <dem/measure/agglomerate_fragments.h>
#include <dem/measure/breakage_monitor.h>
#include <dem/simulation.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class Agglomerate : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(Agglomerate, Dimensions);

  constexpr double density = 2600;

  /// A row of touching grains of radii 1.0, 1.2, 0.8 ... mm along x, ids from 1.
  template <int dim>
  ParticleStore<dim> touching_grains(const int n)
  {
    ParticleStore<dim> g;
    double             x = 0;
    for (int k = 0; k < n; ++k)
      {
        const double r = 1e-3 * (1.0 + 0.2 * ((k % 3) - 1));
        x += r;
        g.add(Vector<dim>(x * Vector<dim>::Unit(0)), r, density, 0, static_cast<std::uint64_t>(k + 1));
        x += r;
      }
    return g;
  }

  ParallelBondParameters weak_bonds()
  {
    ParallelBondParameters b;
    b.effective_modulus = 1e8;
    b.stiffness_ratio   = 2;
    b.tensile_strength  = {2e5, 4e4};
    b.cohesion          = {4e5, 8e4};
    b.seed              = 11;
    return b;
  }
} // namespace

// The pebbles of each grain have the grain's mass (1e-12 relative), lie
// inside it, and the agglomerates' masses are the grains'; a pebble knows its
// grain. With no radius variation, k = 5 gives 19 pebbles (the centre and
// three rings) in 2D.
TYPED_TEST(Agglomerate, KeepsTheMassAndLiesInsideTheGrain)
{
  constexpr int dim    = TypeParam::value;
  const auto    grains = touching_grains<dim>(6);
  for (const double variation : {0.0, 0.1})
    {
      AgglomerateParameters a;
      a.pebbles_per_diameter = dim == 2 ? 5 : 4;
      a.radius_variation     = variation;
      a.seed                 = 3;
      AgglomerateMap map;
      const auto     pebbles = build_agglomerates(grains, a, map);
      ASSERT_EQ(map.n_agglomerates(), grains.size());
      std::vector<double>      mass(grains.size(), 0.0);
      std::vector<std::size_t> count(grains.size(), 0);
      for (std::size_t i = 0; i < pebbles.size(); ++i)
        {
          const auto agg = map.of(pebbles.id[i]);
          ASSERT_LT(agg, grains.size());
          EXPECT_EQ(map.grain_id[agg], grains.id[agg]); // grains were added in id order
          mass[agg] += pebbles.mass[i];
          ++count[agg];
          const double R = grains.radius[agg];
          EXPECT_LE((pebbles.position[i] - grains.position[agg]).norm() + pebbles.radius[i], R * (1 + 1e-12));
          EXPECT_LE(pebbles.radius[i], R / a.pebbles_per_diameter * (1 + 1e-15));
          EXPECT_GE(pebbles.radius[i], R / a.pebbles_per_diameter * (1 - variation) * (1 - 1e-15));
          EXPECT_EQ(pebbles.material[i], grains.material[agg]);
        }
      for (std::size_t g = 0; g < grains.size(); ++g)
        {
          EXPECT_NEAR(mass[g], grains.mass[g], 1e-12 * grains.mass[g]);
          EXPECT_NEAR(map.grain_mass[g], grains.mass[g], 0.0);
          if (dim == 2)
            EXPECT_EQ(count[g], 19u);
          else
            EXPECT_GE(count[g], 13u); // FCC: the centre and its 12 neighbours at least
        }
      // The same seed, the same agglomerates.
      AgglomerateMap again;
      EXPECT_EQ(build_agglomerates(grains, a, again).position, pebbles.position);
    }
}

// Bonds join touching pebbles of one agglomerate only (touching grains: the
// outer pebbles of two neighbours touch too); each agglomerate is one fragment
// of all its pebbles while the bonds are intact, and the monitor reads no
// breakage then.
TYPED_TEST(Agglomerate, BondsStayWithinAnAgglomerate)
{
  constexpr int         dim    = TypeParam::value;
  const auto            grains = touching_grains<dim>(5);
  AgglomerateParameters a;
  a.pebbles_per_diameter = 3;
  a.radius_variation     = 0.05;
  AgglomerateMap  map;
  Simulation<dim> sim;
  sim.materials = {linear_material(1e6, 1e6, 0.5, 0.0, density)};
  sim.particles = build_agglomerates(grains, a, map);
  sim.initialize();
  // A wide gap tolerance (that of delta = 0.45, 1.64 of the smaller radius):
  // pebbles of neighbouring grains within it exist.
  const double wide = 0.45, tolerance = 2 * wide / (1 - wide);
  std::size_t  across = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    for (std::size_t j = i + 1; j < sim.particles.size(); ++j)
      if (map.of(sim.particles.id[i]) != map.of(sim.particles.id[j]) &&
          (sim.particles.position[i] - sim.particles.position[j]).norm() - sim.particles.radius[i] -
                  sim.particles.radius[j] <=
              tolerance * std::min(sim.particles.radius[i], sim.particles.radius[j]))
        ++across;
  EXPECT_GT(across, 0u);
  const std::size_t n_bonds = install_agglomerate_bonds(sim, map, weak_bonds(), wide);
  EXPECT_GT(n_bonds, sim.particles.size()); // hexagonal: 12 bonds per 7 pebbles
  for (std::size_t b = 0; b < sim.bonds().size(); ++b)
    EXPECT_EQ(map.of(sim.bonds().id_i[b]), map.of(sim.bonds().id_j[b])) << "bond " << b;
  const auto fragments = agglomerate_fragments(sim, map);
  ASSERT_EQ(fragments.size(), grains.size());
  EXPECT_EQ(n_split_agglomerates(fragments), 0u);
  BreakageMonitor<dim> monitor(
      whole_agglomerate_gradation(sim.particles, map),
      [&map](const Simulation<dim> &s) { return fragment_gradation<dim>(agglomerate_fragments(s, map)); },
      0.1e-3, 0.074e-3);
  const auto state = monitor.measure(sim);
  EXPECT_EQ(state.broken_bond_fraction, 0.0);
  EXPECT_NEAR(state.relative_breakage, 0.0, 1e-14);
  EXPECT_NEAR(state.breakage_index, 0.0, 1e-14);
}

// One agglomerate squeezed between two platens: bonds break, it splits into
// fragments whose areas (volumes) add up to the pebbles' and whose masses add
// up to the grain's; Br and B grow from 0.
TYPED_TEST(Agglomerate, CrushedBetweenTwoWallsItBreaksIntoFragments)
{
  constexpr int      dim = TypeParam::value;
  const double       R   = 1e-3;
  ParticleStore<dim> grain;
  grain.add(Vector<dim>::Zero(), R, density, 0, 7);
  AgglomerateParameters a;
  a.pebbles_per_diameter = dim == 2 ? 5 : 4;
  a.radius_variation     = 0.05;
  AgglomerateMap          map;
  SimulationSettings<dim> s;
  s.local_damping = 0.7;
  Simulation<dim> sim(s);
  sim.materials        = {linear_material(1e6, 1e6, 0.5, 0.0, density),
                          linear_material(1e6, 1e6, 0.0, 0.0, density)};
  sim.particles        = build_agglomerates(grain, a, map);
  double pebble_volume = 0, pebble_mass = 0;
  double top = -1, bottom = 1;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    {
      pebble_volume += Dimension<dim>::volume(sim.particles.radius[i]);
      pebble_mass += sim.particles.mass[i];
      top    = std::max(top, sim.particles.position[i][1] + sim.particles.radius[i]);
      bottom = std::min(bottom, sim.particles.position[i][1] - sim.particles.radius[i]);
    }
  // Platens (y) just touching the agglomerate's top and bottom pebbles.
  const Vector<dim> lower = Vector<dim>::Constant(-2 * R), upper = Vector<dim>::Constant(2 * R);
  Vector<dim>       lo = lower, hi = upper;
  lo[1]     = bottom;
  hi[1]     = top;
  sim.walls = box_walls<dim>(lo, hi, 1,
                             dim == 2 ? std::vector<std::string>{"lower 0", "upper 0"}
                                      : std::vector<std::string>{"lower 0", "upper 0", "lower 2", "upper 2"});
  ASSERT_EQ(sim.walls.size(), 2u);
  sim.initialize();
  install_agglomerate_bonds(sim, map, weak_bonds(), a.radius_variation);
  const std::size_t    n_bonds = sim.bonds().size();
  BreakageMonitor<dim> monitor(
      whole_agglomerate_gradation(sim.particles, map),
      [&map](const Simulation<dim> &x) { return fragment_gradation<dim>(agglomerate_fragments(x, map)); },
      0.2e-3, 0.074e-3);
  sim.walls[0].velocity[1] = 0.05;
  sim.walls[1].velocity[1] = -0.05;
  double br_before         = 0;
  while (sim.walls[1].centre[1] - sim.walls[0].centre[1] > 0.6 * (top - bottom))
    {
      sim.run(200);
      const auto state = monitor.measure(sim);
      EXPECT_GE(state.relative_breakage, br_before - 1e-12);
      br_before = state.relative_breakage;
    }
  const auto state = monitor.measure(sim);
  EXPECT_GT(state.broken_bond_fraction, 0.0);
  EXPECT_EQ(sim.bonds().size(), n_bonds);
  EXPECT_GT(state.relative_breakage, 0.0);
  EXPECT_GT(state.breakage_index, 0.0);
  EXPECT_LE(state.relative_breakage, 1.0);
  const auto fragments = agglomerate_fragments(sim, map);
  EXPECT_GE(fragments.size(), 2u);
  EXPECT_EQ(n_split_agglomerates(fragments), 1u);
  double      volume = 0, mass = 0;
  std::size_t n = 0;
  for (const auto &f : fragments)
    {
      volume += f.volume;
      mass += f.mass;
      n += f.n_pebbles;
    }
  EXPECT_EQ(n, sim.particles.size());
  EXPECT_NEAR(volume, pebble_volume, 1e-12 * pebble_volume);
  EXPECT_NEAR(mass, grain.mass[0], 1e-12 * grain.mass[0]);
  EXPECT_NEAR(pebble_mass, grain.mass[0], 1e-12 * grain.mass[0]);
}

// Out-of-range parameters are refused.
TEST(Agglomerate2D, BadParametersAreRefused)
{
  const auto            grains = touching_grains<2>(1);
  AgglomerateMap        map;
  AgglomerateParameters a;
  a.pebbles_per_diameter = 1.5;
  EXPECT_THROW(build_agglomerates(grains, a, map), std::invalid_argument);
  a.pebbles_per_diameter = 4;
  a.radius_variation     = 0.5;
  EXPECT_THROW(build_agglomerates(grains, a, map), std::invalid_argument);
}
