// The Brazilian test of a bonded disc at reduced size.
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <fstream>

using namespace study_test;

namespace
{
  const fs::path small_deck = DEMFEM_SOURCE_DIR "/tests/studies/decks/brazilian_2d_small.prm";

  std::string run(const std::string &name, std::map<std::string, std::string> replace)
  {
    const fs::path dir = fresh_dir(name);
    replace["output directory"] = dir.string();
    write_deck_with(small_deck, dir / "deck.in.prm", replace);
    EXPECT_EQ(studies::run_deck((dir / "deck.in.prm").string()), 0);
    return read(dir / "summary.json");
  }
} // namespace

// The disc splits in tension along the loading axis: the cracks formed by the
// peak load lie near the vertical diameter and a good share of them in the
// central half, the crack pattern at the end is a band along that diameter,
// and tension cracks far outnumber shear cracks. The test is quasi-static:
// halving the platen velocity changes the tensile strength 2 F / (pi D t) by
// less than 5 %. The crack file has one row per broken bond, and the
// history's last row counts them.
TEST(Brazilian2D, SplitsAlongTheLoadingAxisAndIsQuasiStatic)
{
  const auto fast = run("brazilian_fast", {{"platen velocity", "0.02"}});
  const auto slow = run("brazilian_slow", {{"platen velocity", "0.01"}});
  const double sigma_fast = values(fast, "tensile strength [Pa]").at(0);
  const double sigma_slow = values(slow, "tensile strength [Pa]").at(0);
  EXPECT_NEAR(sigma_fast, sigma_slow, 0.05 * sigma_slow) << fast << slow;
  EXPECT_GT(sigma_slow, 0.1 * 1e6); // against pb_ten = 1 MPa
  EXPECT_LT(sigma_slow, 1.0 * 1e6);
  EXPECT_NE(slow.find("\"status\": \"completed: the load fell below the post-peak ratio\""), std::string::npos);
  EXPECT_LT(values(slow, "cracks at peak: mean distance from the loading axis / R").at(0), 0.2);
  EXPECT_GT(values(slow, "cracks at peak: share within half a radius of the centre").at(0), 0.3);
  EXPECT_LT(values(slow, "all cracks: mean distance from the loading axis / R").at(0), 0.25);
  const double tension = values(slow, "tension cracks").at(0), shear = values(slow, "shear cracks").at(0);
  EXPECT_GT(tension, 5 * shear);
  EXPECT_GT(tension, 20.0);
  const fs::path dir = fs::temp_directory_path() / "demfem_brazilian_slow";
  std::size_t   rows = 0;
  std::ifstream cracks(dir / "cracks.csv");
  for (std::string line; std::getline(cracks, line);)
    rows += !line.empty() && line[0] != '#';
  EXPECT_EQ(rows, static_cast<std::size_t>(tension + shear) + 1); // and the header
  const auto last = last_row(dir / "history.csv");
  EXPECT_EQ(last.at("tension cracks [-]"), tension);
  EXPECT_EQ(last.at("shear cracks [-]"), shear);
}

// Bad input: the Brazilian study is 2D; a parallel bond needs a stiffness.
TEST(Brazilian2D, BadDecksAreRefusedNamingTheKey)
{
  auto error = [](const std::string &name, const std::map<std::string, std::string> &replace) {
    const fs::path dir = fresh_dir(name);
    auto           r   = replace;
    r["output directory"] = dir.string();
    write_deck_with(small_deck, dir / "deck.in.prm", r);
    try
      {
        studies::run_deck((dir / "deck.in.prm").string());
      }
    catch (const studies::DeckError &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  const auto in_3d = error("brazilian_3d", {{"dimension", "3"}});
  EXPECT_NE(in_3d.find("study"), std::string::npos) << in_3d;
  EXPECT_NE(in_3d.find("2D"), std::string::npos) << in_3d;
  const auto no_stiffness = error("brazilian_soft", {{"bond effective modulus", "0"}});
  EXPECT_NE(no_stiffness.find("bond effective modulus"), std::string::npos) << no_stiffness;
}

// Uniaxial compression of a rectangle of the same bonded material: the test
// is quasi-static (halving the platen velocity changes the UCS by less than
// 5 %), the material is several times stronger in compression than in
// tension (UCS / sigma_t of the Brazilian disc between 2 and 20: bonded
// discs are known for a low ratio against rock's 10-20, Potyondy and Cundall
// 2004), E50 is positive and the specimen fails in tension cracks.
TEST(Uniaxial2D, StrongerInCompressionThanInTensionAndQuasiStatic)
{
  const fs::path deck = DEMFEM_SOURCE_DIR "/tests/studies/decks/uniaxial_2d_small.prm";
  auto ucs_run = [&](const std::string &name, const std::string &velocity) {
    const fs::path dir = fresh_dir(name);
    write_deck_with(deck, dir / "deck.in.prm", {{"platen velocity", velocity}, {"output directory", dir.string()}});
    EXPECT_EQ(studies::run_deck((dir / "deck.in.prm").string()), 0);
    return read(dir / "summary.json");
  };
  const auto fast = ucs_run("uniaxial_fast", "0.02");
  const auto slow = ucs_run("uniaxial_slow", "0.01");
  const double ucs_fast = values(fast, "uniaxial compressive strength [Pa]").at(0);
  const double ucs_slow = values(slow, "uniaxial compressive strength [Pa]").at(0);
  EXPECT_NEAR(ucs_fast, ucs_slow, 0.05 * ucs_slow) << fast << slow;
  EXPECT_GT(values(slow, "Young's modulus E50 [Pa]").at(0), 0.0);
  EXPECT_GT(values(slow, "tension cracks").at(0), 5 * values(slow, "shear cracks").at(0));
  const double sigma_t = values(run("uniaxial_brazilian", {}), "tensile strength [Pa]").at(0);
  EXPECT_GT(ucs_slow / sigma_t, 2.0);
  EXPECT_LT(ucs_slow / sigma_t, 20.0);
}
