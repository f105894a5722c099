// The 2D direct shear study at reduced size: servo, trends, rate independence.
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;
using namespace study_test;

namespace
{
  const std::string small_deck = DEMFEM_SOURCE_DIR "/tests/studies/decks/direct_shear_2d_small.prm";

  /// Run the small deck with the shear velocity and output directory replaced.
  std::string run_small(const std::string &velocity, const fs::path &out)
  {
    std::string deck = read(small_deck);
    deck = std::regex_replace(deck, std::regex("set shear velocity *= *[0-9.e-]+"),
                              "set shear velocity = " + velocity);
    deck = std::regex_replace(deck, std::regex("set output directory *= *[^\n]+"),
                              "set output directory = " + out.string());
    fs::remove_all(out);
    fs::create_directories(out);
    const fs::path file = out / "deck.in.prm";
    std::ofstream(file) << deck;
    EXPECT_EQ(studies::run_deck(file.string()), 0);
    return read(out / "summary.json");
  }
} // namespace

// The servo holds the normal stress within 1 % during shearing; peak and
// residual strength grow with the normal stress; the dense specimen contracts,
// then dilates (textbook chapter 2).
TEST(DirectShear2D, ServoTrendsAndDilatancy)
{
  const fs::path out     = fs::temp_directory_path() / "demfem_direct_shear_test";
  const auto     summary = run_small("0.025", out);
  const auto     sigma   = values(summary, "normal stress [Pa]");
  const auto     peak    = values(summary, "peak shear stress [Pa]");
  const auto     res     = values(summary, "residual shear stress [Pa]");
  const auto     servo   = values(summary, "largest servo error during shearing");
  const auto     inertia = values(summary, "inertial number");
  ASSERT_EQ(sigma.size(), 2u) << summary;
  for (const double e : servo)
    EXPECT_LT(e, 0.01);
  for (const double i : inertia)
    EXPECT_LT(i, 1e-3); // quasi-static
  // In equilibrium after consolidation, the measurement circle's stress agrees
  // with the lid's within 5 %.
  const auto circle = values(summary, "circle normal stress after consolidation [Pa]");
  ASSERT_EQ(circle.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_NEAR(circle[k], sigma[k], 0.05 * sigma[k]);
  EXPECT_GT(peak[1], peak[0]);
  EXPECT_GT(res[1], res[0]);
  const auto stiffness = values(summary, "initial shear stiffness [Pa/m]");
  ASSERT_EQ(stiffness.size(), 2u);
  EXPECT_GT(stiffness[0], 0.0);
  EXPECT_GT(stiffness[1], stiffness[0]);
  EXPECT_GT(peak[0], 0.2 * sigma[0]);
  EXPECT_LT(peak[0], 1.0 * sigma[0]);

  // The deck's own measurement circles at the start of shearing (consolidated,
  // in equilibrium), placed about where the study's default circles are: their
  // mean is the lid's stress within 5 % (one circle alone may differ by more
  // in a specimen this small).
  {
    std::ifstream in(out / "sigma_300kPa" / "history.csv");
    std::string   line;
    std::vector<std::string> header, first;
    while (std::getline(in, line) && first.empty())
      {
        if (line.empty() || line[0] == '#')
          continue;
        std::istringstream s(line);
        std::string        v;
        auto              &into = header.empty() ? header : first;
        while (std::getline(s, v, ','))
          into.push_back(v);
      }
    auto at = [&](const std::string &name) {
      const auto it = std::find(header.begin(), header.end(), name);
      EXPECT_NE(it, header.end()) << name;
      return it == header.end() ? 0.0 : std::stod(first[it - header.begin()]);
    };
    const double mean = (at("left normal stress [Pa]") + at("middle normal stress [Pa]") +
                         at("right normal stress [Pa]")) / 3;
    EXPECT_NEAR(mean, at("normal stress [Pa]"), 0.05 * at("normal stress [Pa]"));
    EXPECT_GT(at("left porosity [-]"), 0.05);
    EXPECT_LT(at("left porosity [-]"), 0.3);
  }

  // Vertical displacement of the lid at 100 kPa: positive (contraction) at some
  // point early, negative (dilation) at the end.
  std::ifstream in(out / "sigma_100kPa" / "history.csv");
  std::string   line;
  double        most = 0, last = 0;
  bool          header = true;
  while (std::getline(in, line))
    {
      if (line.empty() || line[0] == '#')
        continue;
      if (header)
        {
          header = false;
          continue;
        }
      std::istringstream s(line);
      std::string        v;
      std::getline(s, v, ',');
      std::getline(s, v, ',');
      std::getline(s, v, ',');
      last = std::stod(v);
      most = std::max(most, last);
    }
  EXPECT_GT(most, 0.0);
  EXPECT_LT(last, 0.0);
}

// Halving the shear velocity changes the peak shear stress by less than 5 %.
TEST(DirectShear2D, PeakIsRateIndependent)
{
  const auto slow = values(run_small("0.025", fs::temp_directory_path() / "demfem_ds_slow"),
                           "peak shear stress [Pa]");
  const auto fast = values(run_small("0.05", fs::temp_directory_path() / "demfem_ds_fast"),
                           "peak shear stress [Pa]");
  ASSERT_EQ(slow.size(), fast.size());
  for (std::size_t k = 0; k < slow.size(); ++k)
    EXPECT_NEAR(fast[k], slow[k], 0.05 * slow[k]);
}

// The loose 3D specimen in the cylindrical box contracts during shearing, and
// its strength grows with the normal stress (textbook chapter 2, 3D test).
TEST(DirectShear3D, LooseSpecimenContractsAndStrengthGrows)
{
  const fs::path out = fs::temp_directory_path() / "demfem_direct_shear_3d_test";
  std::string    deck = read(DEMFEM_SOURCE_DIR "/tests/studies/decks/direct_shear_3d_small.prm");
  deck = std::regex_replace(deck, std::regex("set output directory *= *[^\n]+"),
                            "set output directory = " + out.string());
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "deck.in.prm") << deck;
  ASSERT_EQ(studies::run_deck((out / "deck.in.prm").string()), 0);
  const auto summary = read(out / "summary.json");
  const auto peak    = values(summary, "peak shear stress [Pa]");
  const auto res     = values(summary, "residual shear stress [Pa]");
  ASSERT_EQ(peak.size(), 2u) << summary;
  EXPECT_GT(peak[1], peak[0]);
  EXPECT_GT(res[1], res[0]);
  for (const auto *name : {"sigma_100kPa", "sigma_300kPa"})
    {
      std::ifstream in(out / name / "history.csv");
      std::string   line, last;
      while (std::getline(in, line))
        if (!line.empty() && line[0] != '#')
          last = line;
      std::istringstream s(last);
      std::string        v;
      for (int c = 0; c < 3; ++c)
        std::getline(s, v, ',');
      EXPECT_GT(std::stod(v), 0.0) << name << ": the loose specimen should have contracted";
    }
}

