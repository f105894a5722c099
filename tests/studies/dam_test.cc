// The rockfill-dam study (DEM) from its deck, on a dam of 3 m (H / d = 20):
// the build keeps its mass, the stress on the axis is about the overburden,
// more shaking settles the crest more, the sweep's period stands beside the
// shear beam's with the down-hole V_s, threads agree, bad decks name the key.
#include <studies/deck/deck.h>
#include <studies/study_runner.h>

#include <gtest/gtest.h>

#include <cmath>

#include "study_test_helpers.h"

namespace
{
  using namespace study_test;
  const fs::path deck = fs::path(DEMFEM_SOURCE_DIR) / "studies/rockfill_dam_2d/rockfill_dam_2d.prm";
  const std::map<std::string, std::string> coarse{{"height", "3"},
                                                  {"crest width", "1"},
                                                  {"foundation length", "0.5"},
                                                  {"gradation diameters", ""},
                                                  {"gradation passing", ""},
                                                  {"minimum radius", "0.06"},
                                                  {"maximum radius", "0.09"},
                                                  {"normal stiffness", "1e8"},
                                                  {"shear stiffness", "5e7"},
                                                  {"lifts", "3"},
                                                  {"compaction pressure", "10000"},
                                                  {"record duration", "6"},
                                                  {"peak accelerations", "0.05, 0.15, 0.3"},
                                                  {"filter cut-off", "40"},
                                                  {"sweep frequencies", "1, 20"},
                                                  {"sweep duration", "6"},
                                                  {"pulse frequency", "60"},
                                                  {"time after the pulse", "0.2"},
                                                  {"plots", "false"}};

  std::string error_with(const std::string &name, const std::map<std::string, std::string> &replace)
  {
    return deck_error_over(deck, coarse, name, replace);
  }
} // namespace

TEST(Dam, ShakenCoarseDam)
{
  const fs::path    out = run_deck_in(deck, "dam_coarse", coarse);
  const std::string s   = read(out / "summary.json");
  // Nothing lost in the trim.
  EXPECT_EQ(single_value(s, "discs") + single_value(s, "discs trimmed"),
            single_value(s, "discs distributed"));
  EXPECT_NEAR(single_value(s, "height over d50"), 20, 1e-9);
  // The vertical stress on the axis against the overburden gamma (H - y):
  // on average within 30 % (the faces carry some of it, arching).
  const auto syy = values(s, "syy [Pa]"), geostatic = values(s, "geostatic [Pa]");
  ASSERT_EQ(syy.size(), 8u);
  double ratio = 0;
  for (std::size_t k = 0; k < syy.size(); ++k)
    ratio += syy[k] / geostatic[k] / syy.size();
  EXPECT_NEAR(ratio, 1, 0.3);

  // Each shaking: the mass kept, no disc out of the walls, the energy account closed.
  const auto pga        = values(s, "target peak acceleration [g]");
  const auto settlement = values(s, "crest settlement [m]");
  const auto before = values(s, "mass before [kg/m]"), after = values(s, "mass after [kg/m]");
  const auto outside = values(s, "discs outside the walls");
  const auto input = values(s, "input work of the base [J/m]"), gravity = values(s, "work of gravity [J/m]");
  const auto residual  = values(s, "energy residual [J/m]");
  const auto amplified = values(s, "crest over base peak acceleration");
  ASSERT_EQ(pga.size(), 3u);
  ASSERT_EQ(settlement.size(), 3u);
  for (std::size_t k = 0; k < pga.size(); ++k)
    {
      SCOPED_TRACE(pga[k]);
      EXPECT_EQ(before[k], after[k]);
      EXPECT_EQ(outside[k], 0);
      EXPECT_LT(std::abs(residual[k]), 0.02 * (std::abs(input[k]) + std::abs(gravity[k])));
      EXPECT_GT(amplified[k], 1); // the crest shakes more than the base
    }
  // More shaking, more settlement.
  EXPECT_GT(settlement[0], 0);
  EXPECT_GT(settlement[1], settlement[0]);
  EXPECT_GT(settlement[2], settlement[1]);
  // The walls end at rest where they started (the baseline correction),
  // within 1 % of their largest displacement.
  const auto rows    = all_rows(out / "pga_0.30g/history.csv");
  double     largest = 0;
  for (const auto &row : rows)
    largest = std::max(largest, std::abs(row.at("base displacement [m]")));
  EXPECT_GT(largest, 0.01);
  EXPECT_LT(std::abs(rows.back().at("base velocity [m/s]")), 1e-9);
  EXPECT_LT(std::abs(rows.back().at("base displacement [m]")), 0.01 * largest);

  // The dam's own period from the sweep against the shear beam's,
  // 2.61 H / V_s with V_s of the down-hole test in the lower half: the top,
  // under less pressure, is softer than that V_s, so the dam's period is the
  // longer; less than twice it (the second mode, at 2.3 times the first's
  // frequency, would give 0.43). This coarse dam's transfer function is a
  // broad plateau over 5-10 Hz with humps of nearly the same height: the
  // fundamental is the first of them (fundamental_frequency()), the ratio
  // moving between 1.2 and 1.75 with details of the build.
  const double sweep = single_value(s, "sweep fundamental period [s]");
  const double beam  = single_value(s, "shear-beam period [s]");
  EXPECT_GT(single_value(s, "shear wave velocity [m/s]"), 0);
  EXPECT_GT(sweep / beam, 1.0) << sweep << " s against " << beam << " s";
  EXPECT_LT(sweep / beam, 2.0) << sweep << " s against " << beam << " s";
}

