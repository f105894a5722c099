// The tunnel-excavation study (DEM) from its deck, on a tunnel of 2 m under
// 2 m of discs (D / d = 13): the mass is kept but for the excavated discs,
// the settlement grows with the release and is deepest over the axis, the
// trough plus the ground's dilation make up the tunnel's loss, a bonded
// ground settles less and elastically, threads agree, a restart between
// stages goes on bit for bit, bad decks name the key; a sand cover over
// cobbles settles where it was laid.
#include <studies/deck/deck.h>
#include <studies/study_runner.h>

#include <gtest/gtest.h>

#include <cmath>

#include "study_test_helpers.h"

namespace
{
  using namespace study_test;
  const fs::path deck = fs::path(DEMFEM_SOURCE_DIR) /
                        "studies/tunnel_sandy_cobble_2d/tunnel_sandy_cobble_2d.prm";
  const std::map<std::string, std::string> coarse{{"diameter", "2"},           {"cover", "2"},
                                                  {"side distance", "3"},      {"depth below invert", "1"},
                                                  {"gradation diameters", ""}, {"gradation passing", ""},
                                                  {"minimum radius", "0.06"},  {"maximum radius", "0.09"},
                                                  {"lining gap", "0.03"},      {"plots", "false"},
                                                  {"cobble diameter", "0"},    {"cover layer/thickness", "0"},
                                                  {"calibrate", "false"},      {"cobble shape", "disc"}};

  std::string error_with(const std::string &name, const std::map<std::string, std::string> &replace)
  {
    return deck_error_over(deck, coarse, name, replace);
  }

  /// Every value of `key` of the stages in a summary (the first at no release).
  std::vector<double> stages(const std::string &summary, const std::string &key)
  {
    return values(summary, key);
  }

  /// A summary of two stages (and the one at no release): the surface
  /// settles at the first and more at the second.
  void expect_two_settling_stages(const std::string &summary)
  {
    const auto settlement = stages(summary, "maximum settlement [m]");
    ASSERT_EQ(settlement.size(), 3u);
    EXPECT_GT(settlement[2], settlement[1]);
    EXPECT_GT(settlement[1], 0);
  }
} // namespace

TEST(TunnelExcavation, SettlementGrowsWithTheReleaseOverTheAxis)
{
  const fs::path    out = run_deck_in(deck, "tunnel_coarse", coarse);
  const std::string s   = read(out / "summary.json");
  // Nothing lost but the excavated discs, counted.
  EXPECT_EQ(single_value(s, "discs") + single_value(s, "discs cut"), single_value(s, "discs distributed"));
  EXPECT_EQ(single_value(s, "discs after") + single_value(s, "discs excavated"), single_value(s, "discs"));
  EXPECT_NEAR(single_value(s, "mass after [kg/m]") + single_value(s, "mass excavated [kg/m]"),
              single_value(s, "mass [kg/m]"), 1e-9 * single_value(s, "mass [kg/m]"));
  // The discs removed fill the opening at about the ground's porosity.
  const double solid = single_value(s, "mass excavated [kg/m]") / 2650;
  EXPECT_NEAR(1 - solid / (M_PI * 1 * 1), single_value(s, "porosity"), 0.05);

  // The in-situ vertical stress against the overburden, on average within 20 %.
  const auto syy = values(s, "syy [Pa]"), overburden = values(s, "overburden [Pa]");
  ASSERT_EQ(syy.size(), 8u);
  double ratio = 0;
  for (std::size_t k = 0; k < syy.size(); ++k)
    ratio += syy[k] / overburden[k] / syy.size();
  EXPECT_NEAR(ratio, 1, 0.2);

  const auto release    = stages(s, "release");
  const auto settlement = stages(s, "maximum settlement [m]");
  const auto centre     = stages(s, "trough centre [m]");
  const auto width      = stages(s, "trough width i [m]");
  const auto side       = stages(s, "side settlement [m]");
  const auto crown      = stages(s, "crown settlement [m]");
  const auto trough     = stages(s, "trough area [m^2/m]");
  const auto tunnel     = stages(s, "tunnel loss [m^2/m]");
  const auto dilation   = stages(s, "ground volume change from porosity [m^2/m]");
  ASSERT_EQ(release.size(), 6u);
  // At no release the support holds the ground where it was.
  EXPECT_LT(settlement[0], 0.01 * settlement.back());
  EXPECT_LT(std::abs(crown[0]), 1e-3 * 2);
  for (std::size_t k = 1; k < release.size(); ++k)
    {
      SCOPED_TRACE(release[k]);
      // More release, more settlement, at the surface and at the crown.
      EXPECT_GT(settlement[k], settlement[k - 1]);
      EXPECT_GT(crown[k], crown[k - 1]);
      // Deepest over the axis (the fitted centre within a radius of it);
      // the sides, three diameters away, settle a tenth as much at most.
      EXPECT_LT(std::abs(centre[k]), 1.0);
      EXPECT_LT(side[k], 0.1 * settlement[k]);
      EXPECT_GT(width[k], 0.25 * 3);
      EXPECT_LT(width[k], 1.5 * 3);
      // The tunnel's loss reaches the surface less the ground's dilation:
      // the trough and the porosity's dilation make it up within 40 %; the
      // trough alone falls short of it.
      EXPECT_NEAR((trough[k] + dilation[k]) / tunnel[k], 1, 0.4);
      EXPECT_LT(trough[k], tunnel[k]);
    }
  // Each gauge's settlement beside the fit: the trough is deepest over the axis.
  const auto rows    = all_rows(out / "trough.csv");
  double     deepest = 0, at = 0;
  for (const auto &row : rows)
    if (row.at("stage") == 5 && row.at("settlement [m]") > deepest)
      {
        deepest = row.at("settlement [m]");
        at      = row.at("x [m]");
      }
  EXPECT_LT(std::abs(at), 2.0) << "deepest at x = " << at;

  // A bonded ground: the same releases settle less, in proportion to the
  // release (elastic).
  auto bonded         = coarse;
  bonded["bonded"]    = "true";
  const std::string b = read(run_deck_in(deck, "tunnel_bonded", bonded) / "summary.json");
  EXPECT_GT(single_value(b, "bonds"), 0);
  const auto bonded_settlement = stages(b, "maximum settlement [m]");
  ASSERT_EQ(bonded_settlement.size(), 6u);
  for (std::size_t k = 1; k < release.size(); ++k)
    {
      SCOPED_TRACE(release[k]);
      EXPECT_LT(bonded_settlement[k], 0.5 * settlement[k]);
      EXPECT_NEAR(bonded_settlement[k] / bonded_settlement[1], release[k] / release[1],
                  0.15 * release[k] / release[1]);
    }
}

