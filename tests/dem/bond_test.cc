// Parallel bonds (PFC linearpbond) and contact bonds (PFC linearcbond) against
// closed forms, in 2D and 3D (DESIGN.md section 3; docs/bonds.md).
//
// Most tests hold both particles of a pair fixed (fixity::all) at imposed
// velocities and spins, so that the relative motion of every step is known
// exactly; the bond state is read from Simulation::bonds() after each step.
#include <dem/simulation.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <vector>

using namespace dem;
using namespace dem::testing;
namespace fs = std::filesystem;

namespace
{
  template <typename Dim>
  class Bond : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(Bond, Dimensions);

  constexpr double radius  = 1e-3;
  constexpr double density = 2630;
  constexpr double dt      = 1e-6;

  /// The bond's cross-section, written out (not through dem::Dimension).
  template <int dim>
  double area(const double r)
  {
    return dim == 2 ? 2 * r : pi * r * r;
  }
  template <int dim>
  double inertia(const double r)
  {
    return dim == 2 ? 2 * r * r * r / 3 : pi * r * r * r * r / 4;
  }
  double polar_inertia(const double r) { return pi * r * r * r * r / 2; }

  /// Pairs within a gap of 1e-3 R whose particles are both left (or both
  /// right) of x = middle.
  template <int dim>
  BondSelection<dim> half_of(const double middle, const bool left)
  {
    BondSelection<dim> sel;
    sel.gap_ratio = 1e-3;
    sel.filter    = [middle, left](const ParticleStore<dim> &p, const std::size_t i) {
      return (p.position[i][0] < middle) == left;
    };
    return sel;
  }

  /**
   * Two particles of radius R, ids 1 and 2, particle 2 at x = 2R + gap on the
   * x axis (so the bond normal is e_x), both held (fixity::all), a fixed time
   * step dt. Contacts: bodies of k = 2e6 / 1e6 N/m, so a contact has
   * k_n = 1e6 N/m, k_s = 5e5 N/m; friction 0.5.
   */
  template <int dim>
  void two_particles(Simulation<dim> &sim, const double gap)
  {
    SimulationSettings<dim> s;
    s.time_step = dt;
    sim.set_settings(s);
    sim.materials = {linear_material(2e6, 1e6, 0.5, 0.0, density)};
    sim.particles.add(Vector<dim>::Zero(), radius, density, 0, 1);
    sim.particles.add(Vector<dim>((2 * radius + gap) * Vector<dim>::Unit(0)), radius, density, 0, 2);
    for (auto &f : sim.particles.fixity)
      f = fixity::all;
    sim.initialize();
  }

  /// The local index of the particle of id `id`.
  template <int dim>
  std::size_t index_of(const Simulation<dim> &sim, const std::uint64_t id)
  {
    return std::find(sim.particles.id.begin(), sim.particles.id.end(), id) - sim.particles.id.begin();
  }

  /// Impose the velocity and spin of the particle of id `id`.
  template <int dim>
  void impose(Simulation<dim> &sim, const std::uint64_t id, const Vector<dim> &v,
              const Rotation<dim> &w = Rotation<dim>::Zero())
  {
    const std::size_t i       = index_of(sim, id);
    sim.particles.velocity[i] = v;
    sim.particles.spin[i]     = w;
  }

  /// Parameters used by most tests: pb_kn 1e12 Pa/m, pb_ks 5e11 Pa/m,
  /// pb_ten 1 MPa, pb_coh 2 MPa, pb_fa 30 deg, pb_rmul 1, pb_mcf 1.
  ParallelBondParameters parallel_parameters()
  {
    ParallelBondParameters p;
    p.normal_stiffness      = 1e12;
    p.shear_stiffness       = 5e11;
    p.tensile_strength.mean = 1e6;
    p.cohesion.mean         = 2e6;
    p.friction_angle        = 30;
    return p;
  }

  /// Bond pairs with a gap up to `gap`.
  template <int dim>
  BondSelection<dim> within(const double gap)
  {
    BondSelection<dim> s;
    s.gap = gap;
    return s;
  }

  /// Step until bond 0 breaks (at most max_steps); `record(sim)` sees the
  /// intact state after each step. Returns the number of steps taken.
  template <int dim, typename F>
  int run_until_broken(Simulation<dim> &sim, const int max_steps, F &&record)
  {
    for (int step = 1; step <= max_steps; ++step)
      {
        sim.step();
        if (sim.bonds().state[0] != bond_state::intact)
          return step;
        record(sim);
      }
    return max_steps + 1;
  }

  /// A rotation about axis r (3D) or about z (2D) at rate w.
  template <int dim>
  Rotation<dim> spin_about(const int r, const double w)
  {
    Rotation<dim> s     = Rotation<dim>::Zero();
    s[dim == 2 ? 0 : r] = w;
    return s;
  }
} // namespace

// Slopes of the four springs of a parallel bond, each from a motion that loads
// it alone for 100 steps: separation (F_n / du_n = pb_kn A), sliding of
// particle 2 along e_y (|F_s| / du_s = pb_ks A), opposite spins about the
// bending axis (|M_b| / dtheta_b = pb_kn I) and, in 3D, about the normal
// (|M_t| / dtheta_t = pb_ks J), with A = 2R, I = 2R^3/3 (2D) and A = pi R^2,
// I = pi R^4/4, J = pi R^4/2 (3D). The normal and bending slopes are exact to
// rounding (1e-9); sliding turns the normal by 5e-5 rad, so 1e-6. The force and
// moment on each particle are the bond's (nothing else acts: a gap of 1e-3 R).
TYPED_TEST(Bond, ParallelBondStiffnessesAreTheClosedForms)
{
  constexpr int dim = TypeParam::value;
  const auto    p   = parallel_parameters();
  const double  a = area<dim>(radius), in = inertia<dim>(radius), j = polar_inertia(radius);
  const int     n_steps = 100;
  const double  v = 1e-3, w = 1.0;
  for (int motion = 0; motion < (dim == 2 ? 3 : 4); ++motion)
    {
      SCOPED_TRACE(motion);
      Simulation<dim> sim;
      two_particles(sim, 1e-3 * radius);
      ASSERT_EQ(sim.install_parallel_bonds(p, within<dim>(2e-3 * radius)), 1u);
      if (motion == 0)
        impose<dim>(sim, 2, Vector<dim>(v * Vector<dim>::Unit(0)));
      else if (motion == 1)
        impose<dim>(sim, 2, Vector<dim>(v * Vector<dim>::Unit(1)));
      else
        {
          // Bending: about z (2D) or y (3D); twist (3D): about the normal x.
          const int axis = motion == 2 ? 1 : 0;
          impose<dim>(sim, 1, Vector<dim>::Zero(), spin_about<dim>(axis, -w));
          impose<dim>(sim, 2, Vector<dim>::Zero(), spin_about<dim>(axis, w));
        }
      sim.run(n_steps);
      const auto  &b   = sim.bonds();
      const double du  = v * n_steps * dt;
      const double dth = 2 * w * n_steps * dt;
      const auto   i1 = index_of(sim, 1), i2 = index_of(sim, 2);
      if (motion == 0)
        {
          EXPECT_NEAR(b.normal_force[0] / du, p.normal_stiffness * a, 1e-9 * p.normal_stiffness * a);
          EXPECT_EQ(b.shear_force[0].norm(), 0.0);
          // Tension pulls particle 2 back towards 1.
          EXPECT_NEAR(sim.particles.force[i2][0], -b.normal_force[0], 1e-12 * b.normal_force[0]);
          EXPECT_NEAR(sim.particles.force[i1][0], b.normal_force[0], 1e-12 * b.normal_force[0]);
        }
      else if (motion == 1)
        {
          EXPECT_NEAR(b.shear_force[0].norm() / du, p.shear_stiffness * a, 1e-6 * p.shear_stiffness * a);
          EXPECT_GT(b.shear_force[0][1], 0.0); // particle 1 is dragged along
          EXPECT_LT(sim.particles.force[i2][1], 0.0);
        }
      else if (motion == 2)
        {
          EXPECT_NEAR(b.bending_moment[0].norm() / dth, p.normal_stiffness * in,
                      1e-9 * p.normal_stiffness * in);
          EXPECT_LT(std::abs(b.normal_force[0]), 1e-12 * b.bending_moment[0].norm() / radius);
          EXPECT_LT(b.shear_force[0].norm(), 1e-12 * b.bending_moment[0].norm() / radius);
          EXPECT_NEAR(sim.particles.moment[i2].norm(), b.bending_moment[0].norm(),
                      1e-9 * b.bending_moment[0].norm());
        }
      else
        {
          EXPECT_NEAR(std::abs(b.twisting_moment[0]) / dth, p.shear_stiffness * j,
                      1e-9 * p.shear_stiffness * j);
          EXPECT_LT(b.bending_moment[0].norm(), 1e-12 * std::abs(b.twisting_moment[0]));
          EXPECT_NEAR(sim.particles.moment[i2][0], -b.twisting_moment[0],
                      1e-9 * std::abs(b.twisting_moment[0]));
        }
      // The bond's strain energy is that of its springs.
      const double e = b.normal_force[0] * b.normal_force[0] / (2 * p.normal_stiffness * a) +
                       b.shear_force[0].squaredNorm() / (2 * p.shear_stiffness * a) +
                       b.bending_moment[0].squaredNorm() / (2 * p.normal_stiffness * in) +
                       (dim == 3 ? std::pow(b.twisting_moment[0], 2) / (2 * p.shear_stiffness * j) : 0.0);
      EXPECT_NEAR(sim.energy().bond_strain, e, 1e-12 * e);
    }
}

