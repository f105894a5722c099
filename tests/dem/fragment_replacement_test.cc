// Crushed grains replaced by fragments (Simulation::replace_by_fragments,
// dem/crushing/): the fragment patterns, conservation of mass and momentum,
// no energy gained in a prestressed packing, the failure criterion, and
// results that do not depend on the thread count. In 2D and 3D.
#include <dem/crushing/crushing_criterion.h>
#include <dem/crushing/fragment_pattern.h>
#include <dem/measure/breakage_monitor.h>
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
  class FragmentReplacement : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(FragmentReplacement, Dimensions);

  constexpr double radius    = 1e-3;
  constexpr double stiffness = 1e6;
  /// Overlap of every contact in the prestressed lattice [m].
  constexpr double overlap = 1e-3 * radius;
  /// The force of each contact of the lattice: the grains' (and walls')
  /// springs act in series, k = stiffness / 2 [N].
  constexpr double contact_force = 0.5 * stiffness * overlap;

  /// Angular momentum about the origin (2D: scalar; 3D: vector).
  template <int dim>
  Rotation<dim> angular_momentum(const ParticleStore<dim> &p)
  {
    Rotation<dim> l = Rotation<dim>::Zero();
    for (std::size_t i = 0; i < p.size(); ++i)
      l += Dimension<dim>::cross(p.position[i], Vector<dim>(p.mass[i] * p.velocity[i])) +
           p.inertia[i] * p.spin[i];
    return l;
  }

  template <int dim>
  double kinetic_energy(const ParticleStore<dim> &p)
  {
    double e = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      e += 0.5 * p.mass[i] * p.velocity[i].squaredNorm() + 0.5 * p.inertia[i] * p.spin[i].squaredNorm();
    return e;
  }

  /**
   * A square (2D, 16 x 16) or cubic (3D, 6 x 6 x 6) lattice of equal grains at
   * rest in a fixed box, every contact (grain-grain and grain-wall) overlapping
   * by `overlap`: in equilibrium, with stored elastic energy. Linear law,
   * friction 0.5, no damping.
   */
  template <int dim>
  Simulation<dim> prestressed_lattice(const double local_damping = 0.0)
  {
    SimulationSettings<dim> s;
    s.local_damping = local_damping;
    Simulation<dim> sim(s);
    sim.materials.push_back(linear_material(stiffness, stiffness, 0.5));
    const int     n_side  = dim == 2 ? 16 : 6;
    const double  spacing = 2 * radius - overlap;
    std::uint64_t id      = 1;
    for (const auto &x : lattice_sites<dim>(n_side, radius - overlap, spacing))
      sim.particles.add(x, radius, 2630, 0, id++);
    const double upper = 2 * (radius - overlap) + (n_side - 1) * spacing;
    sim.walls          = box_walls<dim>(Vector<dim>::Zero(), Vector<dim>::Constant(upper), 0);
    sim.initialize();
    return sim;
  }

  /// The index of the particle of id `id`.
  template <int dim>
  std::size_t index_of(const ParticleStore<dim> &p, const std::uint64_t id)
  {
    return std::size_t(std::find(p.id.begin(), p.id.end(), id) - p.id.begin());
  }
} // namespace

TYPED_TEST(FragmentReplacement, PatternsLieInsideTheParentWithoutOverlap)
{
  constexpr int     dim  = TypeParam::value;
  const Vector<dim> axis = Vector<dim>::Ones();
  for (const unsigned int n : fragment_counts<dim>())
    {
      const auto  p   = fragment_pattern<dim>(n, axis);
      Vector<dim> sum = Vector<dim>::Zero();
      ASSERT_EQ(p.offsets.size(), n);
      for (unsigned int a = 0; a < n; ++a)
        {
          sum += p.offsets[a];
          EXPECT_NEAR(p.offsets[a].norm() + p.radius, 1.0, 1e-14);
          for (unsigned int b = a + 1; b < n; ++b)
            EXPECT_NEAR((p.offsets[a] - p.offsets[b]).norm(), 2 * p.radius, 1e-14);
        }
      EXPECT_LT(sum.norm(), 1e-15);
      // The first fragment along the axis.
      EXPECT_NEAR(p.offsets[0].normalized().dot(axis.normalized()), 1.0, 1e-14);
    }
  EXPECT_THROW(fragment_pattern<dim>(5, axis), std::invalid_argument);
}

