// Results do not depend on the number of threads (DESIGN.md section 2: no
// floating-point atomics, fixed summation order; dem/core/deterministic_reduction.h),
// and the automatic time step is the documented critical-step estimate. In 2D
// and 3D.
#include <dem/contact/force_model.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/core/thread_choice.h>
#include <dem/simulation.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class Determinism : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(Determinism, Dimensions);

  constexpr double radius  = 1e-3;
  constexpr double density = 2630;
  constexpr double g       = 9.81;

  /// What a run leaves: the particle state and the energy account.
  template <int dim>
  struct Result
  {
    std::vector<std::uint64_t> id;
    std::vector<Vector<dim>>   position, velocity;
    std::vector<Rotation<dim>> spin;
    EnergyAccount              energy;
    /// The walls' loads: force, moment, normal stiffness and contact count.
    std::vector<Vector<dim>>   wall_force;
    std::vector<Rotation<dim>> wall_moment;
    std::vector<double>        wall_stiffness;
    std::vector<std::size_t>   wall_contacts;
    double                     time = 0, time_step = 0;
    std::size_t                n_rebuilds = 0, n_pairs = 0, n_touching = 0, n_blocks = 0;
    int                        n_threads = 0;
  };

  /// The particles whose position, velocity or spin differ (same order).
  template <int dim>
  std::size_t n_different(const Result<dim> &a, const Result<dim> &b)
  {
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.id.size(); ++i)
      if (!(a.position[i] == b.position[i]) || !(a.velocity[i] == b.velocity[i]) || !(a.spin[i] == b.spin[i]))
        ++n;
    return n;
  }

  /// Whether the environment variable DEMFEM_KERNELS chooses the kernels.
  bool kernels_from_environment()
  {
    const char *env = std::getenv("DEMFEM_KERNELS");
    return env && *env;
  }

  /// Two runs agree to the bit: the particles' state, the energy account,
  /// the walls' loads, the time step and the neighbour list. `cause` names
  /// what differed between them.
  template <int dim>
  void expect_identical(const Result<dim> &a, const Result<dim> &b, const std::string &cause)
  {
    EXPECT_EQ(a.n_rebuilds, b.n_rebuilds);
    EXPECT_EQ(a.n_pairs, b.n_pairs);
    EXPECT_EQ(a.n_touching, b.n_touching);
    EXPECT_EQ(a.time_step, b.time_step);
    EXPECT_EQ(a.time, b.time);
    ASSERT_EQ(a.id, b.id);
    EXPECT_EQ(n_different(a, b), 0u) << "particles whose state depends on " << cause;
    EXPECT_EQ(a.energy.kinetic, b.energy.kinetic);
    EXPECT_EQ(a.energy.strain, b.energy.strain);
    EXPECT_EQ(a.energy.slip, b.energy.slip);
    EXPECT_EQ(a.energy.dashpot, b.energy.dashpot);
    EXPECT_EQ(a.energy.damping, b.energy.damping);
    EXPECT_EQ(a.energy.body_work, b.energy.body_work);
    EXPECT_EQ(a.energy.wall_work, b.energy.wall_work);
    EXPECT_EQ(a.wall_force, b.wall_force);
    EXPECT_EQ(a.wall_moment, b.wall_moment);
    EXPECT_EQ(a.wall_stiffness, b.wall_stiffness);
    EXPECT_EQ(a.wall_contacts, b.wall_contacts);
  }

  /**
   * A few thousand particles (radii 0.9 to 1 mm; 3136 discs, 2744 spheres) on a
   * jittered lattice of spacing 2.02 R in a box (floor and side walls), with
   * random velocities up to 0.5 m/s and spins, under gravity, friction 0.5,
   * dashpots at 10 % and local damping 0.1, automatic time step: 120 steps with
   * `n_threads` threads. The neighbour list holds 5066 (2D) and 5877 (3D)
   * pairs at the end, which the pair kernel cuts into at least 4 blocks (the
   * wall kernel takes the walls' contacts by the same blocks), and the
   * particle sums two blocks of particles;
   * the particles move enough to rebuild (and reorder) 34 and 32 times, and
   * 639 and 728 contacts touch at the end.
   */
  template <int dim>
  Result<dim> run_model(const int n_threads, const bool track_energies = true,
                        const std::string &checkpoint = "", const bool record_pair_forces = true,
                        const std::function<void(Simulation<dim> &)> &prepare = {},
                        const std::string                            &law     = "linear")
  {
    ThreadCount             threads(n_threads);
    SimulationSettings<dim> s;
    s.contact_law        = law;
    s.track_energies     = track_energies;
    s.record_pair_forces = record_pair_forces;
    s.gravity[up<dim>]   = -g;
    s.local_damping      = 0.1;
    s.reorder_interval   = 1;
    Simulation<dim> sim(s);
    const double    m = density * Dimension<dim>::volume(radius);
    const double    k = m * g / (1e-3 * radius);
    if (law == "hertz")
      {
        sim.materials.push_back(hertz_material(1e8, 0.3, 0.5, density));
        sim.materials.back().contact.set("normal damping ratio", 0.1);
      }
    else
      sim.materials.push_back(linear_material(2 * k, 2 * k, 0.5, 0.1, density));

    const int                              n_side  = dim == 2 ? 56 : 14;
    const double                           spacing = 2.02 * radius;
    std::mt19937                           rng(dim == 2 ? 2024 : 2025);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uint64_t                          id = 0;
    for (int a = 0; a < n_side; ++a)
      for (int b = 0; b < n_side; ++b)
        for (int c = 0; c < (dim == 2 ? 1 : n_side); ++c)
          {
            const double r = radius * (0.9 + 0.1 * unit(rng));
            Vector<dim>  x;
            x[0] = spacing * (a + 0.5) + 0.01 * radius * (2 * unit(rng) - 1);
            x[1] = spacing * (b + 0.5) + 0.01 * radius * (2 * unit(rng) - 1);
            if constexpr (dim == 3)
              x[2] = spacing * (c + 0.5) + 0.01 * radius * (2 * unit(rng) - 1);
            const std::size_t i = sim.particles.add(x, r, density, 0, ++id);
            for (int d = 0; d < dim; ++d)
              sim.particles.velocity[i][d] = 0.5 * (2 * unit(rng) - 1);
            for (int q = 0; q < n_rotations<dim>; ++q)
              sim.particles.spin[i][q] = 100 * (2 * unit(rng) - 1);
          }
    Vector<dim> upper = Vector<dim>::Constant(spacing * n_side);
    upper[up<dim>] *= 2;
    sim.walls = box_walls<dim>(Vector<dim>::Zero(), upper, 0, {"upper " + std::to_string(up<dim>)});
    sim.initialize();
    if (prepare)
      prepare(sim);
    if (checkpoint.empty())
      sim.run(120);
    else
      {
        // Halfway, through a checkpoint: the restored model carries on.
        sim.run(60);
        sim.save_checkpoint(checkpoint);
        sim.run(7);
        sim.restore_checkpoint(checkpoint);
        EXPECT_EQ(sim.settings().track_energies, track_energies) << "not kept by the checkpoint";
        sim.run(60);
      }

    Result<dim> r;
    r.n_threads = ThreadCount::in_parallel();
    r.id        = sim.particles.id;
    r.position  = sim.particles.position;
    r.velocity  = sim.particles.velocity;
    r.spin      = sim.particles.spin;
    for (const auto &w : sim.walls)
      {
        r.wall_force.push_back(w.force);
        r.wall_moment.push_back(w.moment);
        r.wall_stiffness.push_back(w.normal_stiffness);
        r.wall_contacts.push_back(w.n_contacts);
      }
    if (sim.settings().track_energies)
      r.energy = sim.energy();
    else
      {
        EXPECT_THROW(sim.energy(), std::logic_error);
        r.energy.kinetic = sim.kinetic_energy();
      }
    r.time       = sim.time();
    r.time_step  = sim.time_step();
    r.n_rebuilds = sim.n_rebuilds();
    r.n_pairs    = sim.contacts().size();
    r.n_blocks   = sim.contacts().n_blocks();
    r.n_touching = sim.n_touching();
    return r;
  }
} // namespace

