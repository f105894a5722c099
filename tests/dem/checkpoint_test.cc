// Checkpoints: a run restarted from one continues bit for bit.
#include <dem/contact/rolling_linear_law.h>
#include <dem/simulation.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

using namespace dem;
using namespace dem::testing;
namespace fs = std::filesystem;

namespace
{
  template <typename Dim>
  class Checkpoint : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(Checkpoint, Dimensions);

  /**
   * A few hundred particles with random velocities and spins falling in a box
   * whose right wall moves in and spins a little: rolling resistance (rolling
   * history), friction (shear history), dashpots, local damping, reordering at
   * every rebuild, automatic time step.
   */
  template <int dim>
  void build(Simulation<dim> &sim)
  {
    const double            r = 1e-3;
    SimulationSettings<dim> s;
    s.contact_law = "rrlinear";
    // Spheres are light for these springs: strong gravity packs them within the run.
    s.gravity[up<dim>] = dim == 2 ? -9.81 : -300;
    s.local_damping    = 0.1;
    s.reorder_interval = 1;
    sim.set_settings(s);
    Material m = linear_material(1e5, 1e5, 0.5, 0.1);
    m.contact.set("rolling friction", 0.1);
    m.contact.fill_defaults(RollingLinearLaw::entries());
    sim.materials      = {m};
    const double side  = 0.03;
    sim.walls          = box_walls<dim>(Vector<dim>::Zero(), Vector<dim>::Constant(side), 0);
    Wall<dim> &piston  = sim.walls[sim.wall_index("upper 0")];
    piston.velocity[0] = -0.05;
    std::mt19937                           rng(dim == 2 ? 5 : 6);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const int                              per_side = dim == 2 ? 12 : 6;
    std::uint64_t                          id       = 0;
    for (int a = 0; a < per_side; ++a)
      for (int b = 0; b < per_side; ++b)
        for (int c = 0; c < (dim == 2 ? 1 : per_side); ++c)
          {
            Vector<dim> x;
            x[0] = 2.05e-3 * (a + 1);
            x[1] = 2.05e-3 * (b + 1);
            if constexpr (dim == 3)
              x[2] = 2.05e-3 * (c + 1);
            x[up<dim>] -= 1e-3;
            const auto i = sim.particles.add(x, r * (0.8 + 0.2 * unit(rng)), 2630, 0, ++id);
            for (int d = 0; d < dim; ++d)
              sim.particles.velocity[i][d] = 0.05 * (2 * unit(rng) - 1);
            for (int q = 0; q < n_rotations<dim>; ++q)
              sim.particles.spin[i][q] = 10 * (2 * unit(rng) - 1);
          }
    sim.initialize();
  }

  template <int dim>
  void expect_identical(const Simulation<dim> &a, const Simulation<dim> &b)
  {
    ASSERT_EQ(a.particles.id, b.particles.id);
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(a.n_steps(), b.n_steps());
    EXPECT_EQ(a.n_rebuilds(), b.n_rebuilds());
    EXPECT_EQ(a.time_step(), b.time_step());
    std::size_t different = 0;
    for (std::size_t i = 0; i < a.particles.size(); ++i)
      different += !(a.particles.position[i] == b.particles.position[i]) ||
                   !(a.particles.velocity[i] == b.particles.velocity[i]) ||
                   !(a.particles.spin[i] == b.particles.spin[i]);
    EXPECT_EQ(different, 0u);
    const auto ea = a.energy(), eb = b.energy();
    EXPECT_EQ(ea.kinetic, eb.kinetic);
    EXPECT_EQ(ea.strain, eb.strain);
    EXPECT_EQ(ea.slip, eb.slip);
    EXPECT_EQ(ea.damping, eb.damping);
    EXPECT_EQ(ea.wall_work, eb.wall_work);
    for (std::size_t w = 0; w < a.walls.size(); ++w)
      {
        EXPECT_EQ(a.walls[w].displacement, b.walls[w].displacement);
        EXPECT_EQ(a.walls[w].force, b.walls[w].force);
      }
  }
} // namespace

// 3000 steps straight, against 1400 steps, a checkpoint, a fresh model restored
// from it and 1600 more: the same bits everywhere.
TYPED_TEST(Checkpoint, RestartContinuesBitForBit)
{
  constexpr int   dim  = TypeParam::value;
  const fs::path  file = fs::temp_directory_path() / ("demfem_checkpoint_" + std::to_string(dim) + ".bin");
  Simulation<dim> straight;
  build(straight);
  straight.run(3000);

  Simulation<dim> first;
  build(first);
  first.run(1400);
  first.save_checkpoint(file.string());
  const std::size_t touching_at_checkpoint = first.n_touching();
  const std::size_t rebuilds_before        = first.n_rebuilds();
  Simulation<dim>   restarted;
  restarted.restore_checkpoint(file.string());
  restarted.run(1600);
  EXPECT_GT(straight.n_rebuilds(), rebuilds_before + 2); // the restart rebuilt and reordered
  EXPECT_GT(touching_at_checkpoint, 10u);                // shear and rolling history were saved
  expect_identical(straight, restarted);
}

