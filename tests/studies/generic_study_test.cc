// The generic study end to end on small decks.
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;
using namespace study_test;

namespace
{
  std::string settling_deck(const fs::path &dir, const std::string &extra_simulation = "")
  {
    return R"(
set dimension = 2
set materials = grain
set walls = box
set measurement regions = middle
subsection region middle
  set centre = 0.01, 0.006
  set radius = 0.004
end
subsection simulation
  set gravity = 0, -9.81
  set local damping = 0.7
)" + extra_simulation +
           R"(
end
subsection material grain
  set normal stiffness = 1e6
  set shear stiffness = 1e6
  set friction = 0.3
end
subsection wall box
  set type = box
  set points = 0, 0; 0.02, 0.04
  set material = grain
end
subsection particles
  set count = 60
  set minimum radius = 0.8e-3
  set maximum radius = 1e-3
  set region = 0, 0; 0.02, 0.03
  set material = grain
end
subsection run
  set end time = 0
  set target unbalanced ratio = 1e-4
  set maximum steps = 200000
  set output directory = )" +
           dir.string() + R"(
  set trajectory ids = 1, 2
  set progress interval = 0
end
)";
  }
} // namespace

// A settled assembly in a box: the floor carries the weight of all particles
// (static equilibrium), and the results are all there.
TEST(GenericStudy, SettledPileRestsItsWeightOnTheFloor)
{
  const auto dir  = fresh_dir("generic_settle");
  const auto deck = dir / "settle.prm";
  std::ofstream(deck) << settling_deck(dir);
  ASSERT_EQ(studies::run_deck(deck.string()), 0);

  const auto summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("target unbalanced ratio"), std::string::npos) << summary;
  EXPECT_TRUE(fs::exists(dir / "particles.xdmf"));
  EXPECT_TRUE(fs::exists(dir / "particles_000000.h5"));
  EXPECT_TRUE(fs::exists(dir / "trajectories.csv"));
  EXPECT_TRUE(fs::exists(dir / "deck.prm"));
  // The gradation curve: one row per particle, ending at 1.
  {
    std::ifstream in(dir / "gradation.csv");
    std::string   line, last;
    int           rows = 0;
    while (std::getline(in, line))
      if (!line.empty() && line[0] != '#' && line[0] != 'd')
        {
          last = line;
          ++rows;
        }
    EXPECT_EQ(rows, 60);
    EXPECT_NEAR(std::stod(last.substr(last.find(',') + 1)), 1.0, 1e-12);
  }

  // Static equilibrium: the walls carry the whole weight M g (per metre of
  // thickness in 2D), once the unbalanced ratio is small.
  const auto at = summary.find("\"particle mass [kg]\": ");
  ASSERT_NE(at, std::string::npos) << summary;
  const double mass = std::stod(summary.substr(at + 21));
  const auto   row  = last_row(dir / "history.csv");
  const double load = row.at("box bottom force y [N]") + row.at("box left force y [N]") +
                      row.at("box right force y [N]") + row.at("box top force y [N]");
  EXPECT_NEAR(load, -mass * 9.81, 2e-3 * mass * 9.81);
  EXPECT_LT(row.at("unbalanced ratio [-]"), 1e-4);
  EXPECT_GT(row.at("coordination number [-]"), 2.0);
  // The measurement circle in the lower half of the pile: a dense disc packing,
  // compressed vertically by less than the whole weight over the box width
  // (the stress at the floor, the most any point of the pile can carry).
  EXPECT_GT(row.at("middle porosity [-]"), 0.08);
  EXPECT_LT(row.at("middle porosity [-]"), 0.3);
  EXPECT_GT(row.at("middle stress yy [Pa]"), 0.0);
  EXPECT_LT(row.at("middle stress yy [Pa]"), mass * 9.81 / 0.02);
  EXPECT_GT(row.at("middle coordination number [-]"), 2.5);
}

// A run whose time step is far too large stops with a diagnostic, keeps what it
// computed, and says so in the summary.
TEST(GenericStudy, DivergingRunStopsWithDiagnosticAndKeepsResults)
{
  const auto dir  = fresh_dir("generic_diverge");
  const auto deck = dir / "diverge.prm";
  std::ofstream(deck) << settling_deck(dir, "  set time step = 1e-2\n");
  EXPECT_EQ(studies::run_deck(deck.string()), 2);
  const auto summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"diverged\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("particle id"), std::string::npos) << summary;
  EXPECT_TRUE(fs::exists(dir / "history.csv"));
  EXPECT_TRUE(fs::exists(dir / "particles.xdmf"));
}

