// The 2D biaxial test on crushable grains made of agglomerates of bonded
// pebbles (docs/breakage.md): breakage grows with the confining pressure and
// along the loading, the pebbles keep the grains' mass, bad agglomerate entries
// are deck errors, and the history does not depend on the thread count.
#include <studies/deck/deck.h>
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <string>
#include <vector>

using namespace study_test;

namespace
{
  const fs::path agglomerate_deck = DEMFEM_SOURCE_DIR "/tests/studies/decks/biaxial_agglomerates_small.prm";

  fs::path run_agglomerates(const std::string &name, std::map<std::string, std::string> replace)
  {
    return run_deck_in(agglomerate_deck, name, std::move(replace));
  }

  std::string deck_error(const std::string &name, std::map<std::string, std::string> replace)
  {
    return deck_error_in(agglomerate_deck, name, std::move(replace));
  }
} // namespace

// Two tests of the same specimen of agglomerates, 200 and 400 kPa, to 5 %
// axial strain: more bonds break and Br is larger at the higher pressure;
// along each history the broken-bond fraction, the split agglomerates, Br and
// B never decrease and stay within [0, 1]; the pebbles' mass at the end is the
// grains' at the start; gradation.csv holds the fragments' curves, the last
// nowhere coarser than the first.
TEST(AgglomerateBiaxial2D, BreakageGrowsWithPressureAndAlongTheLoading)
{
  const fs::path dir     = run_agglomerates("agglomerates_pressures", {});
  const auto     summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"crushable grains\": \"agglomerates, "), std::string::npos) << summary;
  const auto broken = values(summary, "broken bond fraction");
  const auto br     = values(summary, "relative breakage Br");
  const auto b      = values(summary, "breakage index B");
  const auto split  = values(summary, "crushed grains");
  const auto start  = values(summary, "particle mass at the start [kg]");
  const auto end    = values(summary, "particle mass at the end [kg]");
  ASSERT_EQ(broken.size(), 2u) << summary;
  ASSERT_EQ(br.size(), 2u);
  ASSERT_EQ(split.size(), 2u);
  ASSERT_EQ(end.size(), 2u);
  EXPECT_GT(broken[0], 0.0) << summary;
  EXPECT_GT(broken[1], broken[0]) << summary;
  EXPECT_GT(br[1], br[0]) << summary;
  EXPECT_GT(b[1], b[0]) << summary;
  EXPECT_GE(split[1], split[0]) << summary;
  EXPECT_GT(split[1], 0.0) << summary;
  for (std::size_t k = 0; k < 2; ++k)
    {
      EXPECT_GE(br[k], 0.0);
      EXPECT_LE(br[k], 1.0);
      EXPECT_LE(broken[k], 1.0);
      EXPECT_NEAR(end[k], start[k], 1e-12 * start[k]);
    }
  // Some 90 grains of 7 pebbles each.
  const auto particles = values(summary, "particles at the end");
  ASSERT_EQ(particles.size(), 2u);
  EXPECT_EQ(particles[0], 7 * values(summary, "particles").at(0));

  // The crack files: one row per broken bond (both tests start from the same
  // bonds, so the rows are in the ratio of the broken-bond fractions), and as
  // many crack glyphs.
  std::vector<double> cracks;
  for (const std::string test : {"confining_200kPa", "confining_400kPa"})
    {
      std::ifstream in(dir / test / "cracks.csv");
      std::size_t   rows = 0;
      for (std::string line; std::getline(in, line);)
        rows += !line.empty() && line[0] != '#';
      ASSERT_GT(rows, 0u) << test; // the header
      cracks.push_back(static_cast<double>(rows - 1));
      const std::string glyphs = read(dir / test / "cracks.vtp");
      EXPECT_NE(glyphs.find("NumberOfLines=\"" + std::to_string(rows - 1) + "\""), std::string::npos) << test;
    }
  EXPECT_GT(cracks[0], 0.0);
  EXPECT_NEAR(cracks[1] / cracks[0], broken[1] / broken[0], 1e-9 * broken[1] / broken[0]);

  for (const std::string test : {"confining_200kPa", "confining_400kPa"})
    {
      SCOPED_TRACE(test);
      const auto rows = all_rows(dir / test / "history.csv");
      ASSERT_GT(rows.size(), 10u);
      for (std::size_t k = 1; k < rows.size(); ++k)
        {
          const auto &now = rows[k], &before = rows[k - 1];
          // Bonds never heal; fragments only split further.
          EXPECT_GE(now.at("broken bond fraction [-]"), before.at("broken bond fraction [-]"));
          EXPECT_GE(now.at("crushed grains [-]"), before.at("crushed grains [-]"));
          EXPECT_GE(now.at("relative breakage Br [-]"), before.at("relative breakage Br [-]") - 1e-12);
          EXPECT_GE(now.at("breakage index B [-]"), before.at("breakage index B [-]") - 1e-12);
          EXPECT_LE(now.at("relative breakage Br [-]"), 1.0);
        }
      const std::size_t i = test == "confining_400kPa";
      EXPECT_NEAR(rows.back().at("relative breakage Br [-]"), br[i], 1e-9 * (1 + br[i]));
      EXPECT_NEAR(rows.back().at("broken bond fraction [-]"), broken[i], 1e-9);

      const auto                                            curve = all_rows(dir / test / "gradation.csv");
      std::map<int, std::vector<std::pair<double, double>>> curves;
      for (const auto &row : curve)
        curves[static_cast<int>(row.at("curve"))].push_back({row.at("diameter [m]"), row.at("passing [%]")});
      ASSERT_EQ(curves.size(), 3u);
      auto passing = [](const std::vector<std::pair<double, double>> &points, const double d) {
        double p = 0;
        for (const auto &[size, value] : points)
          if (size <= d)
            p = value;
        return p;
      };
      for (const auto &[d, p0] : curves[0])
        EXPECT_GE(passing(curves[2], d), p0 - 1e-9) << "d = " << d;
      // A whole agglomerate of 7 pebbles of radius at most R / 3 has the area
      // of a disc of at most sqrt(7) R / 3 < 0.9 R: the curves start below the
      // smallest grain (1.2 mm).
      EXPECT_LT(curves[0].front().first, 1.2e-3 * 0.9);
    }
}