// A file that is not a checkpoint, a truncated one and one of the other
// dimension are refused with a message naming the file.
TYPED_TEST(Checkpoint, DamagedOrForeignFilesAreRefused)
{
  constexpr int  dim  = TypeParam::value;
  const fs::path file = fs::temp_directory_path() / ("demfem_checkpoint_bad_" + std::to_string(dim) + ".bin");
  Simulation<dim> sim;
  build(sim);
  sim.run(10);
  auto saved = [&] {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  sim.save_checkpoint(file.string());
  const std::string bytes   = saved();
  auto              refused = [&](const std::string &content, const std::string &why) {
    std::ofstream(file, std::ios::binary) << content;
    Simulation<dim> other;
    try
      {
        other.restore_checkpoint(file.string());
        ADD_FAILURE() << "accepted: " << why;
      }
    catch (const std::runtime_error &e)
      {
        EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
      }
  };
  refused("a text file", "not a demfem checkpoint");
  refused(bytes.substr(0, bytes.size() / 2), "ends early");
  Simulation<5 - dim> foreign;
  build(foreign);
  foreign.save_checkpoint(file.string());
  refused(saved(), "another dimension");
}

// Checkpoints of format versions 1 (walls without radial motion), 2
// (without bonds) and 4 (without clumps), written by the model of this file
// after 1400 steps, are
// still read: the state is the one a run of this build reaches in 1400 steps
// (up to round-off of another compilation), and it continues as a file of the
// current version written from it does.
TEST(CheckpointFormat, OlderVersionsAreRead)
{
  for (const char *name : {"checkpoint_v1_3d.bin", "checkpoint_v2_3d.bin", "checkpoint_v4_3d.bin"})
    {
      SCOPED_TRACE(name);
      Simulation<3> old;
      old.restore_checkpoint(std::string(DEMFEM_SOURCE_DIR "/tests/dem/data/") + name);
      Simulation<3> fresh;
      build(fresh);
      fresh.run(1400);
      EXPECT_EQ(old.n_steps(), 1400u);
      ASSERT_EQ(old.particles.size(), fresh.particles.size());
      ASSERT_EQ(old.walls.size(), fresh.walls.size());
      std::vector<Vector<3>> by_id(fresh.particles.size() + 1);
      for (std::size_t i = 0; i < fresh.particles.size(); ++i)
        by_id[fresh.particles.id[i]] = fresh.particles.position[i];
      double worst = 0;
      for (std::size_t i = 0; i < old.particles.size(); ++i)
        worst = std::max(worst, (old.particles.position[i] - by_id[old.particles.id[i]]).norm());
      EXPECT_LT(worst, 1e-9);
      for (const auto &w : old.walls)
        EXPECT_EQ(w.radial_velocity, 0.0);
      EXPECT_EQ(old.bonds().size(), 0u);

      const fs::path now = fs::temp_directory_path() / "demfem_checkpoint_from_older.bin";
      old.save_checkpoint(now.string());
      Simulation<3> again;
      again.restore_checkpoint(now.string());
      old.run(500);
      again.run(500);
      expect_identical(old, again);
    }
}

// A checkpoint of format 5 with a breakage event (three discs in a row on the
// x axis, parallel-bonded, the third pulled away until its bond broke; the
// events had no bond axis and radius then): read, the event gets the bond's
// radius and the axis from the particles (+x), the energy account is on, and
// a file of the current version keeps them.
TEST(CheckpointFormat, OlderBreakageEventsGetTheCrackGeometry)
{
  Simulation<2> old;
  old.restore_checkpoint(DEMFEM_SOURCE_DIR "/tests/dem/data/checkpoint_v5_crack_2d.bin");
  EXPECT_TRUE(old.settings().track_energies);
  ASSERT_EQ(old.bonds().size(), 2u);
  ASSERT_EQ(old.breakage_events().size(), 1u);
  const auto &e = old.breakage_events()[0];
  EXPECT_EQ(e.bond, 1u);
  EXPECT_EQ(e.mode, BreakageMode::tension);
  EXPECT_EQ(e.id_i, 2u);
  EXPECT_EQ(e.id_j, 3u);
  EXPECT_EQ(e.radius, old.bonds().radius[1]);
  EXPECT_EQ(e.radius, 1e-3);
  EXPECT_EQ(e.normal, Vector<2>(1, 0));

  const fs::path now = fs::temp_directory_path() / "demfem_checkpoint_crack_v6.bin";
  old.save_checkpoint(now.string());
  Simulation<2> again;
  again.restore_checkpoint(now.string());
  ASSERT_EQ(again.breakage_events().size(), 1u);
  EXPECT_EQ(again.breakage_events()[0].radius, e.radius);
  EXPECT_EQ(again.breakage_events()[0].normal, e.normal);
  EXPECT_EQ(again.breakage_events()[0].time, e.time);
}