// Particles from a CSV file: two discs approaching head-on, frictionless and
// elastic, exchange their velocities (equal masses).
TEST(GenericStudy, ParticlesFromCsvFile)
{
  const auto dir = fresh_dir("generic_csv");
  std::ofstream(dir / "two.csv") << "# two discs\nid,x,y,radius,vx,vy,material\n"
                                 << "7,-0.0011,0,1e-3,0.1,0,grain\n"
                                 << "9,0.0011,0,1e-3,-0.1,0,grain\n";
  const auto deck = dir / "two.prm";
  std::ofstream(deck) << R"(
set materials = grain
subsection simulation
  set gravity = 0, 0
  set time step safety factor = 0.05
end
subsection material grain
  set normal stiffness = 1e6
  set friction = 0
end
subsection particles
  set source = file
  set file = two.csv
end
subsection run
  set end time = 0.002
  set output directory = )" + dir.string() +
                             R"(
  set trajectory ids = 7, 9
  set trajectory interval = 1000000
  set progress interval = 0
end
)";
  ASSERT_EQ(studies::run_deck(deck.string()), 0);
  // Last two rows of the trajectories: ids 7 and 9 with their x velocities.
  std::ifstream            in(dir / "trajectories.csv");
  std::string              line;
  std::vector<std::string> rows;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#')
      rows.push_back(line);
  ASSERT_GE(rows.size(), 3u);
  auto column = [](const std::string &row, int c) {
    std::istringstream s(row);
    std::string        v;
    for (int k = 0; k <= c; ++k)
      std::getline(s, v, ',');
    return std::stod(v);
  };
  const auto &a = rows[rows.size() - 2], &b = rows[rows.size() - 1];
  EXPECT_EQ(column(a, 1), 7);
  EXPECT_EQ(column(b, 1), 9);
  EXPECT_NEAR(column(a, 4), -0.1, 1e-4); // vx of particle 7 after the collision
  EXPECT_NEAR(column(b, 4), 0.1, 1e-4);
}

namespace
{
  /// The two-stage biaxial deck of the tests below (250 discs, 30 mm box).
  std::string biaxial_deck(const fs::path &dir, const std::string &law = "linear",
                           const std::string &rolling_friction = "0")
  {
    return R"(
set dimension = 2
set materials = grain, steel
set walls = box
set stages = isotropic, compression
subsection simulation
  set contact law = )" +
           law + R"(
  set gravity = 0, 0
  set local damping = 0.7
end
subsection material grain
  set density = 2600
  set normal stiffness = 1e7
  set shear stiffness = 1e7
  set friction = 0.5
  set rolling friction = )" +
           rolling_friction + R"(
end
subsection material steel
  set normal stiffness = 1e7
  set shear stiffness = 1e7
  set friction = 0
end
subsection wall box
  set type = box
  set points = 0, 0; 0.03, 0.03
  set material = steel
end
subsection particles
  set count = 250
  set minimum radius = 0.6e-3
  set maximum radius = 0.9e-3
  set region = 0, 0; 0.03, 0.03
  set material = grain
end
subsection stage isotropic
  set friction = grain: 0
  set servos = box: 50e3
  set servo maximum velocity = 0.5
  set target unbalanced ratio = 1e-3
  set servo tolerance = 0.01
  set maximum steps = 300000
end
subsection stage compression
  set friction = grain: 0.5
  set servos = box left: 50e3; box right: 50e3
  set servo maximum velocity = 0.5
  set wall velocities = box top: 0, -0.0025; box bottom: 0, 0.0025
  set strain walls = box top, box bottom
  set strain = 0.04
end
subsection run
  set history interval = 200
  set output directory = )" +
           dir.string() + R"(
  set progress interval = 0
end
)";
  }

  /// Width and height of the biaxial specimen (the 30 mm box, its walls
  /// moved) in a history row.
  double biaxial_width(const std::map<std::string, double> &r)
  {
    return 0.03 + r.at("box right displacement x [m]") - r.at("box left displacement x [m]");
  }
  double biaxial_height(const std::map<std::string, double> &r)
  {
    return 0.03 + r.at("box top displacement y [m]") - r.at("box bottom displacement y [m]");
  }

  /// Axial over lateral stress of a biaxial history row (stresses over the
  /// current specimen size).
  double stress_ratio(const std::map<std::string, double> &r)
  {
    return (r.at("box top force y [N]") / biaxial_width(r)) /
           (r.at("box right force x [N]") / biaxial_height(r));
  }
} // namespace