// The textbook's comparison of the two ways to make the specimen (Fig. 2-4):
// radius expansion (method 1) and servo compression from a tall box (method 2)
// give the same gradation and nearly the same porosity.
TEST(DirectShear2D, SpecimenMethodsAgree)
{
  std::string deck = read(small_deck);
  deck = std::regex_replace(deck, std::regex("set normal stresses *= *[^\n]+"),
                            "set normal stresses = 100e3");
  deck = std::regex_replace(deck, std::regex("set shear displacement *= *[^\n]+"),
                            "set shear displacement = 0.1e-3");
  std::vector<double> porosity;
  std::vector<std::string> gradation;
  for (const std::string method : {"servo compression", "radius expansion"})
    {
      const fs::path out = fs::temp_directory_path() / ("demfem_ds_method_" + std::to_string(porosity.size()));
      fs::remove_all(out);
      fs::create_directories(out);
      std::string d = std::regex_replace(deck, std::regex("set output directory *= *[^\n]+"),
                                         "set output directory = " + out.string() +
                                           "\n  set specimen method = " + method);
      std::ofstream(out / "deck.in.prm") << d;
      ASSERT_EQ(studies::run_deck((out / "deck.in.prm").string()), 0);
      const auto summary = read(out / "summary.json");
      EXPECT_NE(summary.find("\"specimen method\": \"" + method + "\""), std::string::npos);
      porosity.push_back(values(summary, "specimen porosity")[0]);
      gradation.push_back(read(out / "gradation.csv"));
    }
  EXPECT_NEAR(porosity[0], porosity[1], 0.02);
  // The same radii: method 1 draws the same sample and scales it by 0.7 and back.
  std::istringstream a(gradation[0]), b(gradation[1]);
  std::string        la, lb;
  std::size_t        rows = 0;
  while (std::getline(a, la) && std::getline(b, lb))
    {
      if (la.empty() || la[0] == '#' || la[0] == 'd')
        continue;
      const double da = std::stod(la), db = std::stod(lb);
      EXPECT_NEAR(da, db, 1e-12 * da);
      ++rows;
    }
  EXPECT_GT(rows, 100u);
}