// Pulled apart at 1 mm/s (1e-9 m per step): F_n = pb_kn A du_n until
// sigma = F_n / A exceeds pb_ten = 1 MPa, after 1000 steps; the largest force
// before breaking is within one step's increment (1e-3) of pb_ten A (bound
// 1 %), the mode is tension, the event names the pair and the bond's centre
// (mid-gap), and the broken bond gives no force any more. The strain energy at
// breakage, (pb_ten A)^2 / (2 pb_kn A), is counted as released.
TYPED_TEST(Bond, ParallelBondBreaksInTensionAtItsTensileStrength)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  const double    gap = 1e-3 * radius;
  two_particles(sim, gap);
  const auto p = parallel_parameters();
  ASSERT_EQ(sim.install_parallel_bonds(p, within<dim>(2 * gap)), 1u);
  const double v = 1e-3;
  impose<dim>(sim, 2, Vector<dim>(v * Vector<dim>::Unit(0)));
  const double a        = area<dim>(radius);
  double       largest  = 0;
  const int    steps    = run_until_broken(sim, 2000, [&](const Simulation<dim> &s) {
    largest = std::max(largest, s.bonds().normal_force[0]);
  });
  const double expected = p.tensile_strength.mean * a;
  EXPECT_NEAR(steps, 1000, 2);
  EXPECT_NEAR(largest, expected, 0.01 * expected);
  EXPECT_LT(largest, expected * (1 + 1e-12));
  EXPECT_GT(largest, expected * (1 - 2e-3));
  ASSERT_EQ(sim.breakage_events().size(), 1u);
  const auto &e = sim.breakage_events()[0];
  EXPECT_EQ(e.mode, BreakageMode::tension);
  EXPECT_EQ(e.kind, BondKind::parallel);
  EXPECT_EQ(e.id_i, 1u);
  EXPECT_EQ(e.id_j, 2u);
  EXPECT_NEAR(e.time, steps * dt, 1e-9 * dt);
  const double centre = radius + 0.5 * (gap + v * steps * dt);
  EXPECT_NEAR(e.position[0], centre, 1e-12);
  EXPECT_EQ(sim.n_broken_bonds(BreakageMode::tension), 1u);
  EXPECT_EQ(sim.n_broken_bonds(BreakageMode::shear), 0u);
  EXPECT_EQ(sim.bonds().mode[0], BreakageMode::tension);
  const double released = sim.energy().bond_breakage;
  EXPECT_NEAR(released, expected * expected / (2 * p.normal_stiffness * a), 2e-3 * released);
  sim.step();
  EXPECT_EQ(sim.particles.force[index_of(sim, 2)].norm(), 0.0);
  EXPECT_EQ(sim.energy().bond_strain, 0.0);
}

// Bent by opposite spins of +-1 rad/s about the bending axis (z in 2D, y in
// 3D; equal radii, so the contact point does not slide and no force arises):
// sigma = pb_mcf |M_b| R / I exceeds pb_ten when M_b = pb_ten I / (pb_mcf R),
// here with pb_mcf = 0.5; reached after 1000 steps, within 1 % (measured:
// within one step's increment, 1e-3).
TYPED_TEST(Bond, ParallelBondBreaksInBendingAtTheMomentLimit)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  two_particles(sim, 1e-3 * radius);
  auto p                = parallel_parameters();
  p.moment_contribution = 0.5;
  ASSERT_EQ(sim.install_parallel_bonds(p, within<dim>(2e-3 * radius)), 1u);
  impose<dim>(sim, 1, Vector<dim>::Zero(), spin_about<dim>(1, -1.0));
  impose<dim>(sim, 2, Vector<dim>::Zero(), spin_about<dim>(1, 1.0));
  double       largest = 0, largest_force = 0;
  const int    steps    = run_until_broken(sim, 4000, [&](const Simulation<dim> &s) {
    largest       = std::max(largest, s.bonds().bending_moment[0].norm());
    largest_force = std::max(
              {largest_force, std::abs(s.bonds().normal_force[0]), s.bonds().shear_force[0].norm()});
  });
  const double expected = p.tensile_strength.mean * inertia<dim>(radius) / (0.5 * radius);
  EXPECT_LT(steps, 4000);
  EXPECT_NEAR(largest, expected, 0.01 * expected);
  EXPECT_GT(largest, expected * (1 - 1e-3));
  EXPECT_LT(largest_force * radius, 1e-12 * expected);
  ASSERT_EQ(sim.breakage_events().size(), 1u);
  EXPECT_EQ(sim.breakage_events()[0].mode, BreakageMode::tension);
}