// Staged loading from the deck, PFC's biaxial protocol in two stages: a
// frictionless isotropic compression by four servo walls to 50 kPa, then, with
// friction switched on, the platens move at a constant velocity while the side
// walls hold 50 kPa, until 4 % axial strain. The servos hold their stress
// (1 % tolerance at the end of stage 1, 2 % during the compression), stage 2
// ends at the strain it names, and friction makes the specimen carry a
// deviatoric load.
TEST(GenericStudy, StagedBiaxialCompressionFromTheDeck)
{
  const auto dir  = fresh_dir("generic_stages");
  const auto deck = dir / "stages.prm";
  std::ofstream(deck) << biaxial_deck(dir);
  ASSERT_EQ(studies::run_deck(deck.string()), 0);
  const auto summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"end\": \"reached the target unbalanced ratio\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"end\": \"reached the stage's strain\""), std::string::npos) << summary;

  const auto rows = all_rows(dir / "history.csv");
  ASSERT_GT(rows.size(), 10u);
  const auto width = biaxial_width, height = biaxial_height;
  auto       lateral = [&](const std::map<std::string, double> &r) {
    return r.at("box right force x [N]") / height(r);
  };
  auto axial = [&](const std::map<std::string, double> &r) { return r.at("box top force y [N]") / width(r); };
  // End of stage 1: the last row of stage 1, all four walls at 50 kPa.
  std::size_t end_1 = 0;
  while (end_1 + 1 < rows.size() && rows[end_1 + 1].at("stage [-]") == 1)
    ++end_1;
  ASSERT_EQ(rows[end_1].at("stage [-]"), 1);
  EXPECT_NEAR(lateral(rows[end_1]), 50e3, 0.015 * 50e3);
  EXPECT_NEAR(axial(rows[end_1]), 50e3, 0.015 * 50e3);
  EXPECT_NEAR(-rows[end_1].at("box left force x [N]") / height(rows[end_1]), 50e3, 0.015 * 50e3);

  // Stage 2: strain 4 % (within a step's travel), lateral stress held, and a
  // deviatoric load from the friction switched on.
  const auto  &last   = rows.back();
  const double strain = 1 - height(last) / height(rows[end_1]);
  EXPECT_EQ(last.at("stage [-]"), 2);
  EXPECT_GE(strain, 0.04);
  EXPECT_LT(strain, 0.0405);
  double largest_error = 0, peak_ratio = 0;
  for (std::size_t k = end_1 + 3; k < rows.size(); ++k)
    {
      largest_error = std::max(largest_error, std::abs(lateral(rows[k]) / 50e3 - 1));
      peak_ratio    = std::max(peak_ratio, stress_ratio(rows[k]));
    }
  EXPECT_LT(largest_error, 0.02);
  EXPECT_GT(peak_ratio, 1.5);
  // The servo state in the history: the side walls under servo at 50 kPa in
  // both stages, the platens only in the first.
  EXPECT_EQ(rows[end_1].at("box top servo target [Pa]"), 50e3);
  EXPECT_EQ(last.at("box top servo target [Pa]"), 0);
  EXPECT_EQ(last.at("box right servo target [Pa]"), 50e3);
  EXPECT_NEAR(last.at("box right servo stress [Pa]"), 50e3, 0.02 * 50e3);
}

namespace
{
  std::string sweep_deck(const fs::path &dir, const std::string &values)
  {
    return R"(
set materials = grain
set walls = box
subsection material grain
  set normal stiffness = 1e6
end
subsection wall box
  set type = box
  set points = 0, 0; 0.02, 0.04
  set material = grain
end
subsection particles
  set count = 10
  set minimum radius = 0.8e-3
  set maximum radius = 1e-3
  set region = 0, 0; 0.02, 0.03
  set material = grain
end
subsection run
  set end time = 0.005
  set output directory = )" +
           dir.string() + R"(
  set progress interval = 0
end
subsection sweep
  set entry = particles/count
  set values = )" +
           values + R"(
end
)";
  }
} // namespace