TYPED_TEST(FragmentReplacement, ConservesMassAndMomentum)
{
  constexpr int dim = TypeParam::value;
  // Twelve grains apart (no contact) with random velocities and spins.
  auto make = [] {
    Simulation<dim> sim;
    sim.materials.push_back(linear_material(stiffness, stiffness, 0.5));
    std::mt19937                           rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 12; ++k)
      {
        Vector<dim> x = Vector<dim>::Zero();
        x[0]          = 10 * radius * k;
        const auto i  = sim.particles.add(x, radius * (1 + 0.1 * k), 2630, 0, 100 + k);
        for (int d = 0; d < dim; ++d)
          sim.particles.velocity[i][d] = u(rng);
        for (int d = 0; d < n_rotations<dim>; ++d)
          sim.particles.spin[i][d] = 300 * u(rng);
      }
    sim.initialize();
    return sim;
  };
  const auto sim = make();
  for (const unsigned int n : fragment_counts<dim>())
    {
      auto              s        = make();
      const double      mass     = s.total_mass();
      const Vector<dim> momentum = s.linear_momentum();
      const double      energy   = kinetic_energy(s.particles);
      // Parents 2, 5 and 9 (local indices), each with its own axis.
      const std::vector<std::size_t> parents = {9, 2, 5};
      std::vector<Vector<dim>>       axes;
      std::vector<double>            parent_mass;
      for (const auto p : parents)
        {
          axes.push_back(Vector<dim>::Ones() + Vector<dim>::UnitX() * double(p));
          parent_mass.push_back(s.particles.mass[p]);
        }
      // The angular momentum of parent 2 about its centre: the fragments keep
      // the fraction (sum I_k + m_k |d_k|^2) / I_parent.
      const double ip  = s.particles.inertia[2];
      const auto   x2  = s.particles.position[2];
      const auto   w2  = s.particles.spin[2];
      const auto   id2 = s.particles.id[2];
      const double dt  = s.time_step();
      EXPECT_EQ(s.replace_by_fragments(parents, n, axes), 3 * n);
      // Lighter fragments, same stiffness: a shorter automatic step at once.
      EXPECT_LT(s.time_step(), dt);
      ASSERT_EQ(s.particles.size(), 12 - 3 + 3 * n);
      EXPECT_NEAR(s.total_mass(), mass, 1e-15 * mass);
      EXPECT_LT((s.linear_momentum() - momentum).norm(), 1e-14 * momentum.norm());
      EXPECT_LE(kinetic_energy(s.particles), energy * (1 + 1e-14));
      // The fragments come last, parents by id (2, 5, 9), with new ids.
      const std::size_t first            = 12 - 3;
      double            fragment_mass    = 0;
      Rotation<dim>     l                = Rotation<dim>::Zero();
      double            fraction_inertia = 0;
      for (unsigned int f = 0; f < n; ++f)
        {
          const std::size_t q = first + f;
          fragment_mass += s.particles.mass[q];
          EXPECT_GT(s.particles.id[q], 111u);
          const Vector<dim> d = s.particles.position[q] - x2;
          EXPECT_LE(d.norm() + s.particles.radius[q], sim.particles.radius[2] * (1 + 1e-14));
          l += Dimension<dim>::cross(d, Vector<dim>(s.particles.mass[q] * s.particles.velocity[q])) +
               s.particles.inertia[q] * s.particles.spin[q];
          fraction_inertia += s.particles.inertia[q] + s.particles.mass[q] * d.squaredNorm();
        }
      EXPECT_EQ(fragment_mass, parent_mass[1]); // exactly: the fragments' masses sum in order
      EXPECT_EQ(index_of(s.particles, id2), s.particles.size()); // the parent is gone
      if constexpr (dim == 2)
        {
          EXPECT_NEAR(l[0], fraction_inertia * w2[0], 1e-12 * std::abs(ip * w2[0]));
          if (n == 2)
            {
              EXPECT_NEAR(fraction_inertia / ip, 0.75, 1e-12);
            }
        }
      // An index twice or out of range is refused.
      EXPECT_THROW(s.replace_by_fragments({0, 0}, n), std::invalid_argument);
      EXPECT_THROW(s.replace_by_fragments({s.particles.size()}, n), std::invalid_argument);
    }
}