// Compressed first (particle 2 pushed in for 500 steps until
// sigma_n = -F_n / A = 0.5 MPa; a gap of 0.1 R keeps the contact open), then
// slid along e_y: the bond breaks in shear at
// |F_s| = A (pb_coh + sigma_n tan(pb_fa)) = 2.29 MPa A, within 1 % (measured:
// 1e-3, one step's increment). sigma_n is the bond's at breakage: sliding on a
// straight line moves the centres apart by s^2 / (2 d), which unloads the bond
// by 1 % (4.8e-9 m of 5e-7 m) by then.
TYPED_TEST(Bond, ParallelBondBreaksInShearUnderCompression)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  const double    gap = 0.1 * radius;
  two_particles(sim, gap);
  const auto p = parallel_parameters();
  ASSERT_EQ(sim.install_parallel_bonds(p, within<dim>(2 * gap)), 1u);
  const double a = area<dim>(radius), v = 1e-3;
  impose<dim>(sim, 2, Vector<dim>(-v * Vector<dim>::Unit(0)));
  sim.run(500);
  const double sigma_n = -sim.bonds().normal_force[0] / a;
  EXPECT_NEAR(sigma_n, 0.5e6, 1e-9 * 0.5e6);
  impose<dim>(sim, 2, Vector<dim>(v * Vector<dim>::Unit(1)));
  double    largest = 0, sigma_at_break = 0;
  const int steps = run_until_broken(sim, 10000, [&](const Simulation<dim> &s) {
    largest        = std::max(largest, s.bonds().shear_force[0].norm());
    sigma_at_break = -s.bonds().normal_force[0] / a;
  });
  EXPECT_LT(steps, 10000);
  const double s_break = largest / (p.shear_stiffness * a);
  const double d       = 2.1 * radius - 5e-7;
  EXPECT_NEAR(sigma_at_break, sigma_n - p.normal_stiffness * s_break * s_break / (2 * d), 1e-3 * sigma_n);
  const double expected = a * (p.cohesion.mean + sigma_at_break * std::tan(p.friction_angle * pi / 180));
  EXPECT_NEAR(largest, expected, 0.01 * expected);
  EXPECT_GT(largest, expected * (1 - 2e-3));
  ASSERT_EQ(sim.breakage_events().size(), 1u);
  EXPECT_EQ(sim.breakage_events()[0].mode, BreakageMode::shear);
  EXPECT_EQ(sim.n_broken_bonds(BreakageMode::shear), 1u);
}

// 3D: twisted by opposite spins of +-2 rad/s about the normal, the bond breaks
// in shear when tau = pb_mcf |M_t| R / J exceeds pb_coh (no normal stress), at
// M_t = pb_coh J / (pb_mcf R), within 1 % (measured: one step's increment,
// 1e-3). Discs have no twist: in 2D only the spin about z exists.
TEST(Bond3D, ParallelBondBreaksInTwistAtTheCohesion) // 2D has no twist
{
  constexpr int   dim = 3;
  Simulation<dim> sim;
  two_particles(sim, 1e-3 * radius);
  auto p                = parallel_parameters();
  p.moment_contribution = 0.8;
  ASSERT_EQ(sim.install_parallel_bonds(p, within<dim>(2e-3 * radius)), 1u);
  impose<dim>(sim, 1, Vector<dim>::Zero(), spin_about<dim>(0, -2.0));
  impose<dim>(sim, 2, Vector<dim>::Zero(), spin_about<dim>(0, 2.0));
  double       largest  = 0;
  const int    steps    = run_until_broken(sim, 4000, [&](const Simulation<dim> &s) {
    largest = std::max(largest, std::abs(s.bonds().twisting_moment[0]));
  });
  const double expected = p.cohesion.mean * polar_inertia(radius) / (0.8 * radius);
  EXPECT_LT(steps, 4000);
  EXPECT_NEAR(largest, expected, 0.01 * expected);
  EXPECT_GT(largest, expected * (1 - 2e-3));
  ASSERT_EQ(sim.breakage_events().size(), 1u);
  EXPECT_EQ(sim.breakage_events()[0].mode, BreakageMode::shear);
}

// The PFC 3/4 dialect (pb_nstren, pb_sstren): a bond breaks when
// sigma > pb_nstren, or tau > pb_sstren whatever the normal stress. In tension
// at pb_nstren A; slid under 0.5 MPa of compression at pb_sstren A (no
// friction term), both within 1 % (measured 1e-3).
TYPED_TEST(Bond, OlderStrengthDialectBreaksAtNormalAndShearStrength)
{
  constexpr int dim = TypeParam::value;
  const auto    p   = ParallelBondParameters::from_normal_and_shear_strength(1e12, 5e11,
                                                                             StrengthDistribution{1.5e6, 0},
                                                                             StrengthDistribution{1e6, 0});
  const double  a = area<dim>(radius), v = 1e-3, gap = 0.1 * radius;
  {
    Simulation<dim> sim;
    two_particles(sim, gap);
    ASSERT_EQ(sim.install_parallel_bonds(p, within<dim>(2 * gap)), 1u);
    impose<dim>(sim, 2, Vector<dim>(v * Vector<dim>::Unit(0)));
    double largest = 0;
    run_until_broken(sim, 4000, [&](const Simulation<dim> &s) {
      largest = std::max(largest, s.bonds().normal_force[0]);
    });
    EXPECT_NEAR(largest, 1.5e6 * a, 0.01 * 1.5e6 * a);
    ASSERT_EQ(sim.breakage_events().size(), 1u);
    EXPECT_EQ(sim.breakage_events()[0].mode, BreakageMode::tension);
  }
  {
    Simulation<dim> sim;
    two_particles(sim, gap);
    ASSERT_EQ(sim.install_parallel_bonds(p, within<dim>(2 * gap)), 1u);
    impose<dim>(sim, 2, Vector<dim>(-v * Vector<dim>::Unit(0)));
    sim.run(500);
    impose<dim>(sim, 2, Vector<dim>(v * Vector<dim>::Unit(1)));
    double largest = 0;
    run_until_broken(sim, 10000, [&](const Simulation<dim> &s) {
      largest = std::max(largest, s.bonds().shear_force[0].norm());
    });
    EXPECT_NEAR(largest, 1e6 * a, 0.01 * 1e6 * a);
    ASSERT_EQ(sim.breakage_events().size(), 1u);
    EXPECT_EQ(sim.breakage_events()[0].mode, BreakageMode::shear);
  }
}

// The deformability shortcut: pb_kn = E* / (R_1 + R_2), pb_ks = pb_kn / kappa*,
// and a bond installed with pb_emod gets those per pair (radii 1 and 1.5 mm;
// R = pb_rmul min(R_1, R_2) with pb_rmul = 0.7).
TYPED_TEST(Bond, DeformabilityGivesTheStiffnessesFromTheModulus)
{
  constexpr int dim   = TypeParam::value;
  const auto [kn, ks] = parallel_bond_stiffness_from_modulus(5e9, 2.5, 1e-3, 1.5e-3);
  EXPECT_DOUBLE_EQ(kn, 5e9 / 2.5e-3);
  EXPECT_DOUBLE_EQ(ks, kn / 2.5);
  Simulation<dim>         sim;
  SimulationSettings<dim> s;
  s.time_step = dt;
  sim.set_settings(s);
  sim.materials = {linear_material(2e6, 1e6, 0.5, 0.0, density)};
  sim.particles.add(Vector<dim>::Zero(), 1e-3, density, 0, 1);
  sim.particles.add(Vector<dim>(2.5e-3 * Vector<dim>::Unit(0)), 1.5e-3, density, 0, 2);
  ParallelBondParameters p = parallel_parameters();
  p.effective_modulus      = 5e9;
  p.stiffness_ratio        = 2.5;
  p.radius_multiplier      = 0.7;
  BondSelection<dim> touching;
  touching.gap_ratio = 1e-9; // rounding of the positions
  ASSERT_EQ(sim.install_parallel_bonds(p, touching), 1u);
  EXPECT_DOUBLE_EQ(sim.bonds().normal_stiffness[0], kn);
  EXPECT_DOUBLE_EQ(sim.bonds().shear_stiffness[0], ks);
  EXPECT_DOUBLE_EQ(sim.bonds().radius[0], 0.7e-3);
  // Bad parameters are refused by name.
  p.moment_contribution = 1.5;
  try
    {
      sim.install_parallel_bonds(p);
      ADD_FAILURE() << "pb_mcf = 1.5 accepted";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("pb_mcf"), std::string::npos) << e.what();
    }
}