// A sweep runs the deck once per value, each in its own folder, and gathers the
// summaries in sweep.json: the swept particle count is the count each run has.
TEST(GenericStudy, SweepRunsOncePerValue)
{
  const auto dir  = fresh_dir("generic_sweep");
  const auto deck = dir / "sweep.prm";
  std::ofstream(deck) << sweep_deck(dir / "out", "12 | 25 | 40");
  ASSERT_EQ(studies::run_deck(deck.string()), 0);
  const auto sweep = read(dir / "out" / "sweep.json");
  for (const auto &[folder, count] :
       std::vector<std::pair<std::string, int>>{{"1_12", 12}, {"2_25", 25}, {"3_40", 40}})
    {
      const auto summary = read(dir / "out" / folder / "summary.json");
      EXPECT_NE(summary.find("\"particles\": " + std::to_string(count) + ","), std::string::npos) << summary;
      EXPECT_NE(sweep.find("\"folder\": \"" + folder + "\""), std::string::npos) << sweep;
      EXPECT_TRUE(fs::exists(dir / "out" / folder / "history.csv"));
    }
  EXPECT_NE(sweep.find("\"particles\": 40,"), std::string::npos) << sweep;

  // The table: one row per value with the summary's numbers.
  const auto table = read(dir / "out" / "sweep.csv");
  EXPECT_NE(table.find("\nvalue,"), std::string::npos) << table;
  EXPECT_NE(table.find("\n25,2,"), std::string::npos) << table; // value, dimension, ...

  // The same sweep as two processes at a time: the same numbers.
  std::string parallel = sweep_deck(dir / "parallel", "12 | 25 | 40");
  parallel.replace(parallel.find("subsection sweep\n"), 17, "subsection sweep\n  set processes = 2\n");
  std::ofstream(dir / "parallel.prm") << parallel;
  ASSERT_EQ(studies::run_deck((dir / "parallel.prm").string()), 0);
  for (const std::string folder : {"1_12", "2_25", "3_40"})
    {
      auto energy = [](const std::string &summary) {
        const auto at = summary.find("\"kinetic energy [J]\": ");
        return at == std::string::npos ? std::string() : summary.substr(at, summary.find('\n', at) - at);
      };
      const auto a = energy(read(dir / "out" / folder / "summary.json"));
      EXPECT_FALSE(a.empty());
      EXPECT_EQ(a, energy(read(dir / "parallel" / folder / "summary.json"))) << folder;
    }
}

// A value the entry does not allow, or an entry the deck does not declare, stops
// the sweep before any run, naming the sweep's key.
TEST(GenericStudy, SweepChecksItsValuesBeforeAnyRun)
{
  const auto dir  = fresh_dir("generic_sweep_bad");
  const auto deck = dir / "sweep.prm";
  std::ofstream(deck) << sweep_deck(dir / "out", "12 | many");
  try
    {
      studies::run_deck(deck.string());
      FAIL() << "a bad sweep value was accepted";
    }
  catch (const studies::DeckError &e)
    {
      const std::string m = e.what();
      EXPECT_NE(m.find("section 'sweep', key 'values'"), std::string::npos) << m;
      EXPECT_NE(m.find("'many'"), std::string::npos) << m;
    }
  EXPECT_FALSE(fs::exists(dir / "out"));

  std::string text = sweep_deck(dir / "out", "12");
  text.replace(text.find("particles/count"), 15, "particles/cout");
  std::ofstream(deck) << text;
  try
    {
      studies::run_deck(deck.string());
      FAIL() << "an undeclared sweep entry was accepted";
    }
  catch (const studies::DeckError &e)
    {
      const std::string m = e.what();
      EXPECT_NE(m.find("key 'entry'"), std::string::npos) << m;
    }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// PFC's ball distribute from the deck: the region is filled to the porosity
// asked for (within one particle), the overlaps are relaxed before the run, and
// the specimen then comes to rest in its box.
TEST(GenericStudy, DistributedSpecimenIsRelaxedBeforeTheRun)
{
  const auto dir  = fresh_dir("generic_distribute");
  const auto deck = dir / "distribute.prm";
  std::ofstream(deck) << R"(
set materials = grain
set walls = box
subsection simulation
  set gravity = 0, 0
  set local damping = 0.7
end
subsection material grain
  set density = 2000
  set normal stiffness = 1e6
  set shear stiffness = 1e6
  set friction = 0.3
end
subsection wall box
  set type = box
  set points = 0, 0; 0.02, 0.02
  set material = grain
end
subsection particles
  set source = distribute
  set porosity = 0.2
  set minimum radius = 0.4e-3
  set maximum radius = 0.6e-3
  set region = 0, 0; 0.02, 0.02
  set material = grain
end
subsection run
  set end time = 0
  set target unbalanced ratio = 1e-3
  set maximum steps = 100000
  set output directory = )" + dir.string() +
                             R"(
  set progress interval = 0
end
)";
  ASSERT_EQ(studies::run_deck(deck.string()), 0);
  const auto summary = read(dir / "summary.json");
  const auto at      = summary.find("largest overlap ");
  ASSERT_NE(at, std::string::npos) << summary;
  EXPECT_LE(std::stod(summary.substr(at + 16)), 0.01) << summary;
  EXPECT_NE(summary.find("reached the target unbalanced ratio"), std::string::npos) << summary;
  const auto   m        = summary.find("\"particle mass [kg]\": ");
  const double solid    = std::stod(summary.substr(m + 22)) / 2000;
  const double one_disc = 3.14159 * 0.6e-3 * 0.6e-3;
  EXPECT_NEAR(1 - solid / 4e-4, 0.2, one_disc / 4e-4);
}

