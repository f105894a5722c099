// The 2D biaxial test on crushable grains (fragment replacement,
// docs/breakage.md): breakage grows with the confining pressure and with the
// strain, mass is conserved, bad crushing entries are deck errors, and the
// history does not depend on the thread count.
#include <studies/deck/deck.h>
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

using namespace study_test;

namespace
{
  const fs::path crushable_deck = DEMFEM_SOURCE_DIR "/tests/studies/decks/biaxial_crushable_small.prm";

  fs::path run_crushable(const std::string &name, std::map<std::string, std::string> replace)
  {
    return run_deck_in(crushable_deck, name, std::move(replace));
  }

  std::string deck_error(const std::string &name, std::map<std::string, std::string> replace)
  {
    return deck_error_in(crushable_deck, name, std::move(replace));
  }
} // namespace

// Two tests of the same specimen, 100 and 400 kPa, to 8 % axial strain: more
// grains crush and Br and B are larger at the higher pressure; along each
// history the crushed count and Br never decrease, Br stays in [0, 1], and at
// 400 kPa Br at the end is more than twice Br at 1 % strain. The gradation
// file holds the curve at the start (the specimen's) and two more, the last
// finer than the first.
TEST(CrushableBiaxial2D, BreakageGrowsWithPressureAndStrain)
{
  const fs::path dir     = run_crushable("crushable_pressures", {});
  const auto     summary = read(dir / "summary.json");
  const auto     sigma   = values(summary, "confining pressure [Pa]");
  const auto     crushed = values(summary, "crushed grains");
  const auto     br      = values(summary, "relative breakage Br");
  const auto     b       = values(summary, "breakage index B");
  ASSERT_EQ(sigma.size(), 2u) << summary;
  ASSERT_EQ(crushed.size(), 2u) << summary;
  ASSERT_EQ(br.size(), 2u) << summary;
  ASSERT_EQ(b.size(), 2u) << summary;
  EXPECT_GE(crushed[1], crushed[0] + 10) << summary;
  EXPECT_GT(br[1], 0.01);
  EXPECT_GT(br[1], 2 * br[0]) << summary;
  EXPECT_GT(b[1], 2 * b[0]) << summary;
  for (std::size_t k = 0; k < 2; ++k)
    {
      EXPECT_GE(br[k], 0.0);
      EXPECT_LE(br[k], 1.0);
      EXPECT_GE(b[k], 0.0);
      EXPECT_LE(b[k], 1.0);
    }

  for (const std::string test : {"confining_100kPa", "confining_400kPa"})
    {
      SCOPED_TRACE(test);
      const auto rows = all_rows(dir / test / "history.csv");
      ASSERT_GT(rows.size(), 20u);
      EXPECT_EQ(rows.front().at("crushed grains [-]"), 0.0);
      EXPECT_EQ(rows.front().at("relative breakage Br [-]"), 0.0);
      double br_at_1 = -1;
      for (std::size_t k = 1; k < rows.size(); ++k)
        {
          const auto &now = rows[k], &before = rows[k - 1];
          EXPECT_GE(now.at("crushed grains [-]"), before.at("crushed grains [-]"));
          // Crushing only makes the gradation finer; a gradation summed in
          // another particle order may differ at round-off.
          EXPECT_GE(now.at("relative breakage Br [-]"), before.at("relative breakage Br [-]") - 1e-12);
          EXPECT_GE(now.at("breakage index B [-]"), before.at("breakage index B [-]") - 1e-12);
          EXPECT_LE(now.at("relative breakage Br [-]"), 1.0);
          if (br_at_1 < 0 && now.at("axial strain [-]") >= 0.01)
            br_at_1 = now.at("relative breakage Br [-]");
        }
      ASSERT_GE(br_at_1, 0.0);
      if (test == "confining_400kPa")
        {
          EXPECT_GT(rows.back().at("relative breakage Br [-]"), 2 * br_at_1 + 1e-3);
        }
      // The last row is the summary's.
      EXPECT_NEAR(rows.back().at("relative breakage Br [-]"), br[test == "confining_400kPa"],
                  1e-9 * (1 + br[test == "confining_400kPa"]));

      // gradation.csv: curves 0, 1, 2 at strains 0, 4 % and 8 %, each ending
      // at 100 % passing; the last is nowhere coarser than the first.
      const auto curve = all_rows(dir / test / "gradation.csv");
      ASSERT_FALSE(curve.empty());
      std::map<int, std::vector<std::pair<double, double>>> curves;
      std::map<int, double>                                 strain;
      for (const auto &row : curve)
        {
          const int c = static_cast<int>(row.at("curve"));
          curves[c].push_back({row.at("diameter [m]"), row.at("passing [%]")});
          strain[c] = row.at("axial strain [-]");
        }
      ASSERT_EQ(curves.size(), 3u);
      EXPECT_EQ(strain[0], 0.0);
      EXPECT_NEAR(strain[1], 0.04, 0.002);
      EXPECT_NEAR(strain[2], 0.08, 0.002);
      for (const auto &[c, points] : curves)
        EXPECT_NEAR(points.back().second, 100.0, 1e-9);
      auto passing = [](const std::vector<std::pair<double, double>> &points, const double d) {
        double p = 0;
        for (const auto &[size, value] : points)
          if (size <= d)
            p = value;
        return p;
      };
      for (const auto &[d, p0] : curves[0])
        EXPECT_GE(passing(curves[2], d), p0 - 1e-9) << "d = " << d;
      // Fragments (at most 0.6 mm) are finer than any grain of the specimen
      // (0.8-1.2 mm).
      if (rows.back().at("crushed grains [-]") > 0)
        {
          EXPECT_LT(curves[2].front().first, curves[0].front().first);
        }
      if (test == "confining_400kPa")
        {
          EXPECT_LE(curves[2].front().first, 0.6e-3 + 1e-12);
        }
    }
}