// A contact bond between touching particles (overlap 1e-6 m, F_n = 1 N of
// compression; contact k_n = 1e6 N/m): the pair's force is the bond's alone
// (the contact law skips the pair: the force on a particle equals the bond's
// to the bit), the linear spring carries tension, and it breaks when the
// tension exceeds the normal strength 5 N, within 1 % (measured 2e-4). Then
// the particles are apart and nothing acts.
TYPED_TEST(Bond, ContactBondBreaksAtItsNormalStrength)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  two_particles(sim, -1e-6);
  ContactBondParameters p;
  p.normal_strength.mean = 5;
  p.shear_strength.mean  = 8;
  ASSERT_EQ(sim.install_contact_bonds(p), 1u);
  EXPECT_NEAR(sim.bonds().normal_force[0], -1.0, 1e-9);
  EXPECT_EQ(sim.bonds().normal_stiffness[0], 1e6);
  EXPECT_EQ(sim.bonds().shear_stiffness[0], 5e5);
  impose<dim>(sim, 2, Vector<dim>(1e-3 * Vector<dim>::Unit(0)));
  sim.step();
  const std::size_t i2 = index_of(sim, 2);
  EXPECT_EQ(sim.particles.force[i2], Vector<dim>(-sim.bonds().force[0]));
  EXPECT_NEAR(sim.particles.force[i2][0], 1e6 * (1e-6 - 1e-9), 1e-9);
  double    largest = 0;
  const int steps   = run_until_broken(sim, 10000, [&](const Simulation<dim> &s) {
    largest = std::max(largest, s.bonds().normal_force[0]);
  });
  EXPECT_LT(steps, 10000);
  EXPECT_NEAR(largest, 5.0, 0.01 * 5.0);
  EXPECT_GT(largest, 5.0 * (1 - 1e-3));
  ASSERT_EQ(sim.breakage_events().size(), 1u);
  EXPECT_EQ(sim.breakage_events()[0].mode, BreakageMode::tension);
  EXPECT_EQ(sim.breakage_events()[0].kind, BondKind::contact);
  sim.step();
  EXPECT_EQ(sim.particles.force[index_of(sim, 2)].norm(), 0.0);
}

// A contact bond under 2 N of compression (overlap 2e-6 m) slid along e_y:
// the shear spring does not slip while bonded (|F_s| grows to 3 N, far above
// mu F_n = 1 N) and the bond breaks when |F_s| exceeds the shear strength 3 N,
// within 1 % (measured 2e-4). Afterwards the pair is an ordinary linear
// contact that slides: |F_t| = mu F_n with mu = 0.5, to 1e-9.
TYPED_TEST(Bond, ContactBondBreaksInShearThenSlides)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  two_particles(sim, -2e-6);
  ContactBondParameters p;
  p.normal_strength.mean = 5;
  p.shear_strength.mean  = 3;
  ASSERT_EQ(sim.install_contact_bonds(p), 1u);
  impose<dim>(sim, 2, Vector<dim>(1e-3 * Vector<dim>::Unit(1)));
  double    largest = 0;
  const int steps   = run_until_broken(sim, 10000, [&](const Simulation<dim> &s) {
    largest = std::max(largest, s.bonds().shear_force[0].norm());
  });
  EXPECT_LT(steps, 10000);
  EXPECT_NEAR(largest, 3.0, 0.01 * 3.0);
  EXPECT_GT(largest, 3.0 * (1 - 1e-3));
  ASSERT_EQ(sim.breakage_events().size(), 1u);
  EXPECT_EQ(sim.breakage_events()[0].mode, BreakageMode::shear);
  for (int step = 0; step < 20; ++step)
    {
      sim.step();
      const std::size_t i1 = index_of(sim, 1), i2 = index_of(sim, 2);
      const Vector<dim> d   = sim.particles.position[i2] - sim.particles.position[i1];
      const Vector<dim> n   = d / d.norm();
      const Vector<dim> f   = sim.particles.force[i2];
      const double      f_n = f.dot(n);
      const double      f_t = (f - f_n * n).norm();
      EXPECT_NEAR(f_n, 1e6 * (2 * radius - d.norm()), 1e-9);
      EXPECT_NEAR(f_t, 0.5 * f_n, 1e-9 * f_n);
      EXPECT_LT(f[1], 0.0); // friction opposes the sliding
    }
  EXPECT_GT(sim.energy().slip, 0.0);
}

// Random strengths: 2000 bonds along a row of 2001 touching particles, pb_ten
// ~ N(1 MPa, 0.2 MPa), pb_coh ~ N(2 MPa, 0.5 MPa), contact bond strengths
// ~ N(5 N, 1 N), N(3 N, 0.9 N). Sample means within 4 standard errors
// (sigma / sqrt(2000)) and sample standard deviations within 4 of theirs
// (sigma / sqrt(2 x 2000)) of the parameters (truncation at zero removes
// < 0.0003 of the draws here); the same seed gives the same strengths bit for
// bit, another seed others.
TYPED_TEST(Bond, RandomStrengthsHaveTheirMeanAndDeviation)
{
  constexpr int dim = TypeParam::value;
  auto          row = [](Simulation<dim> &sim) {
    SimulationSettings<dim> s;
    s.time_step = dt;
    sim.set_settings(s);
    sim.materials = {linear_material(2e6, 1e6, 0.5, 0.0, density)};
    for (int k = 0; k <= 2000; ++k)
      sim.particles.add(Vector<dim>(2 * radius * k * Vector<dim>::Unit(0)), radius, density, 0, k + 1);
  };
  BondSelection<dim> touching;
  touching.gap_ratio = 1e-9;
  auto check         = [](const std::vector<double> &x, const StrengthDistribution &s) {
    double mean = 0, var = 0;
    for (const double v : x)
      mean += v;
    mean /= x.size();
    for (const double v : x)
      var += (v - mean) * (v - mean);
    const double sd = std::sqrt(var / (x.size() - 1));
    const double n  = static_cast<double>(x.size());
    EXPECT_NEAR(mean, s.mean, 4 * s.standard_deviation / std::sqrt(n));
    EXPECT_NEAR(sd, s.standard_deviation, 4 * s.standard_deviation / std::sqrt(2 * n));
    EXPECT_GE(*std::min_element(x.begin(), x.end()), 0.0);
  };
  ParallelBondParameters pb = parallel_parameters();
  pb.tensile_strength       = {1e6, 0.2e6};
  pb.cohesion               = {2e6, 0.5e6};
  pb.seed                   = 42;
  ContactBondParameters cb;
  cb.normal_strength = {5, 1};
  cb.shear_strength  = {3, 0.9};
  cb.seed            = 43;
  Simulation<dim> a, b, c;
  for (auto *sim : {&a, &b, &c})
    row(*sim);
  ASSERT_EQ(a.install_parallel_bonds(pb, touching), 2000u);
  ASSERT_EQ(b.install_parallel_bonds(pb, touching), 2000u);
  pb.seed = 7;
  ASSERT_EQ(c.install_parallel_bonds(pb, touching), 2000u);
  check(a.bonds().tensile_strength, {1e6, 0.2e6});
  check(a.bonds().shear_strength, {2e6, 0.5e6});
  EXPECT_EQ(a.bonds().tensile_strength, b.bonds().tensile_strength);
  EXPECT_EQ(a.bonds().shear_strength, b.bonds().shear_strength);
  EXPECT_NE(a.bonds().tensile_strength, c.bonds().tensile_strength);

  Simulation<dim> d, e;
  row(d);
  row(e);
  ASSERT_EQ(d.install_contact_bonds(cb, touching), 2000u);
  ASSERT_EQ(e.install_contact_bonds(cb, touching), 2000u);
  check(d.bonds().tensile_strength, cb.normal_strength);
  check(d.bonds().shear_strength, cb.shear_strength);
  EXPECT_EQ(d.bonds().tensile_strength, e.bonds().tensile_strength);
  // A pair that has a bond gets no second one.
  EXPECT_EQ(d.install_parallel_bonds(parallel_parameters(), touching), 0u);
}