// In 3D: a specimen distributed in a box and brought to equilibrium under six
// servo walls at 100 kPa. A measurement sphere that holds the whole specimen
// gives, scaled by its volume over the box's, the walls' stress on each axis
// (the average stress of all particles is their boundary load: sum over all
// contacts of branch x force = sum over wall contacts of position x force),
// within 1 % (the unbalanced forces left at a ratio of 1e-3). A sphere in the
// middle reads more: the layers along the walls are looser and carry less.
TEST(GenericStudy, MeasurementSphereOverTheWholeSpecimenGivesTheWallStress)
{
  const auto dir  = fresh_dir("generic_sphere_3d");
  const auto deck = dir / "iso.prm";
  std::ofstream(deck) << R"(
set dimension = 3
set materials = grain, steel
set walls = box
set measurement regions = all
set stages = isotropic
subsection region all
  set centre = 6e-3, 6e-3, 6e-3
  set radius = 11e-3
end
subsection simulation
  set gravity = 0, 0, 0
  set local damping = 0.7
end
subsection material grain
  set density = 2600
  set normal stiffness = 1e6
  set shear stiffness = 1e6
  set friction = 0.3
end
subsection material steel
  set normal stiffness = 1e6
  set shear stiffness = 1e6
  set friction = 0
end
subsection wall box
  set type = box
  set points = 0, 0, 0; 12e-3, 12e-3, 12e-3
  set material = steel
end
subsection particles
  set source = distribute
  set porosity = 0.45
  set minimum radius = 0.4e-3
  set maximum radius = 0.6e-3
  set region = 0, 0, 0; 12e-3, 12e-3, 12e-3
  set material = grain
end
subsection stage isotropic
  set servos = box: 100e3
  set servo maximum velocity = 0.2
  set target unbalanced ratio = 1e-3
  set servo tolerance = 0.005
  set maximum steps = 200000
end
subsection run
  set history interval = 1000
  set output directory = )" + dir.string() +
                             R"(
  set progress interval = 0
end
)";
  ASSERT_EQ(studies::run_deck(deck.string()), 0);
  const auto summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"end\": \"reached the target unbalanced ratio\""), std::string::npos) << summary;
  const auto last  = last_row(dir / "history.csv");
  auto       width = [&](const std::string &lower, const std::string &upper, const char *axis) {
    return 12e-3 + last.at("box " + upper + " displacement " + axis + " [m]") -
           last.at("box " + lower + " displacement " + axis + " [m]");
  };
  const double box = width("left", "right", "x") * width("front", "back", "y") * width("bottom", "top", "z");
  const double scale = 4.0 / 3.0 * 3.14159265358979 * std::pow(11e-3, 3) / box;
  for (const char *axis : {"x", "y", "z"})
    {
      const std::string wall = std::string("box ") + (axis[0] == 'x'   ? "right"
                                                      : axis[0] == 'y' ? "back"
                                                                       : "top");
      EXPECT_NEAR(last.at(wall + " servo stress [Pa]"), 100e3, 0.006 * 100e3) << wall;
      const double region = scale * last.at(std::string("all stress ") + axis + axis + " [Pa]");
      EXPECT_NEAR(region, 100e3, 0.01 * 100e3) << axis;
    }
}