// One, two and three threads give the same bits: positions, velocities and
// spins compared with ==, in the same (deterministic) order of the arrays, and
// the energy account, the walls' loads and the time step too. (Three threads split the kernel's
// blocks into shares of other sizes, ContactList::thread_shares.)
TYPED_TEST(Determinism, OneTwoAndThreeThreadsGiveIdenticalResults)
{
  constexpr int     dim = TypeParam::value;
  const Result<dim> one = run_model<dim>(1);
  ASSERT_EQ(one.n_threads, 1);

  // The model exercises what it should: several blocks of contacts and of
  // particles in the reductions, rebuilds with reordering, many contacts.
  EXPECT_GT(one.n_pairs, 2 * reduction_block);
  EXPECT_GE(one.n_blocks, 4u);
  EXPECT_GT(one.id.size(), reduction_block);
  EXPECT_GE(one.n_rebuilds, 3u);
  EXPECT_GT(one.n_touching, one.id.size() / 10);
  std::size_t wall_touching = 0;
  for (const auto n : one.wall_contacts)
    wall_touching += n;
  EXPECT_GT(wall_touching, 20u);

  for (const int threads : {2, 3})
    {
      SCOPED_TRACE(std::to_string(threads) + " threads");
      const Result<dim> other = run_model<dim>(threads);
      ASSERT_EQ(other.n_threads, threads);
      expect_identical(one, other, "the thread count");
    }
}

