// The 3D triaxial test on crushable grains (fragment replacement,
// docs/breakage.md): breakage grows with the confining pressure, mass is
// conserved, the history does not depend on the thread count, and a run
// restarted from a checkpoint repeats the run bit for bit.
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <map>
#include <string>

using namespace study_test;

namespace
{
  const fs::path crushable_3d_deck = DEMFEM_SOURCE_DIR "/tests/studies/decks/triaxial_crushable_small.prm";
} // namespace

// A cylinder of some 200 spheres at 200 and 800 kPa to 5 % axial strain: more
// grains crush and Br and B are larger at the higher pressure, Br stays in
// [0, 1] and never falls along a history, and the mass of the particles at
// the end is that at the start to 1e-12 (fragments share their parent's mass).
TEST(CrushableTriaxial3D, BreakageGrowsWithPressureAndMassIsConserved)
{
  const fs::path dir     = run_deck_in(crushable_3d_deck, "crushable_3d", {});
  const auto     summary = read(dir / "summary.json");
  const auto     crushed = values(summary, "crushed grains");
  const auto     br      = values(summary, "relative breakage Br");
  const auto     b       = values(summary, "breakage index B");
  const auto     start   = values(summary, "particle mass at the start [kg]");
  const auto     end     = values(summary, "particle mass at the end [kg]");
  ASSERT_EQ(crushed.size(), 2u) << summary;
  ASSERT_EQ(end.size(), 2u) << summary;
  EXPECT_GT(crushed[1], 3 * crushed[0]);
  EXPECT_GT(crushed[0], 0.0);
  EXPECT_GT(br[1], 3 * br[0]);
  EXPECT_GT(b[1], b[0]);
  for (std::size_t k = 0; k < 2; ++k)
    {
      EXPECT_GT(br[k], 0.0);
      EXPECT_LT(br[k], 1.0);
      EXPECT_NEAR(end[k], start[k], 1e-12 * start[k]);
    }
  const auto rows = all_rows(dir / "confining_800kPa" / "history.csv");
  ASSERT_GT(rows.size(), 10u);
  for (std::size_t k = 1; k < rows.size(); ++k)
    {
      EXPECT_GE(rows[k].at("relative breakage Br [-]"), rows[k - 1].at("relative breakage Br [-]"));
      EXPECT_GE(rows[k].at("crushed grains [-]"), rows[k - 1].at("crushed grains [-]"));
    }
}

// The same run on one and on two threads: the history and gradation files
// are equal byte for byte, with grains crushed on the way. The particle loops
// run on one thread below dem::parallel_threshold (4096) particles: this
// cylinder has some 4500 spheres, consolidated for at most 2000 steps and
// loaded to 0.2 % strain at a weak grain strength.
TEST(CrushableTriaxial3D, OneAndTwoThreadsGiveTheSameHistory)
{
  const std::map<std::string, std::string> entries = {
      {"specimen width", "24e-3"},       {"specimen height", "40e-3"}, {"confining pressures", "800e3"},
      {"maximum stage steps", "2000"},   {"axial strain", "0.002"},    {"history interval", "20"},
      {"characteristic strength", "1e6"}};
  fs::path one, two;
  {
    Threads t(1);
    one = run_deck_in(crushable_3d_deck, "crushable_3d_threads_1", entries);
  }
  {
    Threads t(2);
    two = run_deck_in(crushable_3d_deck, "crushable_3d_threads_2", entries);
  }
  const auto summary = read(one / "summary.json");
  ASSERT_GT(values(summary, "particles").at(0), 4096.0) << summary;
  const auto a = read(one / "confining_800kPa" / "history.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == read(two / "confining_800kPa" / "history.csv"))
      << "the histories on 1 and 2 threads differ";
  EXPECT_EQ(read(one / "confining_800kPa" / "gradation.csv"),
            read(two / "confining_800kPa" / "gradation.csv"));
  const auto rows = all_rows(one / "confining_800kPa" / "history.csv");
  ASSERT_GT(rows.size(), 10u);
  EXPECT_GT(rows.back().at("crushed grains [-]"), 20.0) << summary;
}

// A run killed after its first checkpoint and restarted writes the same
// history, gradation curves and breakage numbers, bit for bit, as the run
// that was never interrupted.
TEST(CrushableTriaxial3D, RestartFromACheckpointRepeatsTheRun)
{
  const std::map<std::string, std::string> entries = {{"confining pressures", "800e3"},
                                                      {"axial strain", "0.03"}};
  const fs::path whole = run_deck_in(crushable_3d_deck, "crushable_3d_whole", entries);
  const fs::path dir   = run_killed_and_restarted(crushable_3d_deck, "crushable_3d_restarted", entries,
                                                  "20000");
  expect_same_results(whole, dir,
                      {"confining_800kPa/history.csv", "confining_800kPa/gradation.csv",
                       "confining_800kPa/fields.csv"},
                      {"crushed grains", "relative breakage Br", "breakage index B", "particles at the end",
                       "particle mass at the end [kg]"});
  EXPECT_GT(values(read(whole / "summary.json"), "crushed grains").at(0), 10.0);
}