// The particles' mass after the loading is the specimen's to round-off
// (fragments carry their parent's mass exactly, 2 or 3 of them), with many
// grains crushed.
TEST(CrushableBiaxial2D, MassIsConserved)
{
  for (const std::string n : {"2", "3"})
    {
      SCOPED_TRACE(n + " fragments per grain");
      const fs::path dir     = run_crushable("crushable_mass_" + n, {{"confining pressures", "400e3"},
                                                                     {"axial strain", "0.04"},
                                                                     {"fragments per grain", n}});
      const auto     summary = read(dir / "summary.json");
      const auto     crushed = values(summary, "crushed grains");
      const auto     start   = values(summary, "particle mass at the start [kg]");
      const auto     end     = values(summary, "particle mass at the end [kg]");
      ASSERT_EQ(crushed.size(), 1u) << summary;
      ASSERT_EQ(start.size(), 1u);
      ASSERT_EQ(end.size(), 1u);
      EXPECT_GE(crushed[0], 10.0);
      // 2600 kg/m3 x area of some 400 discs: about 0.86 kg per metre of thickness.
      EXPECT_GT(start[0], 0.5);
      EXPECT_NEAR(end[0], start[0], 1e-13 * start[0]);
    }
}

// The same run on one and on two threads: the history and gradation files
// are equal byte for byte, with grains crushed on the way. The particle loops
// run on one thread below dem::parallel_threshold (4096) particles: this
// specimen is a larger one (some 4700 discs), consolidated for at most 3000
// steps and loaded to 0.4 % strain at a weak grain strength.
TEST(CrushableBiaxial2D, OneAndTwoThreadsGiveTheSameHistory)
{
  const std::map<std::string, std::string> entries = {
      {"specimen width", "50e-3"},     {"specimen height", "100e-3"},     {"confining pressures", "400e3"},
      {"maximum stage steps", "3000"}, {"axial strain", "0.004"},         {"axial strain rate", "2"},
      {"history interval", "20"},      {"characteristic strength", "1e6"}};
  fs::path one, two;
  {
    Threads t(1);
    one = run_crushable("crushable_threads_1", entries);
  }
  {
    Threads t(2);
    two = run_crushable("crushable_threads_2", entries);
  }
  const auto summary = read(one / "summary.json");
  ASSERT_GT(values(summary, "particles").at(0), 4096.0) << summary;
  const auto a = read(one / "confining_400kPa" / "history.csv");
  const auto b = read(two / "confining_400kPa" / "history.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "the histories on 1 and 2 threads differ";
  EXPECT_EQ(read(one / "confining_400kPa" / "gradation.csv"),
            read(two / "confining_400kPa" / "gradation.csv"));
  EXPECT_EQ(read(one / "summary.json").find("\"crushed grains\": 0,"), std::string::npos);
  const auto rows = all_rows(one / "confining_400kPa" / "history.csv");
  ASSERT_GT(rows.size(), 10u);
  EXPECT_GT(rows.back().at("crushed grains [-]"), 50.0);
  EXPECT_GT(rows.back().at("crushed grains [-]"),
            rows[1].at("crushed grains [-]")); // also during the loading
}

// Bad crushing entries stop the run before any work, naming the section
// 'biaxial / crushing', the key and what was expected.
TEST(CrushableBiaxial2D, BadCrushingEntriesAreDeckErrors)
{
  const std::vector<BadEntry> cases = {
      {{{"fragments per grain", "4"}}, "fragments per grain", "2 or 3"},
      {{{"characteristic strength", "0"}}, "characteristic strength", "positive strength"},
      {{{"minimum diameter", "0"}}, "minimum diameter", "positive comminution limit"},
      {{{"minimum diameter", "2e-3"}}, "minimum diameter", "below the largest grain"},
      {{{"reference diameter", "0"}}, "reference diameter", "positive diameter"},
      {{{"einav minimum size", "5e-3"}}, "einav minimum size", "below the largest grain"},
      {{{"hardin lower size", "5e-3"}}, "hardin lower size", "below the largest grain"},
      {{{"einav fractal dimension", "0"}}, "einav fractal dimension", "(0, 3)"},
      {{{"confinement", "membrane"}}, "enabled", "membrane"},
  };
  expect_deck_errors(deck_error, "crushable_bad_deck", cases, "biaxial / crushing", "deck.in.prm");
  // A value that its pattern refuses is reported when the deck is read.
  const std::string what = deck_error("crushable_bad_measure", {{"measure", "von mises"}});
  EXPECT_NE(what.find("measure"), std::string::npos) << what;
  EXPECT_NE(what.find("von mises"), std::string::npos) << what;
  // Off: the entries are not checked (the default strength, 0, is fine).
  const fs::path dir     = run_crushable("crushable_off", {{"enabled", "false"},
                                                           {"characteristic strength", "0"},
                                                           {"confining pressures", "100e3"},
                                                           {"axial strain", "0.002"}});
  const auto     summary = read(dir / "summary.json");
  EXPECT_EQ(summary.find("crushed grains"), std::string::npos) << summary;
  EXPECT_EQ(read(dir / "confining_100kPa" / "history.csv").find("relative breakage"), std::string::npos);
}

// A run with crushing killed after its first checkpoint and restarted writes
// the same history, gradation curves and breakage numbers, bit for bit, as the
// run that was never interrupted (fragments, their strengths and the crushed
// count come back from the checkpoint).
TEST(CrushableBiaxial2D, RestartFromACheckpointRepeatsTheRun)
{
  const std::map<std::string, std::string> entries = {{"confining pressures", "400e3"},
                                                      {"axial strain", "0.03"}};
  const fs::path                           whole   = run_crushable("crushable_whole", entries);

  const fs::path dir = run_killed_and_restarted(crushable_deck, "crushable_restarted", entries, "3000");
  expect_same_results(whole, dir,
                      {"confining_400kPa/history.csv", "confining_400kPa/gradation.csv",
                       "confining_400kPa/fields.csv"},
                      {"crushed grains", "relative breakage Br", "breakage index B", "particles at the end",
                       "particle mass at the end [kg]"});
  const auto summary = read(whole / "summary.json");
  EXPECT_GT(values(summary, "crushed grains").at(0), 10.0) << summary;
}