TEST(Dam, ThreadsAgreeAndRestartsBitForBit)
{
  // A short sweep (3 s with the time after it) and two shakings (3.5 s each)
  // with a checkpoint every 3.2 s: none in the sweep, one in each shaking.
  // The run is killed at the first shaking's: the restart takes the sweep as
  // it was, goes on with that shaking and runs the second.
  auto replace                  = coarse;
  replace["peak accelerations"] = "0.2, 0.3";
  replace["record duration"]    = "2.5";
  replace["sweep frequencies"]  = "1, 20";
  replace["sweep duration"]     = "2";
  replace["pulse frequency"]    = "0";
  const std::vector<std::string> files{"sweep_history.csv",          "pga_0.20g/history.csv",
                                       "pga_0.20g/displacement.csv", "pga_0.20g/after.vtu",
                                       "pga_0.30g/history.csv",      "pga_0.30g/displacement.csv",
                                       "pga_0.30g/after.vtu",        "stress_profile.csv"};
  const std::vector<std::string> keys{"crest settlement [m]",
                                      "crest horizontal displacement [m]",
                                      "sliding discs",
                                      "energy residual [J/m]",
                                      "discs",
                                      "sweep fundamental frequency [Hz]"};
  // A state of other entries is refused.
  expect_threads_and_restart_agree(deck, "dam", replace, "3.2", files, keys, {{"baseline", "none"}});
}

TEST(Dam, BadDecksNameTheKey)
{
  const fs::path dir = fresh_dir("dam_bad_records");
  std::ofstream(dir / "backwards.csv") << "time,acceleration\n0,0\n0.02,0.1\n0.01,0.2\n0.03,0\n";
  std::ofstream(dir / "one_column.csv") << "time,acceleration\n0,0\n0.02\n";
  expect_deck_errors(
      error_with, "dam_bad",
      {{{{"upstream slope", "0.3"}}, "upstream slope", "at least 0.5 horizontal per vertical"},
       {{{"downstream slope", "0.2"}}, "downstream slope", "at least 0.5 horizontal per vertical"},
       {{{"record file", (dir / "backwards.csv").string()}}, "record file", "line 4"},
       {{{"record file", (dir / "one_column.csv").string()}}, "record file", "line 3"},
       {{{"record column", "vertical"}}, "record column", "vertical"},
       {{{"filter cut-off", "150"}}, "filter cut-off", "Nyquist"},
       {{{"sweep frequencies", "5, 2"}}, "sweep frequencies", "f1 > f0"},
       {{{"instrument radius", "20"}}, "instrument radius", "fits in the dam's height"},
       {{{"peak accelerations", ""}, {"sweep frequencies", ""}, {"pulse frequency", "0"}},
        "peak accelerations",
        "else nothing is run"}},
      "dam", "deck.in.prm");
}