/// A contact between two grains that stay keeps its shear force when another
/// grain is replaced; the fragments start without history.
TYPED_TEST(FragmentReplacement, OtherContactsKeepTheirShearHistory)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  sim.materials.push_back(linear_material(stiffness, stiffness, 0.5));
  // A pair pressed together and sliding past each other (the shear spring
  // below the slip limit), and a lone grain far away.
  Vector<dim> x = Vector<dim>::Zero();
  sim.particles.add(x, radius, 2630, 0, 1);
  x[0] = 2 * radius - 0.01 * radius;
  sim.particles.add(x, radius, 2630, 0, 2);
  x[0] = 20 * radius;
  sim.particles.add(x, radius, 2630, 0, 3);
  sim.particles.velocity[0][1] = 1e-3;
  sim.particles.velocity[1][1] = -1e-3;
  // Held along x, so that the pair stays pressed.
  sim.particles.fixity[0] = sim.particles.fixity[1] = fixity::translation(0);
  sim.initialize();
  sim.run(3);
  const auto shear = [&] {
    const auto &p = sim.particles;
    const auto  k = sim.contacts().find(std::uint32_t(index_of(p, 1)), std::uint32_t(index_of(p, 2)));
    EXPECT_LT(k, sim.contacts().size());
    // The shear force on the grain of id 1.
    return Vector<dim>(sim.contacts().pairs.row_of[k] == index_of(p, 1) ? sim.contacts().shear_force[k]
                                                                        : -sim.contacts().shear_force[k]);
  };
  const Vector<dim> before = shear();
  ASSERT_GT(before.norm(), 0.0);
  sim.replace_by_fragments({index_of(sim.particles, 3)}, 2);
  EXPECT_EQ(sim.particles.size(), 4u);
  EXPECT_EQ(shear(), before);
}

TYPED_TEST(FragmentReplacement, ParticleStressOfTheLattice)
{
  constexpr int dim = TypeParam::value;
  auto          sim = prestressed_lattice<dim>();
  sim.run(1);
  const auto stresses = particle_stresses(sim);
  const auto forces   = max_contact_forces(sim);
  const auto q        = characteristic_stresses(sim, CrushingCriterion::Measure::octahedral_shear);
  const auto c        = characteristic_stresses(sim, CrushingCriterion::Measure::max_contact_force);
  // Each grain: 2 dim contacts of force k delta / 2, branch R - delta/2:
  // sigma_aa = 2 (R - delta/2) k delta / V, compression positive, isotropic.
  const double f        = contact_force;
  const double expected = 2 * (radius - 0.5 * overlap) * f / Dimension<dim>::volume(radius);
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    {
      EXPECT_NEAR(forces[i], f, 1e-6 * f);
      EXPECT_NEAR(c[i], f / std::pow(2 * radius, dim - 1), 1e-6 * c[i]);
      for (int a = 0; a < dim; ++a)
        {
          EXPECT_NEAR(stresses[i](a, a), expected, 1e-6 * expected);
          for (int b = 0; b < dim; ++b)
            if (b != a)
              {
                EXPECT_NEAR(stresses[i](a, b), 0.0, 1e-9 * expected);
              }
        }
      EXPECT_NEAR(q[i], 0.0, 1e-6 * expected);
    }
}