// Rolling resistance (rrlinear, mu_r = 0.3) makes the same disc specimen
// stronger: the peak stress ratio of the biaxial compression rises (PFC users'
// reason to use it; textbook chapter 3).
TEST(GenericStudy, RollingResistanceRaisesTheBiaxialStrength)
{
  double peak[2] = {0, 0};
  int    k       = 0;
  for (const auto &[law, mu_r] :
       std::vector<std::pair<std::string, std::string>>{{"linear", "0"}, {"rrlinear", "0.3"}})
    {
      const auto dir = fresh_dir("generic_rolling_" + law);
      std::ofstream(dir / "biaxial.prm") << biaxial_deck(dir, law, mu_r);
      ASSERT_EQ(studies::run_deck((dir / "biaxial.prm").string()), 0);
      for (const auto &row : all_rows(dir / "history.csv"))
        if (row.at("stage [-]") == 2)
          peak[k] = std::max(peak[k], stress_ratio(row));
      ++k;
    }
  EXPECT_GT(peak[1], 1.1 * peak[0]) << "linear " << peak[0] << ", rrlinear " << peak[1];
}

// Strain-rate control from the deck: the platens of the biaxial test driven at
// 5 /s of (logarithmic) axial strain rate shorten the specimen by ln(H0/H) =
// rate x time, here to 3 % of nominal strain in the stage's duration (within
// 1 %: the extent of the particles, which sets the platen speed, is the
// platens' distance less the wall overlaps; measured 0.6 %).
TEST(GenericStudy, StrainRateControlledPlatens)
{
  const auto        dir     = fresh_dir("generic_strain_rate");
  std::string       deck    = biaxial_deck(dir);
  const std::string platens = "  set wall velocities = box top: 0, -0.0025; box bottom: 0, 0.0025\n"
                              "  set strain walls = box top, box bottom\n  set strain = 0.04\n";
  const auto        at      = deck.find(platens);
  ASSERT_NE(at, std::string::npos);
  const double rate = 5, duration = std::log(1 / (1 - 0.03)) / rate;
  deck.replace(at, platens.size(),
               "  set strain rate walls = box top, box bottom\n  set strain rate = 5\n"
               "  set duration = " +
                   std::to_string(duration) + "\n");
  std::ofstream(dir / "rate.prm") << deck;
  ASSERT_EQ(studies::run_deck((dir / "rate.prm").string()), 0);
  const auto  rows   = all_rows(dir / "history.csv");
  const auto  height = biaxial_height;
  std::size_t end_1  = 0;
  while (end_1 + 1 < rows.size() && rows[end_1 + 1].at("stage [-]") == 1)
    ++end_1;
  const double log_strain = std::log(height(rows[end_1]) / height(rows.back()));
  const double elapsed    = rows.back().at("time [s]") - rows[end_1].at("time [s]");
  EXPECT_NEAR(log_strain / elapsed, rate, 0.01 * rate);
  EXPECT_NEAR(log_strain, rate * duration, 0.01 * rate * duration); // 3 % of nominal strain
}

// Clumps in a deck: the particles of the settling deck replaced by two-disc
// clumps of their volume. They make the same mass as the balls of the deck
// without clumps (the same radii, drawn from the same seed), and once settled
// the walls carry that weight.
TEST(GenericStudy, ClumpsMakeTheMassOfTheirBallsAndRestOnTheFloor)
{
  const auto balls_dir = fresh_dir("generic_clump_balls");
  const auto dir       = fresh_dir("generic_clumps");
  std::ofstream(balls_dir / "balls.prm") << settling_deck(balls_dir);
  std::ofstream(dir / "clumps.prm") << settling_deck(dir) << R"(
subsection clumps
  set placement = replace balls
  set pebbles   = 0, 0, 1; 1, 0, 0.8
  set seed      = 3
end
)";
  ASSERT_EQ(studies::run_deck((balls_dir / "balls.prm").string()), 0);
  ASSERT_EQ(studies::run_deck((dir / "clumps.prm").string()), 0);
  const auto mass_in = [](const fs::path &summary_file) {
    const auto summary = read(summary_file);
    const auto at      = summary.find("\"particle mass [kg]\": ");
    EXPECT_NE(at, std::string::npos) << summary;
    return std::stod(summary.substr(at + 21));
  };
  const double balls_mass = mass_in(balls_dir / "summary.json");
  const double mass       = mass_in(dir / "summary.json");
  EXPECT_NEAR(mass / balls_mass, 1.0, 1e-12);
  const auto summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"clumps\": 60"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"particles\": 120"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos) << summary;
  const auto   row  = last_row(dir / "history.csv");
  const double load = row.at("box bottom force y [N]") + row.at("box left force y [N]") +
                      row.at("box right force y [N]") + row.at("box top force y [N]");
  EXPECT_NEAR(load, -mass * 9.81, 2e-3 * mass * 9.81);
  EXPECT_LT(row.at("unbalanced ratio [-]"), 1e-4);
}