// The contact-force kernels compiled for each instruction set
// (dem/contact/force_model_variants.cc; "native" in a DEMFEM_NATIVE build)
// give the same bits, linear and Hertz, with the energy terms and the walls: on
// this processor at least the baseline x86-64 kernels and one with wider
// vectors, AVX2 or AVX-512.
TYPED_TEST(Determinism, EveryInstructionSetOfTheKernelsGivesTheSameBits)
{
  constexpr int                  dim      = TypeParam::value;
  const std::vector<std::string> variants = kernel_variants_available();
  EXPECT_EQ(variants.back(), "baseline");
  if (variants.size() < 2) // (not x86-64, or an x86-64 processor without AVX2)
    GTEST_SKIP() << "this processor runs only the kernels " << variants.front();
  if (!kernels_from_environment())
    {
      EXPECT_EQ(kernel_variant(), variants.front()) << "not the fastest by default";
    }
  // The default kernels again at the end, whatever fails on the way.
  struct Restore
  {
    ~Restore() { set_kernel_variant(""); }
  } restore;
  for (const std::string law : {"linear", "hertz"})
    {
      set_kernel_variant("baseline");
      const Result<dim> ref = run_model<dim>(1, true, "", true, {}, law);
      EXPECT_GE(ref.n_rebuilds, 3u);
      EXPECT_GT(ref.n_touching, ref.id.size() / 10);
      for (const auto &v : variants)
        {
          SCOPED_TRACE(law + " law, kernels " + v);
          set_kernel_variant(v);
          EXPECT_EQ(kernel_variant(), v);
          const Result<dim> other = run_model<dim>(v == variants.front() ? 2 : 1, true, "", true, {}, law);
          expect_identical(ref, other, "the instruction set");
        }
    }
  set_kernel_variant("");
  if (!kernels_from_environment())
    {
      EXPECT_EQ(kernel_variant(), variants.front());
    }
}

// A name that is not one of the kernels is refused, naming those there are,
// and the kernels in use stay.
TEST(KernelVariants, AnUnknownNameIsRefusedWithTheChoices)
{
  const std::string before = kernel_variant();
  try
    {
      set_kernel_variant("sse9");
      FAIL() << "no error";
    }
  catch (const std::invalid_argument &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("unknown kernels 'sse9'"), std::string::npos) << what;
      EXPECT_NE(what.find("baseline"), std::string::npos) << what;
      EXPECT_NE(what.find("avx512"), std::string::npos) << what;
    }
  EXPECT_EQ(kernel_variant(), before);
}

// The environment variable DEMFEM_KERNELS chooses the kernels; a name it
// cannot use is an error that names the variable.
TEST(KernelVariants, TheEnvironmentChoosesTheKernels)
{
  const char       *before = std::getenv("DEMFEM_KERNELS");
  const std::string kept   = before ? before : "";
  ::setenv("DEMFEM_KERNELS", "baseline", 1);
  set_kernel_variant("");
  EXPECT_EQ(kernel_variant(), "baseline");
  ::setenv("DEMFEM_KERNELS", "sse9", 1);
  try
    {
      set_kernel_variant("");
      FAIL() << "no error";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("environment variable DEMFEM_KERNELS: unknown kernels 'sse9'"),
                std::string::npos)
          << e.what();
    }
  if (before)
    ::setenv("DEMFEM_KERNELS", kept.c_str(), 1);
  else
    ::unsetenv("DEMFEM_KERNELS");
  set_kernel_variant("");
  EXPECT_EQ(kernel_variant(), kernels_from_environment() ? kept : kernel_variants_available().front());
}