TEST(CrushingCriterion, WeibullStrengthWithSizeEffect)
{
  CrushingCriterion c;
  c.strength           = 10e6;
  c.reference_diameter = 2e-3;
  EXPECT_EQ(grain_strength(c, 1e-3, 5), 10e6); // no modulus: sigma_0
  c.weibull_modulus = 3.3;
  // Same grain (id), twice the size: 2^(-3/m) times the strength.
  EXPECT_NEAR(grain_strength(c, 4e-3, 17) / grain_strength(c, 2e-3, 17), std::pow(2.0, -3 / 3.3), 1e-14);
  // 37 % (1/e) of the grains of size d_0 survive sigma_0; the median is
  // sigma_0 (ln 2)^(1/m).
  std::vector<double> s;
  for (std::uint64_t id = 0; id < 20000; ++id)
    s.push_back(grain_strength(c, 2e-3, id));
  const double survive = std::count_if(s.begin(), s.end(), [&](double x) { return x > 10e6; });
  EXPECT_NEAR(survive / s.size(), std::exp(-1.0), 0.01);
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  EXPECT_NEAR(s[s.size() / 2] / (10e6 * std::pow(std::log(2.0), 1 / 3.3)), 1.0, 0.01);
}

/**
 * Crushing about a tenth of the prestressed lattice's grains at once (those
 * whose Weibull strength is below the contact stress) releases elastic energy;
 * the run after it gains none: at every step of 2000 without damping, the
 * kinetic energy stays below the initial kinetic energy plus the elastic
 * energy released since, plus 1 % of the energy stored before, and the energy
 * account (kinetic + strain + dissipated) never exceeds its value before the
 * replacement by more than that 1 %.
 */
TYPED_TEST(FragmentReplacement, NoKineticEnergyGainedInAPrestressedPacking)
{
  constexpr int dim = TypeParam::value;
  auto          sim = prestressed_lattice<dim>();
  sim.run(5);
  const auto   before = sim.energy();
  const double stored = before.strain;
  ASSERT_GT(stored, 0);
  EXPECT_LT(before.kinetic, 1e-6 * stored); // at rest
  const double mass     = sim.total_mass();
  const auto   momentum = sim.linear_momentum();

  CrushingCriterion c;
  c.measure                  = CrushingCriterion::Measure::max_contact_force;
  c.strength                 = 1.5 * contact_force / std::pow(2 * radius, dim - 1);
  c.weibull_modulus          = 5;
  c.reference_diameter       = 2 * radius;
  c.seed                     = 3;
  const std::size_t n_before = sim.particles.size();
  const std::size_t crushed  = crush_particles(sim, c, 2);
  EXPECT_GT(crushed, n_before / 20);
  EXPECT_LT(crushed, n_before / 4);
  EXPECT_EQ(sim.particles.size(), n_before + crushed);
  EXPECT_NEAR(sim.total_mass(), mass, 1e-14 * mass);
  EXPECT_LT((sim.linear_momentum() - momentum).norm(), 1e-12 * mass);

  const auto total = [](const EnergyAccount &e) {
    return e.kinetic + e.strain + e.slip + e.dashpot + e.damping - e.body_work - e.wall_work;
  };
  double peak = 0;
  for (int s = 0; s < 2000; ++s)
    {
      sim.step();
      const auto e = sim.energy();
      peak         = std::max(peak, e.kinetic);
      ASSERT_LE(e.kinetic, before.kinetic + (stored - e.strain) + 0.01 * stored) << "step " << s;
      ASSERT_LE(total(e), total(before) + 0.01 * stored) << "step " << s;
    }
  EXPECT_GT(peak, 0.0); // something moved: the test tests something
  // Fragments do not crush again at once (a second pass of the criterion with
  // the fragments' own strengths runs without error).
  crush_particles(sim, c, 2);
}