// A clump section without pebbles, or with a pebble of no radius, stops the
// deck before any run, naming the section and the key.
TEST(GenericStudy, BadClumpTemplateNamesTheKey)
{
  for (const std::string pebbles : {"", "0, 0, 1; 1, 0, 0"})
    {
      const auto dir = fresh_dir("generic_clumps_bad");
      std::ofstream(dir / "bad.prm") << settling_deck(dir / "out") << R"(
subsection clumps
  set placement = replace balls
  set pebbles   = )" + pebbles + R"(
end
)";
      try
        {
          studies::run_deck((dir / "bad.prm").string());
          FAIL() << "a bad clump template was accepted: '" << pebbles << "'";
        }
      catch (const studies::DeckError &e)
        {
          const std::string m = e.what();
          EXPECT_NE(m.find("clumps"), std::string::npos) << m;
          EXPECT_NE(m.find("pebbles"), std::string::npos) << m;
        }
      EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
    }
}

namespace
{
  /// A row of eight touching discs of radius 1 mm along x (ids 1-5 rock at
  /// x = 0, 2, ..., 8 mm, ids 6-8 sand at 10, 12, 14 mm), disc 1 moving off
  /// at 1 m/s; stage 'left' bonds the rock discs whose centres lie in the
  /// region 'left' (x = 0-6 mm) with parallel bonds, stage 'rest' all rock
  /// discs with contact bonds. `left` and `rest` replace entries of the stages.
  /// `block` with the `set KEY = VALUE` lines of `extra`: each replaces the
  /// line of its key, or is added (a deck gives a key once).
  std::string with_entries(std::string block, const std::string &extra)
  {
    std::istringstream in(extra);
    for (std::string line; std::getline(in, line);)
      {
        const auto        set = line.find("set "), eq = line.find('=');
        const std::string key = line.substr(set, eq - set);
        const auto        at  = block.find(key);
        if (at == std::string::npos)
          block += line + "\n";
        else
          block.replace(at, block.find('\n', at) - at, line.substr(set));
      }
    return block;
  }

  std::string bonding_deck(const fs::path &dir, const std::string &left = "", const std::string &rest = "")
  {
    std::ofstream csv(dir / "row.csv");
    csv << "id,x,y,radius,vx,vy,material\n";
    for (int k = 0; k < 8; ++k)
      csv << k + 1 << "," << 2e-3 * k << ",0,1e-3," << (k == 0 ? -1 : 0) << ",0," << (k < 5 ? "rock" : "sand")
          << "\n";
    return R"(
set materials = rock, sand
set measurement regions = left
set stages = left, rest
subsection region left
  set centre = 3e-3, 0
  set radius = 3.5e-3
end
subsection simulation
  set gravity = 0, 0
  set local damping = 0
end
subsection material rock
  set normal stiffness = 1e6
  set friction = 0.5
end
subsection material sand
  set normal stiffness = 1e6
  set friction = 0.5
end
subsection particles
  set source = file
  set file = row.csv
end
subsection stage left
)" +
           with_entries(R"(  set install bonds = true
  set bond materials = rock
  set bond region = left
  set bond model = parallel
  set bond effective modulus = 1e8
  set bond tensile strength = 1e5
  set bond cohesion = 1e5
  set duration = 1e-3
)",
                        left) +
           R"(end
subsection stage rest
)" +
           with_entries(R"(  set install bonds = true
  set bond materials = rock
  set bond model = contact
  set contact bond normal strength = 10
  set contact bond shear strength = 10
  set maximum steps = 10
)",
                        rest) +
           R"(end
subsection run
  set output directory = )" +
           dir.string() + R"(
  set history interval = 10
  set progress interval = 0