// The same run on one and on two threads: the history and gradation files
// are equal byte for byte. The particle loops run on one thread below
// dem::parallel_threshold (4096) particles: this specimen has some 600
// agglomerates of 7 pebbles, consolidated for at most 1000 steps and loaded
// to 0.1 % strain with weak bonds.
TEST(AgglomerateBiaxial2D, OneAndTwoThreadsGiveTheSameHistory)
{
  const std::map<std::string, std::string> entries = {
      {"specimen width", "27e-3"},     {"specimen height", "54e-3"},       {"confining pressures", "400e3"},
      {"maximum stage steps", "1000"}, {"axial strain", "0.001"},          {"axial strain rate", "2"},
      {"history interval", "20"},      {"bond tensile strength", "0.4e6"}, {"bond cohesion", "0.8e6"}};
  fs::path one, two;
  {
    Threads t(1);
    one = run_agglomerates("agglomerates_threads_1", entries);
  }
  {
    Threads t(2);
    two = run_agglomerates("agglomerates_threads_2", entries);
  }
  const auto summary = read(one / "summary.json");
  ASSERT_GT(values(summary, "particles at the end").at(0), 4096.0) << summary;
  const auto a = read(one / "confining_400kPa" / "history.csv");
  const auto b = read(two / "confining_400kPa" / "history.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "the histories on 1 and 2 threads differ";
  EXPECT_EQ(read(one / "confining_400kPa" / "gradation.csv"),
            read(two / "confining_400kPa" / "gradation.csv"));
  const auto rows = all_rows(one / "confining_400kPa" / "history.csv");
  ASSERT_GT(rows.size(), 10u);
  EXPECT_GT(rows.back().at("broken bond fraction [-]"), 0.0);
}

// Bad agglomerate entries stop the run before any work, naming the section
// 'biaxial / crushing', the key and what was expected; a method the pattern
// refuses is reported when the deck is read.
TEST(AgglomerateBiaxial2D, BadAgglomerateEntriesAreDeckErrors)
{
  const std::vector<BadEntry> cases = {
      {{{"pebbles per diameter", "1.5"}}, "pebbles per diameter", "at least 2"},
      {{{"pebble radius variation", "0.5"}}, "pebble radius variation", "[0, 0.5)"},
      {{{"bond effective modulus", "0"}}, "bond effective modulus", "positive modulus"},
      {{{"bond tensile strength", "0"}}, "bond tensile strength", "positive tensile strength"},
      {{{"bond cohesion", "0"}}, "bond cohesion", "positive cohesion"},
      {{{"einav minimum size", "5e-3"}}, "einav minimum size", "below the largest grain"},
      {{{"hardin lower size", "5e-3"}}, "hardin lower size", "below the largest grain"},
      {{{"confinement", "membrane"}}, "enabled", "membrane"},
  };
  expect_deck_errors(deck_error, "agglomerates_bad_deck", cases, "biaxial / crushing", "deck.in.prm");
  const std::string what = deck_error("agglomerates_bad_method", {{"method", "clumps"}});
  EXPECT_NE(what.find("method"), std::string::npos) << what;
  EXPECT_NE(what.find("clumps"), std::string::npos) << what;
  // Stiffnesses instead of the modulus are fine.
  EXPECT_EQ(deck_error("agglomerates_stiffnesses", {{"bond effective modulus", "0"},
                                                    {"bond normal stiffness", "2e11"},
                                                    {"bond shear stiffness", "1e11"},
                                                    {"confining pressures", "100e3"},
                                                    {"axial strain", "0.001"}}),
            "");
}

// A run of agglomerates killed after its first checkpoint and restarted writes
// the same history, gradation curves, fields and crack file, bit for bit, as
// the run that was never interrupted (the bonds, their broken states and the
// breakage events come back from the checkpoint).
TEST(AgglomerateBiaxial2D, RestartFromACheckpointRepeatsTheRun)
{
  const std::map<std::string, std::string> entries = {{"confining pressures", "400e3"},
                                                      {"axial strain", "0.02"}};
  const fs::path                           whole   = run_agglomerates("agglomerates_whole", entries);

  const fs::path dir = run_killed_and_restarted(agglomerate_deck, "agglomerates_restarted", entries, "3000");
  expect_same_results(whole, dir,
                      {"confining_400kPa/history.csv", "confining_400kPa/gradation.csv",
                       "confining_400kPa/fields.csv", "confining_400kPa/cracks.csv"},
                      {"broken bond fraction", "crushed grains", "relative breakage Br", "breakage index B"});
  const auto summary = read(whole / "summary.json");
  EXPECT_GT(values(summary, "broken bond fraction").at(0), 0.0) << summary;
}

// The summary's time step is the one of the tests' model: with agglomerates
// the pebbles' (radius a third of the grains': in 2D with the stiffness method
// sqrt(m / k) scales with the radius) and bonds', not the grains' of the
// preparation.
TEST(AgglomerateBiaxial2D, SummaryGivesThePebblesTimeStep)
{
  const std::map<std::string, std::string> short_test = {{"confining pressures", "100e3"},
                                                         {"axial strain", "0.001"}};
  auto                                     with       = short_test;
  with["enabled"]                                     = "false";
  const double grains =
      values(read(run_agglomerates("agglomerates_off", with) / "summary.json"), "time step [s]").at(0);
  const double pebbles =
      values(read(run_agglomerates("agglomerates_step", short_test) / "summary.json"), "time step [s]").at(0);
  EXPECT_GT(pebbles, 0.0);
  EXPECT_LT(pebbles, 0.5 * grains) << "grains " << grains << " s, pebbles " << pebbles << " s";
}
