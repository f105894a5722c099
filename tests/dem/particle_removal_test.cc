// Particles removed from a running model (Simulation::remove_particles, PFC's
// ball delete): the others keep their state, their contacts' shear history and
// their bonds; the removed ones' contacts and bonds go. In 2D and 3D.
#include <dem/simulation.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <map>
#include <utility>
#include <vector>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class ParticleRemoval : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(ParticleRemoval, Dimensions);

  constexpr double radius = 1e-3, stiffness = 1e6;

  /// A lattice of touching grains (8 per side) in a box under gravity, sheared
  /// a little (a velocity growing with height) so that its contacts carry shear
  /// forces, and the grains of the lower half joined by contact bonds.
  template <int dim>
  Simulation<dim> sheared_lattice()
  {
    SimulationSettings<dim> s;
    s.gravity[dim - 1] = -9.81;
    Simulation<dim> sim(s);
    sim.materials.push_back(linear_material(stiffness, stiffness, 0.5));
    const int     n_side = 8;
    const double  gap    = 2 * radius * (1 - 1e-4);
    std::uint64_t id     = 1;
    for (const auto &x : lattice_sites<dim>(n_side, radius, gap))
      {
        const auto i                 = sim.particles.add(x, radius, 2630, 0, id++);
        sim.particles.velocity[i][0] = 1e-3 * x[dim - 1] / radius;
      }
    sim.walls = box_walls<dim>(Vector<dim>::Zero(), Vector<dim>::Constant(n_side * 2 * radius), 0);
    sim.initialize();
    ContactBondParameters bond;
    bond.normal_strength.mean = bond.shear_strength.mean = 1e3;
    BondSelection<dim> lower;
    lower.gap_ratio = 0.01;
    lower.filter    = [](const ParticleStore<dim> &p, const std::size_t i) {
      return p.position[i][dim - 1] < 8 * radius;
    };
    sim.install_contact_bonds(bond, lower);
    sim.run(50);
    return sim;
  }

  /// The shear force of every touching pair contact, by the pair's ids.
  template <int dim>
  std::map<std::pair<std::uint64_t, std::uint64_t>, Vector<dim>> shear_by_ids(const Simulation<dim> &sim)
  {
    std::map<std::pair<std::uint64_t, std::uint64_t>, Vector<dim>> out;
    const auto                                                    &c = sim.contacts();
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c.touching[k])
        {
          std::uint64_t a = sim.particles.id[c.pairs.row_of[k]], b = sim.particles.id[c.pairs.column[k]];
          out[{std::min(a, b), std::max(a, b)}] = a < b ? c.shear_force[k] : Vector<dim>(-c.shear_force[k]);
        }
    return out;
  }
} // namespace

TYPED_TEST(ParticleRemoval, OthersKeepTheirStateHistoryAndBonds)
{
  constexpr int dim = TypeParam::value;
  auto          sim = sheared_lattice<dim>();
  // Remove the grains of the right half (x beyond the middle).
  std::vector<std::size_t>                                     doomed;
  std::vector<std::uint64_t>                                   doomed_ids;
  std::map<std::uint64_t, std::pair<Vector<dim>, Vector<dim>>> kept_state;
  double                                                       doomed_mass = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    if (sim.particles.position[i][0] > 8 * radius)
      {
        doomed.push_back(i);
        doomed_ids.push_back(sim.particles.id[i]);
        doomed_mass += sim.particles.mass[i];
      }
    else
      kept_state[sim.particles.id[i]] = {sim.particles.position[i], sim.particles.velocity[i]};
  ASSERT_FALSE(doomed.empty());
  const auto   shear_before    = shear_by_ids(sim);
  const double mass            = sim.total_mass();
  const auto   n_bonds         = sim.bonds().n_intact();
  std::size_t  bonds_of_doomed = 0;
  auto         is_doomed       = [&](const std::uint64_t id) {
    return std::find(doomed_ids.begin(), doomed_ids.end(), id) != doomed_ids.end();
  };
  for (std::size_t b = 0; b < sim.bonds().size(); ++b)
    bonds_of_doomed += is_doomed(sim.bonds().id_i[b]) || is_doomed(sim.bonds().id_j[b]);
  ASSERT_GT(bonds_of_doomed, 0u);

  EXPECT_NEAR(sim.remove_particles(doomed), doomed_mass, 1e-15 * doomed_mass);
  EXPECT_EQ(sim.particles.size(), kept_state.size());
  EXPECT_NEAR(sim.total_mass(), mass - doomed_mass, 1e-14 * mass);
  // The others as they were, to the bit.
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    {
      const auto it = kept_state.find(sim.particles.id[i]);
      ASSERT_NE(it, kept_state.end());
      EXPECT_EQ(sim.particles.position[i], it->second.first);
      EXPECT_EQ(sim.particles.velocity[i], it->second.second);
    }
  // The contacts between kept grains keep their shear force; none is left of a removed grain.
  const auto  shear_after = shear_by_ids(sim);
  std::size_t carried = 0, nonzero = 0;
  for (const auto &[pair, force] : shear_before)
    {
      if (is_doomed(pair.first) || is_doomed(pair.second))
        {
          EXPECT_EQ(shear_after.count(pair), 0u);
          continue;
        }
      ASSERT_EQ(shear_after.count(pair), 1u);
      EXPECT_EQ(shear_after.at(pair), force);
      ++carried;
      nonzero += force.norm() > 0;
    }
  EXPECT_GT(carried, 10u);
  EXPECT_GT(nonzero, 10u);
  // The bonds of the removed grains are gone, the others intact.
  EXPECT_EQ(sim.bonds().n_intact(), n_bonds - bonds_of_doomed);
  for (std::size_t b = 0; b < sim.bonds().size(); ++b)
    EXPECT_FALSE(is_doomed(sim.bonds().id_i[b]) || is_doomed(sim.bonds().id_j[b]));
  // The model goes on.
  sim.run(200);
  EXPECT_EQ(sim.particles.size(), kept_state.size());
}

TYPED_TEST(ParticleRemoval, BadIndicesAreRefused)
{
  constexpr int dim = TypeParam::value;
  auto          sim = sheared_lattice<dim>();
  const auto    n   = sim.particles.size();
  EXPECT_THROW(sim.remove_particles({n}), std::invalid_argument);
  EXPECT_THROW(sim.remove_particles({3, 3}), std::invalid_argument);
  EXPECT_EQ(sim.particles.size(), n);
  EXPECT_EQ(sim.remove_particles({}), 0.0);
  EXPECT_EQ(sim.particles.size(), n);
}