// The executable's thread choice switches between three threads and one while
// the model runs (here before nearly every step): not a bit changes.
TYPED_TEST(Determinism, ThreadsChosenWhileTheModelRunsChangeNoBit)
{
  constexpr int           dim = TypeParam::value;
  const Result<dim>       one = run_model<dim>(1);
  ThreadCount             outer(omp_get_max_threads());
  ThreadChooser::Settings often;
  often.interval            = 0;
  often.window              = 0;
  often.min_steps           = 1;
  int               choices = 0;
  const Result<dim> chosen  = run_model<dim>(3, true, "", true, [&](Simulation<dim> &) {
    choose_threads_by_measuring(true, often);
  });
  ASSERT_NE(thread_chooser(), nullptr);
  choices = thread_chooser()->choices();
  choose_threads_by_measuring(false);
  EXPECT_EQ(thread_chooser(), nullptr);
  EXPECT_GE(choices, 30); // three steps a choice: all threads, one, the choice
  ASSERT_EQ(one.id, chosen.id);
  EXPECT_EQ(n_different(one, chosen), 0u) << "particles whose state depends on the threads chosen";
  EXPECT_EQ(one.energy.kinetic, chosen.energy.kinetic);
  EXPECT_EQ(one.energy.dashpot, chosen.energy.dashpot);
  EXPECT_EQ(one.wall_force, chosen.wall_force);
}

// Without the energy account (SimulationSettings::track_energies off) the
// particles move the same to the bit, with one thread and with two, the
// kinetic energy is still there and the account itself is refused; a
// checkpoint keeps the setting.
TYPED_TEST(Determinism, EnergyAccountOffChangesNoBitOfTheMotion)
{
  constexpr int     dim = TypeParam::value;
  const Result<dim> on  = run_model<dim>(1);
  for (const int threads : {1, 2})
    {
      const Result<dim> off = run_model<dim>(threads, false);
      ASSERT_EQ(on.id, off.id);
      EXPECT_EQ(n_different(on, off), 0u) << threads << " thread(s)";
      EXPECT_EQ(on.energy.kinetic, off.energy.kinetic);
      EXPECT_EQ(on.n_touching, off.n_touching);
      EXPECT_GT(on.energy.slip, 0.0); // the model has something to leave out
    }
  const std::string file = (std::filesystem::temp_directory_path() /
                            ("demfem_energy_off_" + std::to_string(dim) + ".ckpt"))
                               .string();
  const Result<dim> restored = run_model<dim>(1, false, file); // refuses energy() after the restore
  ASSERT_EQ(on.id, restored.id);
  EXPECT_EQ(n_different(on, restored), 0u) << "through the checkpoint";
  EXPECT_EQ(on.energy.kinetic, restored.energy.kinetic);
  std::remove(file.c_str());
}

