// A stage that deletes the particles outside a profile (PFC's ball delete: an
// assembly cut to a slope) or inside a polygon (a tunnel dug out).
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <map>
#include <set>

namespace fs = std::filesystem;
using namespace study_test;

namespace
{
  constexpr std::size_t n_particles = 160;

  /// Discs settled under gravity in a box (2000 steps), then a stage 'cut' of
  /// 1000 steps with `cut` (entries of the stage).
  std::string deposit_deck(const fs::path &dir, const std::string &cut)
  {
    std::string ids;
    for (std::size_t k = 1; k <= n_particles; ++k)
      ids += (k > 1 ? ", " : "") + std::to_string(k);
    return R"(
set dimension = 2
set materials = sand
set walls = box
set stages = settle, cut
subsection simulation
  set gravity = 0, -9.81
  set local damping = 0.7
end
subsection material sand
  set normal stiffness = 1e6
  set shear stiffness = 1e6
  set friction = 0.4
end
subsection wall box
  set type = box
  set points = 0, 0; 0.04, 0.05
  set material = sand
end
subsection particles
  set count = )" +
           std::to_string(n_particles) + R"(
  set minimum radius = 0.8e-3
  set maximum radius = 1.2e-3
  set region = 0, 0; 0.04, 0.05
  set material = sand
end
subsection stage settle
  set maximum steps = 2000
end
subsection stage cut
  set maximum steps = 1000
)" + cut + R"(
end
subsection run
  set output directory = )" +
           dir.string() + R"(
  set trajectory ids = )" +
           ids + R"(
  set trajectory interval = 1000
  set progress interval = 0
end
)";
  }

  /// Inside the slope profile of the first test: below its crest (y = 0.03 up
  /// to x = 0.01) and its face (down at 1:2 to the right wall).
  bool inside_trapezoid(const double x, const double y) { return y < 0.03 - 0.5 * std::max(0.0, x - 0.01); }

  struct Cut
  {
    std::map<std::uint64_t, std::pair<double, double>> at_cut; ///< every particle at the cut
    std::set<std::uint64_t>                            after;  ///< the ids left after it
    std::string                                        summary;
  };

  Cut run_cut(const std::string &name, const std::string &entries)
  {
    const fs::path dir = fresh_dir(name);
    std::ofstream(dir / "deck.prm") << deposit_deck(dir, entries);
    EXPECT_EQ(studies::run_deck((dir / "deck.prm").string()), 0);
    // The rows at step 2000 (the end of 'settle', the moment of the cut) and
    // at step 3000 (the end).
    Cut              c;
    const auto       rows = all_rows(dir / "trajectories.csv");
    std::set<double> times;
    for (const auto &r : rows)
      times.insert(r.at("time [s]"));
    EXPECT_EQ(times.size(), 4u); // steps 0, 1000, 2000, 3000
    const double t_end = *times.rbegin(), t_cut = *std::next(times.rbegin());
    for (const auto &r : rows)
      {
        const auto id = static_cast<std::uint64_t>(r.at("id"));
        if (r.at("time [s]") == t_cut)
          c.at_cut[id] = {r.at("x [m]"), r.at("y [m]")};
        if (r.at("time [s]") == t_end)
          c.after.insert(id);
      }
    c.summary = read(dir / "summary.json");
    return c;
  }
} // namespace

// The settled bed (about 0.035 m deep) cut to a slope: a crest 0.03 m high
// up to x = 0.01, a face down at 1:2 to the right wall. Exactly the particles
// whose centres were outside the profile at the cut are gone; the mass is
// conserved (left + deleted = the bed's, as the same deck without the cut has it).
TEST(StageDeletion, DeleteOutsideCutsTheBedToTheProfile)
{
  const Cut cut = run_cut("stage_delete_outside",
                          "  set delete outside = 0, 0; 0.04, 0; 0.04, 0.015; 0.01, 0.03; 0, 0.03");
  ASSERT_EQ(cut.at_cut.size(), n_particles);
  std::size_t outside = 0;
  for (const auto &[id, x] : cut.at_cut)
    {
      const bool in = inside_trapezoid(x.first, x.second);
      outside += !in;
      EXPECT_EQ(cut.after.count(id), in ? 1u : 0u)
          << "particle " << id << " at " << x.first << ", " << x.second;
    }
  EXPECT_GT(outside, 20u);
  EXPECT_GT(cut.after.size(), 60u);
  EXPECT_EQ(values(cut.summary, "particles")[0], cut.after.size());
  EXPECT_EQ(values(cut.summary, "particles deleted")[1], outside);

  const Cut    none  = run_cut("stage_delete_none", "");
  const double whole = values(none.summary, "particle mass [kg]")[0];
  const double left  = values(cut.summary, "particle mass [kg]")[0],
               gone  = values(cut.summary, "mass deleted [kg]")[1];
  EXPECT_GT(gone, 0.1 * whole);
  // to the ten digits of the summary's numbers (ParticleRemoval checks it to round-off)
  EXPECT_NEAR(left + gone, whole, 2e-9 * whole);
  EXPECT_EQ(values(none.summary, "particles deleted")[1], 0);
}

// A square dug out of the bed: the particles inside it go, the others stay.
TEST(StageDeletion, DeleteInsideDigsAnOpening)
{
  const Cut   cut    = run_cut("stage_delete_inside",
                               "  set delete inside = 0.015, 0.005; 0.025, 0.005; 0.025, 0.015; 0.015, 0.015");
  std::size_t inside = 0;
  for (const auto &[id, x] : cut.at_cut)
    {
      const bool in = x.first > 0.015 && x.first < 0.025 && x.second > 0.005 && x.second < 0.015;
      inside += in;
      EXPECT_EQ(cut.after.count(id), in ? 0u : 1u) << "particle " << id;
    }
  EXPECT_GT(inside, 5u);
}

TEST(StageDeletion, APolygonOfTwoPointsIsRefused)
{
  const fs::path dir = fresh_dir("stage_delete_bad");
  std::ofstream(dir / "deck.prm") << deposit_deck(dir, "  set delete outside = 0, 0; 0.04, 0");
  const std::string what = deck_file_error(dir / "deck.prm");
  EXPECT_NE(what.find("section 'stage cut'"), std::string::npos) << what;
  EXPECT_NE(what.find("key 'delete outside'"), std::string::npos) << what;
  EXPECT_NE(what.find("at least three points"), std::string::npos) << what;
}

// A polygon that takes every particle (in 3D a profile given in x, y instead
// of x, z can) stops the run with the stage and the count.
TEST(StageDeletion, DeletingEveryParticleIsRefused)
{
  const fs::path dir = fresh_dir("stage_delete_all");
  std::ofstream(dir / "deck.prm") << deposit_deck(dir, "  set delete inside = -1, -1; 1, -1; 1, 1; -1, 1");
  const std::string what = deck_file_error(dir / "deck.prm");
  EXPECT_NE(what.find("stage 'cut'"), std::string::npos) << what;
  EXPECT_NE(what.find("delete all " + std::to_string(n_particles) + " particles"), std::string::npos) << what;
}
