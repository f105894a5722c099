// The trapdoor study (DEM) from its deck, on a trapdoor of 16 mean diameters:
// the trapdoor carries the overburden at rest, the load falls as it goes
// down (arching), more so under a taller layer, and the least load stands
// below Terzaghi's arching formula with phi from the discs' own biaxial
// tests and K = 1; bad decks name the key.
#include <studies/deck/deck.h>
#include <studies/study_runner.h>

#include <gtest/gtest.h>

#include <cmath>

#include "study_test_helpers.h"

namespace
{
  using namespace study_test;
  const fs::path deck = fs::path(DEMFEM_SOURCE_DIR) / "studies/trapdoor_2d/trapdoor_2d.prm";
  const std::map<std::string, std::string> coarse{{"half width", "0.8"},
                                                  {"side distance", "2"},
                                                  {"calibration width", "14"},
                                                  {"plots", "false"}};
} // namespace

TEST(Trapdoor, ArchingBesideTerzaghi)
{
  const fs::path    out = run_deck_in(deck, "trapdoor_coarse", coarse);
  const std::string s   = read(out / "summary.json");
  // phi of the biaxial tests at the layers' stresses.
  const double phi = single_value(s, "friction angle [deg]");
  EXPECT_GT(phi, 20);
  EXPECT_LT(phi, 40);
  const auto ratio    = values(s, "height over half width");
  const auto rest     = values(s, "stress at rest over gamma H");
  const auto least    = values(s, "least stress over gamma H");
  const auto travel   = values(s, "travel at the least stress [m]");
  const auto terzaghi = values(s, "least over terzaghi");
  ASSERT_EQ(ratio.size(), 3u);
  for (std::size_t k = 0; k < ratio.size(); ++k)
    {
      SCOPED_TRACE(ratio[k]);
      // At rest the trapdoor carries the overburden (within 15 %: the side
      // walls' friction, a layer of few discs).
      EXPECT_NEAR(rest[k], 1, 0.15);
      // It goes down: the load falls well below the overburden.
      EXPECT_LT(least[k], 0.75 * rest[k]);
      // Terzaghi's formula with K = 1 and the biaxial phi bounds the least
      // load from above; the taller layers arch more than it allows (down
      // to about half of it at H / B = 4).
      EXPECT_LT(terzaghi[k], 1.1);
      EXPECT_GT(terzaghi[k], 0.4);
      if (k > 0)
        EXPECT_LT(least[k], least[k - 1]); // the taller the layer, the more it arches
    }
  EXPECT_GT(terzaghi[0], 0.7); // nearest to it over the lowest layer
  // The history: the load at the first record is near the load at rest, the
  // least later.
  const auto rows = all_rows(out / "h_over_b_2.0.csv");
  ASSERT_GT(rows.size(), 10u);
  EXPECT_GT(rows.front().at("trapdoor over gamma H [-]"), least[1]);
}

TEST(Trapdoor, BadDecksNameTheKey)
{
  const std::vector<BadEntry> cases{
      {{{"half width", "0.1"}}, "half width", "six mean diameters"},
      {{{"heights over half width", ""}}, "heights over half width", "at least one"},
      {{{"heights over half width", "1, 1.04"}}, "heights over half width", "first decimal"},
      {{{"heights over half width", "0.2"}}, "heights over half width", "four mean diameters"},
      {{{"record interval", "10"}}, "record interval", "within the travel"},
      {{{"calibration pressures", "1000"}}, "calibration pressures", "at least two"},
  };
  expect_deck_errors(
      [](const std::string &name, const std::map<std::string, std::string> &replace) {
        return deck_error_over(deck, coarse, name, replace);
      },
      "trapdoor_bad", cases, "trapdoor", "deck.in.prm");
}
