// The coupled wave bar study (COUPLING.md, T-C3 and T-C4 in short): a P pulse
// crosses far field - DEM zone - far field reflecting little at each band,
// arrives as the closed form says (as closely as the all-FE strip does), and
// the energy ledger closes; a bad deck names its key.
#include <studies/deck/deck.h>
#include <studies/study_runner.h>

#include <gtest/gtest.h>

#include <cmath>

#include "study_test_helpers.h"

namespace
{
  using namespace study_test;
  const fs::path deck = fs::path(DEMFEM_SOURCE_DIR) / "studies/coupled_wave_bar/wave_bar.prm";

  double value(const std::string &json, const std::string &key) { return single_value(json, key); }
} // namespace

TEST(CoupledWaveBar, PulseCrossesWithLittleReflectionAndTheLedgerCloses)
{
  const fs::path    dir = run_deck_in(deck, "coupled_wave_bar",
                                      {{"band widths", "2"}, {"alpha min values", "0.05"}, {"plots", "false"}});
  const std::string s   = read(dir / "summary.json");
  // T-C3: below 1 % of the pulse's energy at each band for 10 or more
  // elements per wavelength (here 12.6); measured about 4e-5.
  EXPECT_GT(value(s, "elements per pulse wavelength"), 10);
  EXPECT_LT(value(s, "largest reflected energy"), 5e-4);
  const double peak = value(s, "shown transmitted peak [m/s]"), arrival = value(s, "shown arrival [s]");
  const double peak_fe       = value(s, "all-FE transmitted peak [m/s]"),
               arrival_fe    = value(s, "all-FE arrival [s]");
  const double peak_exact    = value(s, "closed-form peak [m/s]"),
               arrival_exact = value(s, "closed-form arrival [s]");
  // As close to the closed form as the all-FE strip (whose dispersion, four
  // elements per pulse width, is the larger part of the error).
  EXPECT_LT(std::abs(peak - peak_exact), std::abs(peak_fe - peak_exact) + 0.005 * peak_exact);
  EXPECT_LT(std::abs(arrival - arrival_exact), std::abs(arrival_fe - arrival_exact) + 0.005 * arrival_exact);
  EXPECT_LT(std::abs(peak - peak_exact), 0.04 * peak_exact);
  // ParaView: both sides of the run every 0.01 s, and at the start.
  const double snapshots = expect_coupled_series(dir, static_cast<std::size_t>(value(s, "particles")));
  EXPECT_NEAR(snapshots, value(s, "shown end time [s]") / 0.01 + 1, 1);
  EXPECT_LT(std::abs(arrival - arrival_exact), 0.02 * arrival_exact);
  // T-C4 in short: the ledger closes while the pulse is inside, and the
  // constraints lose next to nothing.
  EXPECT_LT(value(s, "shown ledger drift"), 1e-4);
  EXPECT_LT(std::abs(value(s, "shown coupling dissipation")), 1e-3);
  // A smooth wave: the non-affinity monitor stays below its warning (0.2).
  EXPECT_LT(value(s, "shown largest non-affinity"), 0.2);
  const auto rows = all_rows(dir / "reflection.csv");
  EXPECT_EQ(rows.size(), 2u); // the all-FE strip and the one coupled case

  // T-C5: 4 and 16 DEM steps per far-field step give the probe histories
  // of one to 1 % (L2; measured 8e-4 and 7e-4 through, 1.9e-3 and 1.1e-3 of
  // it behind).
  EXPECT_EQ(value(s, "subcycling largest m"), 16);
  EXPECT_LT(value(s, "subcycling largest L2 difference"), 0.01);
  EXPECT_GT(value(s, "subcycling largest L2 difference"), 0); // (the runs differ)
  // As many substeps as the stable steps ask (14): the far field at its own
  // step, the ledger still closing to 1e-3 (T-C4), the reflection as small,
  // and what differs from one substep is mostly the far field's dispersion at
  // its larger step, which the all-FE strip shows alone.
  EXPECT_GT(value(s, "automatic subcycles"), 4);
  EXPECT_LT(value(s, "automatic ledger drift"), 1e-3);
  EXPECT_LT(value(s, "automatic largest reflected energy"), 5e-4);
  EXPECT_LT(value(s, "automatic through L2 difference"),
            value(s, "all-FE through L2 difference at the automatic step"));
  // T-C4: undamped, frictionless linear contacts (a prestressed lattice),
  // the ends fixed, ten transits of the strip (twenty band crossings): the
  // ledger closes to 1e-3 of the pulse's energy and the constraints lose
  // less than 1 % of it (measured 1e-6 and 1e-9 with one substep, 2.3e-4
  // and -6.7e-4 with 14).
  EXPECT_LT(value(s, "ten transits ledger drift"), 1e-5);
  EXPECT_LT(std::abs(value(s, "ten transits coupling dissipation")), 1e-6);
  EXPECT_GT(value(s, "ten transits automatic subcycles"), 4);
  EXPECT_LT(value(s, "ten transits automatic ledger drift"), 1e-3);
  EXPECT_LT(std::abs(value(s, "ten transits automatic coupling dissipation")), 0.01);
  EXPECT_GT(all_rows(dir / "ledger.csv").size(), 100u);
  const auto sub = all_rows(dir / "subcycling.csv");
  ASSERT_EQ(sub.size(), 4u); // m = 1, 4, 16 and the automatic one
  EXPECT_EQ(sub[1].at("DEM steps per far-field step [-]"), 4);
  EXPECT_DOUBLE_EQ(sub[1].at("far-field step [s]"), sub[0].at("far-field step [s]")); // the same step
}

TEST(CoupledWaveBar, ABadDeckNamesTheKey)
{
  const std::string m = deck_error_in(deck, "coupled_wave_bar_bad", {{"pulse centre", "1.5"}});
  EXPECT_NE(m.find("key 'pulse centre'"), std::string::npos) << m;
  EXPECT_NE(m.find("four pulse widths"), std::string::npos) << m;
}