end
)";
  }
} // namespace

// Bonds installed by a stage of the generic study (PFC's contact method bond
// at a chosen point), restricted to a material and a region: of the row of
// touching discs, stage 'left' bonds the three rock pairs inside the region
// (1-2, 2-3, 3-4), stage 'rest' the one rock pair left (4-5: the pairs with
// an intact bond keep it, 1-2 has broken and moved apart); rock-sand and sand
// pairs get none. Disc 1, moving off at 1 m/s, breaks its bond in tension
// (the bond, of 1e8 N/m, breaks at pb_ten A = 1e5 Pa x 2e-3 m^2 = 200 N,
// storing 2e-4 J; the pull brings 0.5 (m / 2) v^2 = 2e-3 J) and nothing else
// breaks.
// The crack file, the history and the summary count the same crack.
TEST(GenericStudy, StagesInstallBondsByMaterialAndRegion)
{
  const auto dir = fresh_dir("generic_bonds");
  std::ofstream(dir / "bonds.prm") << bonding_deck(dir);
  ASSERT_EQ(studies::run_deck((dir / "bonds.prm").string()), 0);
  const auto summary = read(dir / "summary.json");
  EXPECT_EQ(values(summary, "bonds installed"), (std::vector<double>{3, 1})) << summary;
  EXPECT_EQ(values(summary, "intact bonds").at(0), 3.0); // 2-3, 3-4 and 4-5
  EXPECT_EQ(values(summary, "tension cracks").at(0), 1.0);
  EXPECT_EQ(values(summary, "shear cracks").at(0), 0.0);
  std::vector<std::string> cracks;
  std::ifstream            in(dir / "cracks.csv");
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#')
      cracks.push_back(line);
  ASSERT_EQ(cracks.size(), 2u); // the header and one crack
  EXPECT_NE(cracks[1].find(",tension,parallel,1,2,"), std::string::npos) << cracks[1];
  const auto rows = all_rows(dir / "history.csv");
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front().at("intact bonds [-]"), 0.0); // the row before the first stage
  std::size_t end_1 = 0;
  while (end_1 + 1 < rows.size() && rows[end_1 + 1].at("stage [-]") == 1)
    ++end_1;
  EXPECT_EQ(rows[end_1].at("stage [-]"), 1.0);
  EXPECT_EQ(rows[end_1].at("intact bonds [-]"), 2.0); // 2-3 and 3-4
  EXPECT_EQ(rows[end_1].at("tension cracks [-]"), 1.0);
  EXPECT_EQ(rows.back().at("intact bonds [-]"), 3.0);
  EXPECT_EQ(rows.back().at("tension cracks [-]"), 1.0);
  EXPECT_NE(read(dir / "cracks.vtp").find("NumberOfLines=\"1\""), std::string::npos);

  // Without the material filter the second stage also bonds 5-6, 6-7 and 7-8.
  const auto all = fresh_dir("generic_bonds_all");
  std::ofstream(all / "bonds.prm") << bonding_deck(all, "", "  set bond materials =\n");
  ASSERT_EQ(studies::run_deck((all / "bonds.prm").string()), 0);
  EXPECT_EQ(values(read(all / "summary.json"), "bonds installed"), (std::vector<double>{3, 4}));
}

// A stage's bond entries are checked: an unknown region or material, and a
// parallel bond without a stiffness, are refused naming the stage's section
// and key.
TEST(GenericStudy, BadStageBondsNameTheKey)
{
  // The entries of `replace` are added to stage 'left'.
  auto error_of = [](const std::string &name, const std::map<std::string, std::string> &replace) {
    const auto  dir = fresh_dir(name);
    std::string left;
    for (const auto &[key, value] : replace)
      left += "  set " + key + " = " + value + "\n";
    std::ofstream(dir / "bad.prm") << bonding_deck(dir, left);
    try
      {
        studies::run_deck((dir / "bad.prm").string());
      }
    catch (const studies::DeckError &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  expect_deck_errors(
      error_of, "generic_bonds_bad",
      {{{{"bond region", "right"}}, "bond region", "the name of a region of the deck ('left')"},
       {{{"bond materials", "rock, clay"}}, "bond materials", "names of materials"},
       {{{"bond effective modulus", "0"}}, "bond effective modulus", "a positive modulus"}},
      "stage left", "bad.prm");
}