/// The same replacement and run, on 1 and on 2 threads: the same bits.
TYPED_TEST(FragmentReplacement, SameResultOnOneAndTwoThreads)
{
  constexpr int dim = TypeParam::value;
  auto          run = [](const int n_threads) {
    ThreadCount threads(n_threads);
    auto        sim = prestressed_lattice<dim>(0.7);
    sim.run(5);
    CrushingCriterion c;
    c.strength           = 1.5 * contact_force / std::pow(2 * radius, dim - 1);
    c.weibull_modulus    = 5;
    c.reference_diameter = 2 * radius;
    c.seed               = 11;
    crush_particles(sim, c, dim == 2 ? 3 : 4);
    for (int s = 0; s < 300; ++s)
      {
        sim.step();
        if (s % 100 == 99)
          crush_particles(sim, c, 2);
      }
    return sim;
  };
  const auto a = run(1), b = run(2);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  EXPECT_GT(a.particles.size(), std::size_t(dim == 2 ? 256 : 216));
  for (std::size_t i = 0; i < a.particles.size(); ++i)
    {
      ASSERT_EQ(a.particles.id[i], b.particles.id[i]);
      EXPECT_EQ(a.particles.position[i], b.particles.position[i]) << "particle " << i;
      EXPECT_EQ(a.particles.velocity[i], b.particles.velocity[i]) << "particle " << i;
    }
  EXPECT_EQ(a.energy().strain, b.energy().strain);
}

/// Breakage measured while grains crush: zero at the start, then Br and B
/// grow with each round of crushing and stay in [0, 1]; the crushed grains'
/// bonds are dropped, not counted as broken.
TYPED_TEST(FragmentReplacement, BreakageGrowsAsGrainsCrush)
{
  constexpr int dim = TypeParam::value;
  auto          sim = prestressed_lattice<dim>(0.7);
  sim.install_parallel_bonds([] {
    ParallelBondParameters p;
    p.normal_stiffness = p.shear_stiffness = 1e8; // pb_kn A = 2e5 N/m in 2D
    p.tensile_strength.mean = p.cohesion.mean = 1e12;
    return p;
  }());
  sim.run(5);
  const BreakageMonitor<dim> monitor(sim, 0.02 * radius);
  const auto                 start = monitor.measure(sim);
  EXPECT_EQ(start.relative_breakage, 0.0);
  EXPECT_EQ(start.breakage_index, 0.0);
  EXPECT_EQ(start.broken_bond_fraction, 0.0);
  const std::size_t n_bonds = sim.bonds().size();
  EXPECT_GT(n_bonds, 0u);

  CrushingCriterion c;
  c.strength           = 1.5 * contact_force / std::pow(2 * radius, dim - 1);
  c.weibull_modulus    = 5;
  c.reference_diameter = 2 * radius;
  c.seed               = 5;
  double last_br = 0, last_b = 0;
  for (int round = 0; round < 3; ++round)
    {
      // Crush a fixed share of the grains by id each round, whatever their load.
      std::vector<std::size_t> chosen;
      for (std::size_t i = 0; i < sim.particles.size(); ++i)
        if (sim.particles.id[i] % 7 == std::uint64_t(round) && 2 * sim.particles.radius[i] > 0.5 * radius)
          chosen.push_back(i);
      sim.replace_by_fragments(chosen, 2);
      sim.run(20);
      const auto now = monitor.measure(sim);
      EXPECT_GT(now.relative_breakage, last_br);
      EXPECT_GT(now.breakage_index, last_b);
      EXPECT_LE(now.relative_breakage, 1.0);
      EXPECT_LE(now.breakage_index, 1.0);
      last_br = now.relative_breakage;
      last_b  = now.breakage_index;
    }
  EXPECT_LT(sim.bonds().size(), n_bonds);    // the parents' bonds went
  EXPECT_EQ(broken_bond_fraction(sim), 0.0); // none broke: they were dropped
}