TEST(TunnelExcavation, ThreadsAgreeAndRestartsBitForBit)
{
  auto replace              = coarse;
  replace["release stages"] = "0.3, 0.6, 1";
  const std::vector<std::string> files{"history.csv",      "trough.csv",   "subsurface.csv",    "circles.csv",
                                       "displacement.csv", "stage_03.vtu", "stress_profile.csv"};
  const std::vector<std::string> keys{"maximum settlement [m]", "trough width i [m]", "tunnel loss [m^2/m]",
                                      "discs"};
  // Killed at the first checkpoint (after the stage at no release); a state
  // of other entries is refused.
  expect_threads_and_restart_agree(deck, "tunnel", replace, "1", files, keys, {{"release stages", "0.5, 1"}});
}

TEST(TunnelExcavation, BadDecksNameTheKey)
{
  const std::vector<BadEntry> cases{
      {{{"cover", "0"}}, "cover", "the tunnel cuts it"},
      {{{"cover", "-1"}}, "cover", "the tunnel cuts it"},
      {{{"cover", "0.1"}}, "cover", "at least one mean diameter"},
      {{{"diameter", "0.5"}}, "diameter", "six mean diameters"},
      {{{"release stages", "0.5, 0.3"}}, "release stages", "increasing"},
      {{{"release stages", ""}}, "release stages", "at least one"},
      {{{"measurement radius", "10"}}, "measurement radius", "fit in the cover"},
      {{{"gauge spacing", "30"}}, "gauge spacing", "half the side distance"},
      {{{"lining gap", "1"}}, "lining gap", "leaves no lining"},
      {{{"bonded", "true"}, {"bond effective modulus", "0"}}, "bond effective modulus", "positive"},
      {{{"gradation diameters", "0.1, 0.2"}, {"gradation passing", "0"}},
       "gradation passing",
       "as many fractions"},
  };
  expect_deck_errors(error_with, "tunnel_bad", cases, "tunnel excavation", "deck.in.prm");
  // Cobbles the gradation does not reach (as discs, as clumps), clumps asked
  // for with no cobbles, a cover layer as thick as the cover.
  expect_deck_errors(error_with, "tunnel_bad",
                     {{{{"cobble diameter", "0.5"}}, "cobble diameter", "none a cobble"},
                      {{{"cobble shape", "clump"}}, "cobble diameter", "asks for cobbles"},
                      {{{"cobble shape", "clump"}, {"cobble diameter", "0.5"}},
                       "cobble diameter",
                       "none a cobble to make a clump of"}},
                     "tunnel excavation", "deck.in.prm");
  expect_deck_errors(error_with, "tunnel_bad",
                     {{{{"cover layer/thickness", "2"}}, "thickness", "thinner than the cover"},
                      {{{"cover layer/thickness", "1"}, {"cover layer/maximum radius", "0.01"}},
                       "maximum radius",
                       "not below 'minimum radius'"}},
                     "tunnel excavation / cover layer", "deck.in.prm");
}