namespace
{
  /// What a cluster run leaves.
  template <int dim>
  struct ClusterResult
  {
    std::vector<std::uint64_t>      id;
    std::vector<Vector<dim>>        position, velocity;
    std::vector<Rotation<dim>>      spin;
    std::vector<std::uint8_t>       bond_state;
    std::vector<double>             bond_normal_force;
    std::vector<BreakageEvent<dim>> events;
    EnergyAccount                   energy;
    std::size_t                     n_rebuilds = 0;
  };

  template <int dim>
  ClusterResult<dim> result_of(const Simulation<dim> &sim)
  {
    ClusterResult<dim> r;
    r.id                = sim.particles.id;
    r.position          = sim.particles.position;
    r.velocity          = sim.particles.velocity;
    r.spin              = sim.particles.spin;
    r.bond_state        = sim.bonds().state;
    r.bond_normal_force = sim.bonds().normal_force;
    r.events            = sim.breakage_events();
    r.energy            = sim.energy();
    r.n_rebuilds        = sim.n_rebuilds();
    return r;
  }

  template <int dim>
  void expect_identical(const ClusterResult<dim> &a, const ClusterResult<dim> &b)
  {
    ASSERT_EQ(a.id, b.id);
    EXPECT_EQ(a.n_rebuilds, b.n_rebuilds);
    std::size_t different = 0;
    for (std::size_t i = 0; i < a.id.size(); ++i)
      different += !(a.position[i] == b.position[i]) || !(a.velocity[i] == b.velocity[i]) ||
                   !(a.spin[i] == b.spin[i]);
    EXPECT_EQ(different, 0u);
    EXPECT_EQ(a.bond_state, b.bond_state);
    EXPECT_EQ(a.bond_normal_force, b.bond_normal_force);
    ASSERT_EQ(a.events.size(), b.events.size());
    for (std::size_t k = 0; k < a.events.size(); ++k)
      {
        EXPECT_EQ(a.events[k].time, b.events[k].time);
        EXPECT_EQ(a.events[k].position, b.events[k].position);
        EXPECT_EQ(a.events[k].bond, b.events[k].bond);
        EXPECT_EQ(a.events[k].mode, b.events[k].mode);
      }
    EXPECT_EQ(a.energy.kinetic, b.energy.kinetic);
    EXPECT_EQ(a.energy.strain, b.energy.strain);
    EXPECT_EQ(a.energy.bond_strain, b.energy.bond_strain);
    EXPECT_EQ(a.energy.bond_breakage, b.energy.bond_breakage);
    EXPECT_EQ(a.energy.slip, b.energy.slip);
  }

