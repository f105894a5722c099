// The coupled soil column study (COUPLING.md, T-C7): a column on rock whose
// middle third is DEM answers a shear pulse as the all-FE column does and as
// the closed form of a layer on an elastic half-space says at the first
// resonance, and the scaled El Centro record gives the all-FE column's surface
// motion; a bad deck names its key. Both sides are written for ParaView.
#include <studies/study_runner.h>

#include <gtest/gtest.h>

#include <cmath>

#include "study_test_helpers.h"

namespace
{
  using namespace study_test;
  const fs::path deck = fs::path(DEMFEM_SOURCE_DIR) / "studies/coupled_column/column.prm";
} // namespace

TEST(CoupledColumn, SurfaceMotionAsTheAllFeColumnAndTheClosedForm)
{
  const fs::path dir = run_deck_in(
      deck, "coupled_column",
      {{"record duration", "6"},
       {"record file",
        (fs::path(DEMFEM_SOURCE_DIR) / "studies/data/ground_motions/elcentro_1940_ns.csv").string()},
       {"plots", "false"}});
  const std::string s = read(dir / "summary.json");
  EXPECT_EQ(single_value(s, "particles"), 500);
  EXPECT_GT(single_value(s, "subcycles"), 1);
  // T-C7: the pulse's surface peak within 10 % of the all-FE column's
  // (measured 2e-5), and at the first resonance (Vs / 4H) the amplification
  // within 10 % of the closed form 2 / |i alpha| (measured 1e-3).
  const double peak    = single_value(s, "pulse peak surface velocity [m/s]");
  const double peak_fe = single_value(s, "all-FE pulse peak surface velocity [m/s]");
  EXPECT_LT(std::abs(peak - peak_fe), 0.1 * peak_fe);
  EXPECT_LT(std::abs(peak - peak_fe), 1e-3 * peak_fe); // what it does
  const double f1 = single_value(s, "closed-form first resonance [Hz]");
  EXPECT_NEAR(f1, single_value(s, "shear wave speed [m/s]") / 12, 0.01 * f1);
  EXPECT_NEAR(single_value(s, "first resonance [Hz]"), f1, 0.01 * f1);
  const double a1 = single_value(s, "closed-form first peak amplification");
  EXPECT_NEAR(a1, 2 / single_value(s, "impedance ratio"), 0.01 * a1);
  EXPECT_NEAR(single_value(s, "first peak amplification"), a1, 0.1 * a1);
  EXPECT_NEAR(single_value(s, "first peak amplification"), a1, 0.01 * a1);
  // The record (its first 6 s, the strong motion): the surface's peak
  // velocity and acceleration as the all-FE column's (10 %; measured 1e-3).
  const double v    = single_value(s, "record peak surface velocity [m/s]"),
               v_fe = single_value(s, "all-FE record peak surface velocity [m/s]");
  EXPECT_LT(std::abs(v - v_fe), 0.01 * v_fe);
  const double a    = single_value(s, "record peak surface acceleration [m/s^2]"),
               a_fe = single_value(s, "all-FE record peak surface acceleration [m/s^2]");
  EXPECT_LT(std::abs(a - a_fe), 0.01 * a_fe);
  // A smooth motion: the non-affinity monitor stays low.
  EXPECT_LT(single_value(s, "record largest non-affinity"), 0.2);
  // ParaView: both sides in one time series, a snapshot every 0.1 s of the
  // 6 s pulse run (and one at the start), each with its files.
  EXPECT_EQ(expect_coupled_series(dir, 500), 61u);
  EXPECT_GT(all_rows(dir / "amplification.csv").size(), 100u);
  EXPECT_GT(all_rows(dir / "history_record.csv").size(), 100u);
}

TEST(CoupledColumn, ABadDeckNamesTheKey)
{
  const std::string m = deck_error_in(deck, "coupled_column_bad", {{"column width", "0.25"}});
  EXPECT_NE(m.find("key 'column width'"), std::string::npos) << m;
  const std::string r = deck_error_in(deck, "coupled_column_bad_record",
                                      {{"record file", "no_such_record.csv"}});
  EXPECT_NE(r.find("key 'record file'"), std::string::npos) << r;
}