TEST(TunnelExcavation, CobblesAsClumps)
{
  // The ground's discs of 0.16 m and more as clumps of three pebbles.
  auto replace               = coarse;
  replace["cobble diameter"] = "0.16";
  replace["cobble shape"]    = "clump";
  replace["release stages"]  = "0.5, 1";
  const std::string s        = read(run_deck_in(deck, "tunnel_clumps", replace) / "summary.json");
  // A third of the discs by number became clumps (within a tenth), of three
  // pebbles each; the mass is kept but for what was dug out (whole clumps).
  const double clumps = single_value(s, "cobbles"), discs = single_value(s, "discs");
  EXPECT_NEAR(clumps / (discs - 2 * clumps), 1.0 / 3, 0.1);
  EXPECT_GT(single_value(s, "clumps"), 0.8 * clumps);
  EXPECT_EQ(single_value(s, "discs after") + single_value(s, "discs excavated"), discs);
  EXPECT_NEAR(single_value(s, "mass after [kg/m]") + single_value(s, "mass excavated [kg/m]"),
              single_value(s, "mass [kg/m]"), 1e-9 * single_value(s, "mass [kg/m]"));
  // The porosity counts a clump's area once (its pebbles overlap): that of
  // a packing of discs and clumps, not of overlapping discs.
  EXPECT_GT(single_value(s, "porosity"), 0.1);
  EXPECT_LT(single_value(s, "porosity"), 0.3);
  expect_two_settling_stages(s);
}

TEST(TunnelExcavation, ASandCoverOverCobbles)
{
  // A cover layer of 0.8 m of finer discs of the sand over the ground, the
  // ground's discs of 0.16 m and more cobbles (a third of its range).
  auto replace                          = coarse;
  replace["cover layer/thickness"]      = "0.8";
  replace["cover layer/minimum radius"] = "0.04";
  replace["cover layer/maximum radius"] = "0.05";
  replace["cobble diameter"]            = "0.16";
  replace["release stages"]             = "0.5, 1";
  replace["calibrate"]                  = "true";
  const fs::path    out                 = run_deck_in(deck, "tunnel_layers", replace);
  const std::string s                   = read(out / "summary.json");
  // The layer's base settles where its thickness put it, within two of the
  // ground's discs.
  EXPECT_NEAR(single_value(s, "cover layer base below the surface [m]"), 0.8, 0.3);
  // Its discs fill 0.8 m over the 12 m of the box at about the ground's
  // porosity (within a fifth), and a third of the ground's discs by number
  // are cobbles (within a tenth of them all).
  const double solid = (1 - single_value(s, "porosity")) * 0.8 * 12;
  const double layer = single_value(s, "cover layer discs");
  EXPECT_NEAR(layer / (solid / (M_PI * 0.045 * 0.045)), 1, 0.2) << layer;
  const double ground = single_value(s, "discs") - layer;
  EXPECT_NEAR(single_value(s, "cobbles") / ground, (0.09 - 0.08) / (0.09 - 0.06), 0.1);
  // The ground's own biaxial tests: a sand's strength, a stiffness of the
  // contacts' order (k_n / 1 m of thickness, 2e8 Pa), a Poisson's ratio of a
  // packing of discs.
  EXPECT_GT(single_value(s, "peak friction angle [deg]"), 20);
  EXPECT_LT(single_value(s, "peak friction angle [deg]"), 45);
  EXPECT_GT(single_value(s, "secant modulus E50 [Pa]"), 0.05 * 2e8);
  EXPECT_LT(single_value(s, "secant modulus E50 [Pa]"), 2e8);
  EXPECT_GT(single_value(s, "poisson ratio"), 0);
  EXPECT_LT(single_value(s, "poisson ratio"), 0.5);
  // The settlement still grows with the release.
  expect_two_settling_stages(s);
}