  /**
   * A bonded block: a square (2D, 70 x 70 = 4900 discs) or cubic (3D,
   * 17^3 = 4913 spheres) lattice of particles of radius R, 1e-4 R apart, added
   * in a shuffled order (ids in lattice order), parallel bonds in the left half
   * and contact bonds in the right half (pairs across the middle unbonded), with
   * random strengths; random velocities and spins of a size that loads the bonds
   * to about their mean strength, so that some break in tension and in shear, on
   * a drift of skin / (8 dt) that rebuilds (and, once the bonds are in,
   * reorders: reorder interval 1) the neighbour list every few steps. Automatic time step, no damping.
   * Returns the ids (i, j) of every bond as installed.
   */
  template <int dim>
  std::vector<std::pair<std::uint64_t, std::uint64_t>> build_cluster(Simulation<dim> &sim)
  {
    // No reordering until the bonds are in (initialize() would put the
    // shuffled particles in cell order before they are), then at every rebuild.
    SimulationSettings<dim> s;
    s.reorder_interval = 0;
    sim.set_settings(s);
    sim.materials                    = {linear_material(2e6, 1e6, 0.5, 0.0, density)};
    const int                n_side  = dim == 2 ? 70 : 17;
    const double             spacing = 2 * radius * (1 + 1e-4);
    std::vector<Vector<dim>> sites;
    for (int a = 0; a < n_side; ++a)
      for (int b = 0; b < n_side; ++b)
        for (int c = 0; c < (dim == 2 ? 1 : n_side); ++c)
          {
            Vector<dim> x;
            x[0] = spacing * a;
            x[1] = spacing * b;
            if constexpr (dim == 3)
              x[2] = spacing * c;
            sites.push_back(x);
          }
    std::vector<std::size_t> order(sites.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      order[k] = k;
    RandomStream shuffle(11);
    for (std::size_t k = order.size() - 1; k > 0; --k)
      std::swap(order[k], order[static_cast<std::size_t>(shuffle.uniform() * (k + 1))]);
    const double m      = density * Dimension<dim>::volume(radius);
    const double k_bond = 2e6; // pb_kn A [N/m]
    const double v      = 0.05;
    const double f      = v * std::sqrt(m * k_bond); // force of that kinetic energy in the springs
    const double a      = area<dim>(radius);
    RandomStream random(dim == 2 ? 5 : 6);
    for (const std::size_t k : order)
      {
        const std::size_t i = sim.particles.add(sites[k], radius, density, 0, k + 1);
        for (int d = 0; d < dim; ++d)
          sim.particles.velocity[i][d] = random.uniform(-v, v);
        for (int q = 0; q < n_rotations<dim>; ++q)
          sim.particles.spin[i][q] = random.uniform(-v, v) / radius;
      }
    sim.initialize();
    const double           middle = spacing * (n_side - 1) / 2;
    auto                   half   = [middle](const bool left) { return half_of<dim>(middle, left); };
    ParallelBondParameters pb;
    pb.normal_stiffness = k_bond / a;
    pb.shear_stiffness  = 0.5 * k_bond / a;
    pb.tensile_strength = {1.0 * f / a, 0.3 * f / a};
    pb.cohesion         = {1.2 * f / a, 0.3 * f / a};
    pb.friction_angle   = 20;
    pb.seed             = 3;
    ContactBondParameters cb;
    cb.normal_strength = {0.6 * f, 0.2 * f};
    cb.shear_strength  = {0.8 * f, 0.2 * f};
    cb.seed            = 4;
    EXPECT_GT(sim.install_parallel_bonds(pb, half(true)), sites.size() / 2);
    EXPECT_GT(sim.install_contact_bonds(cb, half(false)), sites.size() / 2);
    const double drift = sim.skin() / (8 * sim.time_step());
    for (auto &vel : sim.particles.velocity)
      vel[0] += drift;
    s.reorder_interval = 1;
    sim.set_settings(s);
    std::vector<std::pair<std::uint64_t, std::uint64_t>> ends;
    for (std::size_t b = 0; b < sim.bonds().size(); ++b)
      ends.emplace_back(sim.bonds().id_i[b], sim.bonds().id_j[b]);
    return ends;
  }

} // namespace

// The bonded block of build_cluster() run for 200 steps with 1 and with 2
// threads gives the same bits (positions, velocities, spins, bond states and
// forces, breakage events, energies); 90 steps, a checkpoint, a fresh model
// restored from it and 110 more steps give the same bits as well. The
// particles were reordered many times, and every bond still joins the ids it
// was installed between (50 rebuilds, each with a reordering). Bonds of both
// kinds broke in both modes (2D: 3370 of 9590 bonds, 3D: 7371 of 13583).
TYPED_TEST(Bond, BondedClusterIsDeterministicAndRestartsBitForBit)
{
  constexpr int  dim  = TypeParam::value;
  const fs::path file = fs::temp_directory_path() /
                        ("demfem_bond_checkpoint_" + std::to_string(dim) + ".bin");
  ClusterResult<dim>                                   one, two, restarted;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> ends;
  {
    ThreadCount     threads(1);
    Simulation<dim> sim;
    ends                  = build_cluster(sim);
    const auto ids_before = sim.particles.id;
    sim.run(200);
    one = result_of(sim);
    EXPECT_GE(sim.n_rebuilds(), 10u);
    EXPECT_NE(sim.particles.id, ids_before); // reordered
    const auto &b = sim.bonds();
    ASSERT_EQ(b.size(), ends.size());
    std::size_t wrong = 0, broken[2][3] = {};
    for (std::size_t k = 0; k < b.size(); ++k)
      {
        wrong += b.id_i[k] != ends[k].first || b.id_j[k] != ends[k].second ||
                 sim.particles.id[b.particle_i[k]] != ends[k].first ||
                 sim.particles.id[b.particle_j[k]] != ends[k].second;
        ++broken[static_cast<int>(b.kind[k])][static_cast<int>(b.mode[k])];
      }
    EXPECT_EQ(wrong, 0u);
    for (const int kind : {0, 1})
      for (const int mode : {1, 2})
        EXPECT_GT(broken[kind][mode], 0u) << "kind " << kind << ", mode " << mode;
    std::cout << "broken " << ends.size() - sim.bonds().n_intact() << " of " << ends.size() << " bonds, "
              << sim.n_rebuilds() << " rebuilds\n";
    EXPECT_GT(sim.bonds().n_intact(), ends.size() / 4);
    EXPECT_EQ(sim.breakage_events().size(), ends.size() - sim.bonds().n_intact());
    EXPECT_GT(sim.energy().bond_breakage, 0.0);
  }
  {
    ThreadCount     threads(2);
    Simulation<dim> sim;
    build_cluster(sim);
    sim.run(200);
    two = result_of(sim);
  }
  {
    Simulation<dim> first;
    build_cluster(first);
    first.run(90);
    first.save_checkpoint(file.string());
    Simulation<dim> again;
    again.restore_checkpoint(file.string());
    again.run(110);
    restarted = result_of(again);
  }
  {
    SCOPED_TRACE("1 and 2 threads");
    expect_identical(one, two);
  }
  {
    SCOPED_TRACE("restarted from a checkpoint");
    expect_identical(one, restarted);
  }
}

// Two free particles joined by a parallel bond (strengths out of reach) and
// touching (the linear contact acts in compression, beside the bond), set
// oscillating: separating at 2 cm/s, sliding and spinning relative to each
// other. No damping: kinetic + contact strain + bond strain energy + what the
// contact dissipated by slip stays at its initial value within 1e-3 over two
// normal periods (measured: 2.7e-4 (2D), 2.1e-4 (3D); the step is 1/10000 of
// the normal period: the kinetic energy is of the mid-step velocities, the
// strain of the full-step positions, an O(omega dt) difference). The contact
// opens once per period; whatever shear force it holds then is lost with it
// (as in PFC), so friction 0.5 brings that to zero by slip before it opens,
// and the slip (2.6e-4 (2D) and 5.4 % (3D) of the energy) is counted.
TYPED_TEST(Bond, OscillatingBondedPairConservesEnergy)
{
  constexpr int dim              = TypeParam::value;
  auto          p                = parallel_parameters();
  p.tensile_strength.mean        = 1e30;
  p.cohesion.mean                = 1e30;
  const double            m      = density * Dimension<dim>::volume(radius);
  const double            k      = (p.normal_stiffness + 0.0) * area<dim>(radius) + 1e6;
  const double            period = 2 * pi * std::sqrt(0.5 * m / k);
  SimulationSettings<dim> s;
  s.time_step = period / 10000;
  Simulation<dim> sim(s);
  sim.materials = {linear_material(2e6, 1e6, 0.5, 0.0, density)};
  sim.particles.add(Vector<dim>::Zero(), radius, density, 0, 1);
  sim.particles.add(Vector<dim>(2 * radius * Vector<dim>::Unit(0)), radius, density, 0, 2);
  BondSelection<dim> touching;
  touching.gap_ratio = 1e-9;
  ASSERT_EQ(sim.install_parallel_bonds(p, touching), 1u);
  const double v            = 0.02;
  sim.particles.velocity[0] = Vector<dim>(-v * Vector<dim>::Unit(0));
  sim.particles.velocity[1] = Vector<dim>(v * Vector<dim>::Unit(0) + 0.5 * v * Vector<dim>::Unit(1));
  sim.particles.spin[0]     = Rotation<dim>::Constant(-3 * v / radius);
  sim.particles.spin[1]     = Rotation<dim>::Constant(v / radius);
  const auto   e_start      = sim.energy();
  const double e0           = e_start.kinetic;
  ASSERT_EQ(e_start.bond_strain, 0.0);
  double worst   = 0;
  bool   touched = false;
  for (int step = 0; step < 20000; ++step)
    {
      sim.step();
      const auto e = sim.energy();
      worst        = std::max(worst, std::abs(e.kinetic + e.strain + e.bond_strain + e.slip - e0) / e0);
      touched      = touched || e.strain > 0;
    }
  EXPECT_TRUE(touched);
  EXPECT_GT(sim.energy().slip, 0.0);
  std::cout << "largest energy error " << worst << ", slip " << sim.energy().slip / e0 << " of E0\n";
  EXPECT_GT(sim.energy().bond_strain, 0.0);
  EXPECT_LT(worst, 1e-3);
}

// The events file: a comment, the header with units, one row per event.
TYPED_TEST(Bond, BreakageEventsAreWrittenAsCsv)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  two_particles(sim, 1e-3 * radius);
  ASSERT_EQ(sim.install_parallel_bonds(parallel_parameters(), within<dim>(2e-3 * radius)), 1u);
  impose<dim>(sim, 2, Vector<dim>(1e-2 * Vector<dim>::Unit(0)));
  sim.run(200);
  ASSERT_EQ(sim.breakage_events().size(), 1u);
  const fs::path file = fs::temp_directory_path() / ("demfem_breakage_" + std::to_string(dim) + ".csv");
  io::write_breakage_events(file.string(), sim.breakage_events());
  std::ifstream            in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("#", 0) != 0)
      lines.push_back(line);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], std::string("time [s],x [m],y [m]") + (dim == 3 ? ",z [m]" : "") +
                          ",mode,kind,id_1,id_2,bond," + (dim == 3 ? "n_x,n_y,n_z" : "n_x,n_y") +
                          ",radius [m]");
  EXPECT_NE(lines[1].find(",tension,parallel,1,2,0,1,0"), std::string::npos) << lines[1];
  // The crack lies across the bond's axis (particle 1 to 2: +x), half as
  // wide as the bond (pb_rmul 1: the particles' radius).
  const auto &e = sim.breakage_events()[0];
  EXPECT_EQ(e.normal, Vector<dim>(Vector<dim>::Unit(0)));
  EXPECT_EQ(e.radius, sim.bonds().radius[0]);
  EXPECT_EQ(e.radius, radius);
  std::istringstream row(lines[1]);
  double             t = 0, x = 0;
  char               comma;
  row >> t >> comma >> x;
  EXPECT_EQ(t, sim.breakage_events()[0].time);
  EXPECT_EQ(x, sim.breakage_events()[0].position[0]);
}