// The automatic time step (estimate_time_step(), DESIGN.md section 3): the
// critical step of each body, min(sqrt(m / k_tran), sqrt(I / k_rot)), with
// k_tran = sum over its contacts of k_n + k_s and k_rot = sum of k_s r^2, but
// at least one reference contact (k_tran >= k_n + k_s, k_rot >= (k_n + k_s) r^2 / 2,
// the rotational share taken as half the sum); time_step() = safety x that.
// A particle resting on a floor: its contact has the series stiffnesses of the
// particle's and the wall's springs, k = k_p k_w / (k_p + k_w). Then
//   2D (I = m r^2 / 2):  sqrt(I / k_rot) = sqrt(m / (k_n + k_s)), the same as
//                        the translational step;
//   3D (I = 2 m r^2 / 5): sqrt(I / k_rot) = sqrt(0.8 m / (k_n + k_s)), which is
//                        smaller: a sphere's rotational step governs.
// Squeezed between floor and ceiling (two contacts), k_tran = 2 (k_n + k_s) and
// k_rot = 2 k_s r^2, and the translational step sqrt(m / (2 (k_n + k_s)))
// governs in both.
TYPED_TEST(Determinism, AutomaticTimeStepIsTheCriticalStepOfTheContacts)
{
  constexpr int dim = TypeParam::value;
  // Particle and wall springs of different stiffness, k_s != k_n: the contact
  // has k_n = 2e6 6e6 / 8e6 = 1.5e6 N/m and k_s = 1e6 3e6 / 4e6 = 0.75e6 N/m. (A
  // contact between two such particles, k_n + k_s = 1.5e6, is softer, so the
  // reference contact is the wall's.)
  const double kn_p = 2e6, ks_p = 1e6, kn_w = 6e6, ks_w = 3e6;
  const double kn = kn_p * kn_w / (kn_p + kn_w), ks = ks_p * ks_w / (ks_p + ks_w);
  for (const bool ceiling : {false, true})
    {
      SCOPED_TRACE(ceiling ? "floor and ceiling" : "floor");
      Simulation<dim> sim;
      sim.materials.push_back(linear_material(kn_p, ks_p, 0.5, 0.0, density));
      sim.materials.push_back(linear_material(kn_w, ks_w, 0.5, 0.0, density));
      Vector<dim> x = Vector<dim>::Zero();
      x[up<dim>]    = 0.999 * radius; // overlapping the floor by 0.1 % of R
      sim.particles.add(x, radius, density, 0, 1);
      sim.walls.push_back(floor_wall<dim>(1.0, 1));
      if (ceiling)
        {
          Wall<dim> top     = floor_wall<dim>(1.0, 1);
          top.name          = "ceiling";
          Vector<dim> shift = Vector<dim>::Zero();
          shift[up<dim>]    = 1.998 * radius;
          top.velocity      = shift;
          top.move(1.0); // moved up by 1.998 R: the particle overlaps it by 0.1 % of R
          top.velocity.setZero();
          sim.walls.push_back(top);
        }
      sim.initialize();
      const double m = sim.particles.mass[0], inertia = sim.particles.inertia[0];
      const double r = radius;
      double       expected;
      if (!ceiling)
        {
          const double translational = std::sqrt(m / (kn + ks));
          const double rotational    = std::sqrt(inertia / (0.5 * (kn + ks) * r * r));
          if constexpr (dim == 2)
            EXPECT_NEAR(rotational, translational, 1e-14 * translational);
          else
            EXPECT_NEAR(rotational, std::sqrt(0.8 * m / (kn + ks)), 1e-14 * rotational);
          expected = std::min(translational, rotational);
        }
      else
        {
          expected = std::sqrt(m / (2 * (kn + ks)));
          EXPECT_LT(expected, std::sqrt(inertia / (2 * ks * r * r)));
        }
      EXPECT_NEAR(sim.critical_time_step(), expected, 1e-12 * expected);
      EXPECT_NEAR(sim.time_step(), sim.settings().time_step_safety * expected, 1e-12 * expected);
    }
}

