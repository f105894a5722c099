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

  /// Mean of a history column over its rows.
  double column_mean(const fs::path &history, const std::string &column)
  {
    const auto rows = all_rows(history);
    double     sum  = 0;
    for (const auto &row : rows)
      sum += row.at(column);
    return rows.empty() ? 0.0 : sum / static_cast<double>(rows.size());
  }

  /// Mean shear stress over the shear displacement (the area under the
  /// stress-displacement curve by the trapezoidal rule / the displacement).
  double mean_shear_stress(const fs::path &history)
  {
    const auto rows = all_rows(history);
    double     area = 0;
    for (std::size_t k = 1; k < rows.size(); ++k)
      area += 0.5 * (rows[k].at("shear stress [Pa]") + rows[k - 1].at("shear stress [Pa]")) *
              (rows[k].at("shear displacement [m]") - rows[k - 1].at("shear displacement [m]"));
    return area / rows.back().at("shear displacement [m]");
  }

  /// Run the small deck with the shear velocity, the seed and the output
  /// directory replaced.
  std::string run_small(const std::string &velocity, const fs::path &out, const int seed = 1)
  {
    std::string deck = read(small_deck);
    deck             = std::regex_replace(deck, std::regex("set shear velocity *= *[0-9.e-]+"),
                                          "set shear velocity = " + velocity);
    deck             = std::regex_replace(deck, std::regex("subsection direct shear\n"),
                                          "subsection direct shear\n  set seed = " + std::to_string(seed) + "\n");
    deck             = std::regex_replace(deck, std::regex("set output directory *= *[^\n]+"),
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
  // The servo holds the lid within 1 % in the full study (docs: 0.2-0.5 %); in
  // this specimen of some 500 discs a single slip event moves the lid's stress
  // by up to 1.3 % before the servo answers (seeds 1-6, two shear velocities:
  // 0.4-1.3 % at 100 kPa, 0.25-0.8 % at 300 kPa), hence 2 % here.
  for (const double e : servo)
    EXPECT_LT(e, 0.02);
  for (const double i : inertia)
    EXPECT_LT(i, 1e-3); // quasi-static
  // In equilibrium after consolidation, the measurement circles' stress agrees
  // with the lid's within 10 %: in a specimen of some 500 discs the three
  // circles (about 80 discs each) scatter by up to 7 % about the lid's stress
  // from one seed to another (seeds 1-6: 0.93-1.07 at both normal stresses).
  // (Without the porosity correction of the circle stress they would read
  // 1 / (1 - n) = 1.2 times too much.)
  const auto circle = values(summary, "circle normal stress after consolidation [Pa]");
  ASSERT_EQ(circle.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_NEAR(circle[k], sigma[k], 0.10 * sigma[k]);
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
  // mean is the lid's stress within 10 %, as above (one circle alone may
  // differ by more in a specimen this small).
  {
    std::ifstream            in(out / "sigma_300kPa" / "history.csv");
    std::string              line;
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
                         at("right normal stress [Pa]")) /
                        3;
    EXPECT_NEAR(mean, at("normal stress [Pa]"), 0.10 * at("normal stress [Pa]"));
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

// Halving the shear velocity changes the shear strength by less than 5 %:
// the test is quasi-static. One small specimen is a chaotic system whose
// curve changes with any change of its history (a velocity, or the rounding
// of one operation): from one shear velocity to the other the peak of a
// 500-disc specimen moves by up to 17 % and the mean shear stress over the
// shearing by up to 13 % (seeds 1-6), in either direction. So the strength
// compared is the mean shear stress over the whole shear displacement,
// averaged over four specimens (seeds 1-4) and both normal stresses: its
// scatter from one set of seeds to another is about 2 %; a rate effect would
// shift all eight the same way.
TEST(DirectShear2D, StrengthIsRateIndependent)
{
  double ratio = 0;
  int    n     = 0;
  for (const int seed : {1, 2, 3, 4})
    {
      const fs::path slow = fs::temp_directory_path() / ("demfem_ds_slow_" + std::to_string(seed));
      const fs::path fast = fs::temp_directory_path() / ("demfem_ds_fast_" + std::to_string(seed));
      run_small("0.025", slow, seed);
      run_small("0.05", fast, seed);
      for (const char *test : {"sigma_100kPa", "sigma_300kPa"})
        {
          const double tau_slow = mean_shear_stress(slow / test / "history.csv");
          const double tau_fast = mean_shear_stress(fast / test / "history.csv");
          EXPECT_GT(tau_slow, 0.0);
          ratio += tau_fast / tau_slow;
          ++n;
        }
    }
  ASSERT_EQ(n, 8);
  EXPECT_NEAR(ratio / n, 1.0, 0.05);
}

// The loose 3D specimen in the cylindrical box contracts during shearing, and
// its strength grows with the normal stress (textbook chapter 2, 3D test).
TEST(DirectShear3D, LooseSpecimenContractsAndStrengthGrows)
{
  const fs::path out  = fs::temp_directory_path() / "demfem_direct_shear_3d_test";
  std::string    deck = read(DEMFEM_SOURCE_DIR "/tests/studies/decks/direct_shear_3d_small.prm");
  deck                = std::regex_replace(deck, std::regex("set output directory *= *[^\n]+"),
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
  // Contraction: the lid's mean vertical displacement over the shearing is
  // downwards (positive). (Its last value is not a safe measure in a specimen
  // of some 300 spheres: it went either way from one seed to another, while the
  // mean was 1.9e-5 to 1.2e-4 m, seeds 1-4.)
  for (const auto *name : {"sigma_100kPa", "sigma_300kPa"})
    EXPECT_GT(column_mean(out / name / "history.csv", "vertical displacement [m]"), 0.0)
        << name << ": the loose specimen should have contracted";
}

// The textbook's comparison of the two ways to make the specimen (Fig. 2-4):
// radius expansion (method 1) and servo compression from a tall box (method 2)
// give the same gradation and nearly the same porosity.
TEST(DirectShear2D, SpecimenMethodsAgree)
{
  std::string deck = read(small_deck);
  deck             = std::regex_replace(deck, std::regex("set normal stresses *= *[^\n]+"),
                                        "set normal stresses = 100e3");
  deck             = std::regex_replace(deck, std::regex("set shear displacement *= *[^\n]+"),
                                        "set shear displacement = 0.1e-3");
  std::vector<double>      porosity;
  std::vector<std::string> gradation;
  for (const std::string method : {"servo compression", "radius expansion"})
    {
      const fs::path out = fs::temp_directory_path() /
                           ("demfem_ds_method_" + std::to_string(porosity.size()));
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
  deck             = std::regex_replace(deck, std::regex("subsection direct shear"),
                                        "subsection direct shear\n  set specimen from = " +
                                            (first / "specimen.checkpoint").string());
  deck             = std::regex_replace(deck, std::regex("set output directory *= *[^\n]+"),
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