// Crack glyphs for ParaView: a VTK PolyData file with one segment (2D) or
// one 16-gon (3D) per broken bond, centred on the bond's centre, across the
// bond's axis, of half-width the bond's radius, with the mode, kind and time
// as cell data. Two cracks of known geometry, read back from the file.
TYPED_TEST(Bond, CrackGlyphsLieAcrossTheBondAxis)
{
  constexpr int                   dim = TypeParam::value;
  std::vector<BreakageEvent<dim>> events(2);
  events[0].time      = 1.5;
  events[0].position  = Vector<dim>::Constant(2.0);
  events[0].mode      = BreakageMode::tension;
  events[0].normal    = Vector<dim>::Unit(0);
  events[0].radius    = 0.5;
  events[1].time      = 2.5;
  events[1].position  = Vector<dim>::Constant(-1.0);
  events[1].mode      = BreakageMode::shear;
  events[1].kind      = BondKind::contact;
  events[1].normal    = Vector<dim>::Constant(1.0 / std::sqrt(double(dim)));
  events[1].radius    = 0.25;
  const fs::path file = fs::temp_directory_path() / ("demfem_cracks_" + std::to_string(dim) + ".vtp");
  io::write_crack_glyphs(file.string(), events);
  std::ifstream     f(file);
  std::stringstream whole;
  whole << f.rdbuf();
  const std::string text = whole.str();
  const std::size_t per  = dim == 2 ? 2 : 16;
  EXPECT_NE(text.find("<VTKFile type=\"PolyData\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfPoints=\"" + std::to_string(2 * per) + "\""), std::string::npos);
  EXPECT_NE(text.find(std::string(dim == 2 ? "NumberOfLines" : "NumberOfPolys") + "=\"2\""),
            std::string::npos);
  // The points: every one at distance radius from its crack's centre, in the
  // plane across the axis; their mean is the centre.
  std::istringstream in(text.substr(text.find("format=\"ascii\">") + 16));
  for (std::size_t c = 0; c < 2; ++c)
    {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < per; ++k)
        {
          Eigen::Vector3d x;
          in >> x[0] >> x[1] >> x[2];
          Eigen::Vector3d centre = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
          for (int d = 0; d < dim; ++d)
            {
              centre[d] = events[c].position[d];
              n[d]      = events[c].normal[d];
            }
          EXPECT_NEAR((x - centre).norm(), events[c].radius, 1e-14) << c << " " << k;
          EXPECT_NEAR((x - centre).dot(n), 0.0, 1e-14) << c << " " << k;
          if (dim == 2)
            {
              EXPECT_EQ(x[2], 0.0);
            }
          mean += x / double(per);
          if (k + 1 == per)
            {
              for (int d = 0; d < dim; ++d)
                EXPECT_NEAR(mean[d], centre[d], 1e-14);
            }
        }
    }
  // Cell data: mode 1 / 2, kind 0 / 1, the times.
  auto after = [&](const std::string &name) {
    std::istringstream s(text.substr(text.find("Name=\"" + name + "\"")));
    std::string        skip;
    std::getline(s, skip); // the rest of the tag's line
    double a = 0, b = 0;
    s >> a >> b;
    return std::pair<double, double>{a, b};
  };
  EXPECT_EQ(after("mode"), (std::pair<double, double>{1, 2}));
  EXPECT_EQ(after("kind"), (std::pair<double, double>{0, 1}));
  EXPECT_EQ(after("time"), (std::pair<double, double>{1.5, 2.5}));
}

// The energy account through breakage: a small bonded block (2D 10 x 10, 3D
// 5^3, 1e-4 R apart; parallel bonds in the left half, contact bonds in the
// right half) set in random motion of a size that breaks about half of the
// bonds of each kind in both modes; friction 0.5, no damping. kinetic + strain
// + bond strain + slip + bond breakage stays at its initial value within 1e-3
// (measured: 4.2e-4 (2D), 2.5e-4 (3D)) over the time of 100 automatic
// steps, run at 1/500 of the critical step: the error of the central
// difference scheme is O(omega dt) of the vibrating energy and halves with the
// step (1.7e-3 and 1.0e-3 at 1/125), so the bound tests the account, not the
// scheme. The energy released at breakage is a good part of the initial
// energy (30 % and 40 %).
TYPED_TEST(Bond, EnergyAccountClosesThroughBreakage)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  sim.materials         = {linear_material(2e6, 1e6, 0.5, 0.0, density)};
  const double  spacing = 2 * radius * (1 + 1e-4);
  const int     n_side  = dim == 2 ? 10 : 5;
  const double  v       = 0.05;
  RandomStream  random(5);
  std::uint64_t id = 0;
  for (int a = 0; a < n_side; ++a)
    for (int b = 0; b < n_side; ++b)
      for (int c = 0; c < (dim == 2 ? 1 : n_side); ++c)
        {
          Vector<dim> x;
          x[0] = spacing * a;
          x[1] = spacing * b;
          if constexpr (dim == 3)
            x[2] = spacing * c;
          const std::size_t i = sim.particles.add(x, radius, density, 0, ++id);
          for (int d = 0; d < dim; ++d)
            sim.particles.velocity[i][d] = random.uniform(-v, v);
          for (int q = 0; q < n_rotations<dim>; ++q)
            sim.particles.spin[i][q] = random.uniform(-v, v) / radius;
        }
  sim.initialize();
  const double           m = density * Dimension<dim>::volume(radius), k = 2e6, a = area<dim>(radius);
  const double           f      = v * std::sqrt(m * k);
  const double           middle = spacing * (n_side - 1) / 2;
  auto                   half   = [middle](const bool left) { return half_of<dim>(middle, left); };
  ParallelBondParameters pb;
  pb.normal_stiffness = k / a;
  pb.shear_stiffness  = 0.5 * k / a;
  pb.tensile_strength = {f / a, 0.3 * f / a};
  pb.cohesion         = {1.2 * f / a, 0.3 * f / a};
  pb.friction_angle   = 20;
  ContactBondParameters cb;
  cb.normal_strength = {0.6 * f, 0.2 * f};
  cb.shear_strength  = {0.8 * f, 0.2 * f};
  sim.install_parallel_bonds(pb, half(true));
  sim.install_contact_bonds(cb, half(false));
  auto s      = sim.settings();
  s.time_step = sim.critical_time_step() / 500;
  sim.set_settings(s);
  auto balance = [](const EnergyAccount &e) {
    return e.kinetic + e.strain + e.bond_strain + e.slip + e.dashpot + e.damping + e.bond_breakage -
           e.body_work - e.wall_work;
  };
  const double e0    = balance(sim.energy());
  double       worst = 0;
  for (int step = 0; step < 100 * 500; ++step)
    {
      sim.step();
      worst = std::max(worst, std::abs(balance(sim.energy()) - e0) / e0);
    }
  std::size_t broken[2][3] = {};
  for (std::size_t b = 0; b < sim.bonds().size(); ++b)
    ++broken[static_cast<int>(sim.bonds().kind[b])][static_cast<int>(sim.bonds().mode[b])];
  for (const int kind : {0, 1})
    for (const int mode : {1, 2})
      EXPECT_GT(broken[kind][mode], 0u) << "kind " << kind << ", mode " << mode;
  std::cout << "largest balance error " << worst << " of E0; released at breakage "
            << sim.energy().bond_breakage / e0 << " of E0\n";
  EXPECT_GT(sim.energy().bond_breakage, 0.2 * e0);
  EXPECT_LT(worst, 1e-3);
}