// A run writes its prepared specimen as a checkpoint; a second run that
// starts from it skips the preparation and gives the same numbers, bit for
// bit. A file that is no checkpoint is reported with the deck entry.
TEST(DirectShear2D, TestsFromASavedSpecimenRepeatExactly)
{
  const fs::path first = fresh_dir("ds_specimen_first"), second = fresh_dir("ds_specimen_second");
  const std::map<std::string, std::string> short_test = {{"normal stresses", "100e3"},
                                                         {"shear displacement", "0.5e-3"}};
  auto with = [&](const fs::path &dir, std::map<std::string, std::string> extra) {
    extra.insert(short_test.begin(), short_test.end());
    extra["output directory"] = dir.string();
    return extra;
  };
  write_deck_with(small_deck, first / "deck.prm", with(first, {}));
  ASSERT_EQ(studies::run_deck((first / "deck.prm").string()), 0);
  ASSERT_TRUE(fs::exists(first / "specimen.checkpoint"));
  std::string deck = read(first / "deck.prm");
  deck = std::regex_replace(deck, std::regex("subsection direct shear"),
                            "subsection direct shear\n  set specimen from = " + (first / "specimen.checkpoint").string());
  deck = std::regex_replace(deck, std::regex("set output directory *= *[^\n]+"),
                            "set output directory = " + second.string());
  std::ofstream(second / "deck.prm") << deck;
  ASSERT_EQ(studies::run_deck((second / "deck.prm").string()), 0);
  const auto a = read(first / "summary.json"), b = read(second / "summary.json");
  EXPECT_NE(b.find("\"specimen restored from the checkpoint\": true"), std::string::npos) << b;
  for (const char *key : {"peak shear stress [Pa]", "residual shear stress [Pa]", "specimen height [m]",
                          "largest servo error during shearing"})
    EXPECT_EQ(values(a, key), values(b, key)) << key;
  EXPECT_EQ(read(first / "sigma_100kPa" / "history.csv"), read(second / "sigma_100kPa" / "history.csv"));

  std::ofstream(second / "not_a_checkpoint") << "nothing";
  deck = std::regex_replace(deck, std::regex("set specimen from = [^\n]+"),
                            "set specimen from = " + (second / "not_a_checkpoint").string());
  std::ofstream(second / "bad.prm") << deck;
  try
    {
      studies::run_deck((second / "bad.prm").string());
      ADD_FAILURE() << "a bad specimen file was accepted";
    }
  catch (const studies::DeckError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("specimen from"), std::string::npos) << what;
      EXPECT_NE(what.find("not_a_checkpoint"), std::string::npos) << what;
    }
}