// The pair kernel adds each pair's force and moments straight into the two
// particles' sums (ContactList's blocks), and the wall kernel the walls'
// forces. At every step those sums, before damping, are what the recorded
// pair forces give: + F on the first particle, - F on the second, the
// moments l n x F with the lever arms to the middle of the overlap, plus
// gravity and the walls' forces, to rounding (1e-12 of the largest force and
// moment), on two threads. Each wall's load is minus the sum of its contacts'
// forces, its moment about its centre that of those forces, with their
// normal stiffnesses and number (to rounding: 1e-12 of the sum of the
// terms' magnitudes).
TYPED_TEST(Determinism, ParticleSumsAreThePairForces)
{
  constexpr int dim         = TypeParam::value;
  double        worst_force = 0, worst_moment = 0, worst_wall = 0;
  std::size_t   checked = 0, touching = 0, wall_touching = 0;
  bool          wall_count_differs = false;
  run_model<dim>(2, true, "", true, [&](Simulation<dim> &model) {
    model.add_hook(HookPoint::post_force, [&](Simulation<dim> &sim) {
      const auto                &p     = sim.particles;
      const auto                &c     = sim.contacts();
      const auto                &force = c.pair_forces();
      std::vector<Vector<dim>>   f(p.size());
      std::vector<Rotation<dim>> m(p.size(), Rotation<dim>::Zero());
      for (std::size_t i = 0; i < p.size(); ++i)
        f[i] = p.mass[i] * sim.settings().gravity;
      for (std::size_t k = 0; k < c.size(); ++k)
        if (c.touching[k])
          {
            const std::uint32_t i = c.pairs.row_of[k], j = c.pairs.column[k];
            const Vector<dim>   d    = p.position[j] - p.position[i];
            const double        dist = d.norm();
            const Vector<dim>   n    = d / dist;
            const double        u    = p.radius[i] + p.radius[j] - dist;
            const Rotation<dim> nxf  = Dimension<dim>::cross(n, force[k]);
            f[i] += force[k];
            f[j] -= force[k];
            m[i] += (p.radius[i] - 0.5 * u) * nxf;
            m[j] += (p.radius[j] - 0.5 * u) * nxf;
            ++touching;
          }
      const auto                &w = sim.wall_contacts();
      std::vector<Vector<dim>>   wall_f(sim.walls.size(), Vector<dim>::Zero());
      std::vector<Rotation<dim>> wall_m(sim.walls.size(), Rotation<dim>::Zero());
      std::vector<double>        wall_k(sim.walls.size(), 0.0);
      std::vector<std::size_t>   wall_n(sim.walls.size(), 0);
      std::vector<double>        scale_f(sim.walls.size(), 0.0), scale_m(sim.walls.size(), 0.0);
      for (std::size_t k = 0; k < w.size(); ++k)
        if (w.touching[k])
          {
            const std::uint32_t i = w.particle[k];
            f[i] += w.force[k];
            m[i] += Dimension<dim>::cross(Vector<dim>(w.contact_point[k] - p.position[i]), w.force[k]);
            const auto         &wall  = sim.walls[w.wall[k]];
            const Rotation<dim> arm_f = Dimension<dim>::cross(Vector<dim>(w.contact_point[k] - wall.centre),
                                                              w.force[k]);
            wall_f[w.wall[k]] -= w.force[k];
            wall_m[w.wall[k]] -= arm_f;
            scale_f[w.wall[k]] += w.force[k].norm();
            scale_m[w.wall[k]] += arm_f.norm();
            wall_k[w.wall[k]] += w.normal_stiffness[k];
            ++wall_n[w.wall[k]];
          }
      for (std::size_t v = 0; v < sim.walls.size(); ++v)
        {
          const auto &wall = sim.walls[v];
          if (wall_n[v] == 0)
            {
              wall_count_differs = wall_count_differs || wall.n_contacts != 0 ||
                                   wall.force != Vector<dim>::Zero() || wall.normal_stiffness != 0;
              continue;
            }
          worst_wall = std::max(worst_wall, (wall.force - wall_f[v]).norm() / scale_f[v]);
          worst_wall = std::max(worst_wall, Rotation<dim>(wall.moment - wall_m[v]).norm() / scale_m[v]);
          worst_wall = std::max(worst_wall, std::abs(wall.normal_stiffness - wall_k[v]) / wall_k[v]);
          wall_count_differs = wall_count_differs || wall.n_contacts != wall_n[v];
          wall_touching += wall_n[v];
        }
      double f_max = 0, m_max = 0, df = 0, dm = 0;
      for (std::size_t i = 0; i < p.size(); ++i)
        {
          f_max = std::max(f_max, f[i].norm());
          m_max = std::max(m_max, Rotation<dim>(m[i]).norm());
          df    = std::max(df, (p.force[i] - f[i]).norm());
          dm    = std::max(dm, Rotation<dim>(p.moment[i] - m[i]).norm());
        }
      worst_force  = std::max(worst_force, df / f_max);
      worst_moment = std::max(worst_moment, dm / m_max);
      ++checked;
    });
  });
  EXPECT_EQ(checked, 120u);
  EXPECT_GT(touching, 120u * 100);
  EXPECT_LT(worst_force, 1e-12);
  EXPECT_LT(worst_moment, 1e-12);
  EXPECT_GT(wall_touching, 120u * 20);
  EXPECT_LT(worst_wall, 1e-12);
  EXPECT_FALSE(wall_count_differs);
}

// Without the record of the pair forces (SimulationSettings::record_pair_forces
// off) the particles move the same to the bit, on one thread and on two, and
// what reads the pair forces refuses.
TYPED_TEST(Determinism, PairForceRecordOffChangesNoBitOfTheMotion)
{
  constexpr int     dim = TypeParam::value;
  const Result<dim> on  = run_model<dim>(1);
  for (const int threads : {1, 2})
    {
      bool              refused = false;
      const Result<dim> off     = run_model<dim>(threads, true, "", false, [&](Simulation<dim> &sim) {
        try
          {
            sim.contacts().pair_forces();
          }
        catch (const std::logic_error &)
          {
            refused = true;
          }
      });
      EXPECT_TRUE(refused);
      ASSERT_EQ(on.id, off.id);
      EXPECT_EQ(n_different(on, off), 0u) << threads << " thread(s)";
      EXPECT_EQ(on.energy.strain, off.energy.strain);
    }
}