// A checkpoint of format version 1 (written before bonds existed: the 2D model
// of checkpoint_test.cc after 1400 steps) is still read: no bonds, no bond
// energy, and the run goes on; bonds can be installed afterwards.
TEST(BondCheckpoint, VersionOneCheckpointsAreStillRead)
{
  Simulation<2> sim;
  sim.restore_checkpoint(std::string(DEMFEM_SOURCE_DIR) + "/tests/dem/data/checkpoint_version1_2d.bin");
  EXPECT_EQ(sim.particles.size(), 144u);
  EXPECT_EQ(sim.n_steps(), 1400u);
  EXPECT_TRUE(sim.bonds().empty());
  EXPECT_EQ(sim.energy().bond_strain, 0.0);
  EXPECT_EQ(sim.energy().bond_breakage, 0.0);
  EXPECT_GT(sim.energy().kinetic, 0.0);
  const double t = sim.time();
  sim.run(20);
  EXPECT_GT(sim.time(), t);
  ParallelBondParameters p;
  p.normal_stiffness      = 1e9;
  p.shear_stiffness       = 1e9;
  p.tensile_strength.mean = 1e6;
  p.cohesion.mean         = 1e6;
  EXPECT_GT(sim.install_parallel_bonds(p), 0u);
  sim.run(20);
}

// Particles removed by hand between steps: the bonds find their particles
// again by id at the next rebuild, and the bonds of the removed particle are
// dropped. A row of 6 bonded particles (ids 1..6, 5 bonds) loses particle 3:
// the bonds 1-2, 4-5 and 5-6 remain, on the right particles.
TYPED_TEST(Bond, BondsFollowTheirParticlesWhenParticlesAreRemoved)
{
  constexpr int           dim = TypeParam::value;
  Simulation<dim>         sim;
  SimulationSettings<dim> s;
  s.time_step = dt;
  sim.set_settings(s);
  sim.materials = {linear_material(2e6, 1e6, 0.5, 0.0, density)};
  for (int k = 0; k < 6; ++k)
    sim.particles.add(Vector<dim>(2 * radius * k * Vector<dim>::Unit(0)), radius, density, 0, k + 1);
  BondSelection<dim> touching;
  touching.gap_ratio = 1e-9;
  ASSERT_EQ(sim.install_parallel_bonds(parallel_parameters(), touching), 5u);
  sim.run(3);
  ParticleStore<dim> kept;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    if (sim.particles.id[i] != 3)
      kept.add(sim.particles.position[i], sim.particles.radius[i], density, 0, sim.particles.id[i]);
  // Reversed, so that every local index changes.
  std::vector<std::uint32_t> reversed;
  for (std::size_t k = kept.size(); k-- > 0;)
    reversed.push_back(static_cast<std::uint32_t>(k));
  kept.permute(reversed);
  sim.particles = kept;
  sim.request_rebuild();
  sim.step();
  const auto &b = sim.bonds();
  ASSERT_EQ(b.size(), 3u);
  const std::vector<std::pair<std::uint64_t, std::uint64_t>> expected{{1, 2}, {4, 5}, {5, 6}};
  for (std::size_t k = 0; k < b.size(); ++k)
    {
      EXPECT_EQ(std::make_pair(b.id_i[k], b.id_j[k]), expected[k]);
      EXPECT_EQ(sim.particles.id[b.particle_i[k]], expected[k].first);
      EXPECT_EQ(sim.particles.id[b.particle_j[k]], expected[k].second);
      EXPECT_EQ(b.state[k], bond_state::intact);
    }
}

// Two touching particles (two_particles()) joined by an unbreakable contact
// bond with springs of its own: k_n = 1e4 N/m, k_s = 5e3 N/m, and
// `compression` in compression (< 0: k_n). Returns the bonds installed.
template <int dim>
std::size_t soft_contact_bond(Simulation<dim> &sim, const double compression)
{
  two_particles(sim, 0.0);
  ContactBondParameters p;
  p.normal_strength.mean  = 1e9;
  p.shear_strength.mean   = 1e9;
  p.normal_stiffness      = 1e4;
  p.shear_stiffness       = 5e3;
  p.compression_stiffness = compression;
  return sim.install_contact_bonds(p);
}

// A contact bond with its own stiffness (1e4 N/m against the contact's 1e6):
// pushed together at constant speed, the pair's force is that spring's,
// F = k u, and an overlap beyond the divergence guard's 0.5 R is the bond's
// to carry, not an error (a bonded membrane chain shortening).
TYPED_TEST(Bond, ContactBondWithItsOwnStiffnessCarriesLargeOverlaps)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  ASSERT_EQ(soft_contact_bond(sim, -1), 1u);
  EXPECT_EQ(sim.bonds().normal_stiffness[0], 1e4);
  EXPECT_EQ(sim.bonds().shear_stiffness[0], 5e3);
  const double v = 0.7 * radius / (2000 * dt); // 0.7 R of overlap in 2000 steps
  impose<dim>(sim, 2, Vector<dim>(-v * Vector<dim>::Unit(0)));
  EXPECT_NO_THROW(sim.run(2000));
  const std::size_t i2      = index_of(sim, 2);
  const double      overlap = 2 * radius -
                         (sim.particles.position[i2] - sim.particles.position[index_of(sim, 1)]).norm();
  EXPECT_GT(overlap, 0.6 * radius);
  EXPECT_NEAR(sim.particles.force[i2][0], 1e4 * overlap, 1e-6 * 1e4 * overlap);
  EXPECT_EQ(sim.bonds().state[0], bond_state::intact);
}

// A tie: a contact bond with no stiffness in compression (a membrane's link)
// resists separation with its normal stiffness, F = k_n gap, and lets the
// pair overlap without force; a checkpoint keeps both stiffnesses.
TYPED_TEST(Bond, TieResistsSeparationOnly)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  ASSERT_EQ(soft_contact_bond(sim, 0), 1u);
  const double v = 0.2 * radius / (1000 * dt);
  impose<dim>(sim, 2, Vector<dim>(v * Vector<dim>::Unit(0))); // apart
  sim.run(1000);
  const std::size_t i2  = index_of(sim, 2);
  auto              gap = [&] {
    return (sim.particles.position[index_of(sim, 2)] - sim.particles.position[index_of(sim, 1)]).norm() -
           2 * radius;
  };
  EXPECT_NEAR(sim.particles.force[i2][0], -1e4 * gap(), 1e-6 * 1e4 * gap());
  impose<dim>(sim, 2, Vector<dim>(-v * Vector<dim>::Unit(0))); // together, past contact
  sim.run(2000);
  EXPECT_LT(gap(), -0.1 * radius);
  EXPECT_EQ(sim.particles.force[index_of(sim, 2)][0], 0.0);
  const auto file = std::filesystem::temp_directory_path() / ("demfem_tie_" + std::to_string(dim) + ".bin");
  sim.save_checkpoint(file.string());
  Simulation<dim> again;
  again.restore_checkpoint(file.string());
  EXPECT_EQ(again.bonds().compression_stiffness.at(0), 0.0);
  EXPECT_EQ(again.bonds().normal_stiffness.at(0), 1e4);
}
