// A stage's base motion (a shaking table from an acceleration record): the
// walls follow the record, and a block on the shaken base slides as Newmark's
// rigid block does.
#include <dem/walls/ground_motion.h>
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>

namespace fs = std::filesystem;
using namespace study_test;

namespace
{
  constexpr double g = 9.81, mu = 0.2;
  constexpr double pulse = 0.5; // a half sine of 0.5 s
  constexpr double omega = M_PI / pulse;

  /// A record of the half sine a(t) = A sin(omega t), 0 <= t <= pulse [m/s^2].
  void write_pulse(const fs::path &file, const double amplitude)
  {
    std::ofstream out(file);
    out << "# a half-sine pulse\ntime_s,acceleration_ms2\n";
    for (int k = 0; k <= 1000; ++k)
      {
        const double t = pulse * k / 1000.0;
        out << t << "," << amplitude * std::sin(omega * t) << "\n";
      }
  }

  /// A disc that cannot roll (a rigid block) resting on a long table wall
  /// under gravity, then the table shaken by the record `record`.
  std::string block_deck(const fs::path &dir, const std::string &record, const std::string &extra)
  {
    std::ofstream(dir / "block.csv") << "x,y,radius\n0,0.01,0.01\n";
    return R"(
set dimension = 2
set materials = block, table
set walls = table
set stages = settle, shake
subsection simulation
  set gravity = 0, -9.81
  set local damping = 0
  set time step = 2e-5
end
subsection material block
  set density = 2000
  set normal stiffness = 1e7
  set shear stiffness = 1e7
  set friction = 0.2
  set normal damping ratio = 0.7
end
subsection material table
  set normal stiffness = 1e7
  set shear stiffness = 1e7
  set friction = 0.2
  set normal damping ratio = 0.7
end
subsection wall table
  set type = segment
  set points = -1, 0; 1, 0
  set material = table
end
subsection particles
  set source = file
  set file = block.csv
  set material = block
  set fix spin = true
end
subsection stage settle
  set duration = 0.1
end
subsection stage shake
  set base motion walls = table
  set base motion file = )" +
           record + R"(
  set base motion unit = m/s^2
  set base motion baseline = none
)" + extra +
           R"(
end
subsection run
  set output directory = )" +
           dir.string() + R"(
  set history interval = 50
  set trajectory ids = 1
  set trajectory interval = 50
  set progress interval = 0
end
)";
  }

  struct Slide
  {
    double table_travel = 0; ///< of the table during the shaking [m]
    double block_travel = 0; ///< of the block [m]
  };

  /// Shake the block with a half sine of amplitude `amplitude` for `duration` seconds.
  Slide shake(const std::string &name, const double amplitude, const double duration)
  {
    const fs::path dir = fresh_dir(name);
    write_pulse(dir / "pulse.csv", amplitude);
    std::ofstream(dir / "deck.prm") << block_deck(dir, "pulse.csv",
                                                  "  set duration = " + std::to_string(duration));
    EXPECT_EQ(studies::run_deck((dir / "deck.prm").string()), 0);
    const auto rows  = all_rows(dir / "history.csv");
    const auto track = all_rows(dir / "trajectories.csv");
    Slide      s;
    double     start_table = 0, start_block = 0;
    for (const auto &r : rows)
      if (r.at("stage [-]") == 1)
        start_table = r.at("table displacement x [m]");
    for (const auto &r : track)
      if (r.at("time [s]") <= 0.1 + 1e-9)
        start_block = r.at("x [m]");
    s.table_travel = rows.back().at("table displacement x [m]") - start_table;
    s.block_travel = track.back().at("x [m]") - start_block;
    return s;
  }

  /// How far the table travels in `duration` (> pulse) under the half sine: its
  /// velocity (A/omega)(1 - cos omega t) integrated, then 2 A/omega after the pulse.
  double table_travel(const double amplitude, const double duration)
  {
    return amplitude / omega * (pulse + 2 * (duration - pulse));
  }

  /// Newmark's (1965) sliding block under the half sine A sin(omega t) with
  /// A > mu g: the block slides from sin(omega t1) = mu g / A, relative velocity
  /// u' = (A/omega)(cos omega t1 - cos omega t) - mu g (t - t1) during the pulse,
  /// then decelerates at mu g until it sticks; the relative displacement.
  double newmark_displacement(const double amplitude)
  {
    const double a = mu * g, t1 = std::asin(a / amplitude) / omega, T = pulse - t1;
    const double c1 = std::cos(omega * t1), s1 = std::sin(omega * t1);
    const double velocity = amplitude / omega * (c1 + 1) - a * T; // at the end of the pulse
    const double during   = amplitude / omega * c1 * T + amplitude / (omega * omega) * s1 - a * T * T / 2;
    EXPECT_GT(velocity, 0); // (these amplitudes slide past the end of the pulse)
    return during + velocity * velocity / (2 * a);
  }
} // namespace

// A base acceleration twice mu g: the block lags the table by Newmark's
// displacement, within 5 %; below mu g it does not slide.
TEST(BaseMotion, BlockOnAShakenTableSlidesByNewmarksDisplacement)
{
  const double strong = 2 * mu * g;
  const Slide  slide  = shake("base_motion_strong", strong, 0.8);
  // The table travels as the record says (the record's velocity integrated).
  EXPECT_NEAR(slide.table_travel, table_travel(strong, 0.8), 1e-3 * slide.table_travel);
  const double expected = newmark_displacement(strong); // 0.1356 m
  EXPECT_NEAR(expected, 0.1356, 1e-3);
  EXPECT_NEAR(slide.table_travel - slide.block_travel, expected,
              0.01 * expected); // (5 % is the acceptance criterion)
  std::cout << "sliding block: " << slide.table_travel - slide.block_travel << " m, Newmark " << expected
            << " m\n";

  const double weak  = 0.9 * mu * g;
  const Slide  still = shake("base_motion_weak", weak, 0.6);
  EXPECT_NEAR(still.table_travel, table_travel(weak, 0.6), 1e-3 * still.table_travel);
  EXPECT_LT(std::abs(still.table_travel - still.block_travel), 1e-3 * expected);
}

// The table's velocity at each half step is the record's, and its change over
// a step is the record's acceleration averaged over that step: the applied
// base acceleration is the scaled, corrected record (to 1e-6 of its peak).
TEST(BaseMotion, TableFollowsTheScaledCorrectedRecord)
{
  const fs::path    dir    = fresh_dir("base_motion_record");
  const std::string record = DEMFEM_SOURCE_DIR "/studies/data/ground_motions/elcentro_1940_ns.csv";
  std::ofstream(dir / "deck.prm") << block_deck(dir, record,
                                                "  set base motion peak = 3\n  set duration = 0.5");
  // the record in g, scaled to 0.3 g, corrected
  {
    std::string deck = read(dir / "deck.prm");
    deck.replace(deck.find("unit = m/s^2"), 12, "unit = g");
    deck.replace(deck.find("peak = 3"), 8, "peak = 0.3");
    deck.replace(deck.find("baseline = none"), 15, "baseline = linear");
    deck.replace(deck.find("set history interval = 50"), 25, "set history interval = 1");
    std::ofstream(dir / "deck.prm") << deck;
  }
  ASSERT_EQ(studies::run_deck((dir / "deck.prm").string()), 0);
  const dem::GroundMotion motion(dem::read_acceleration_record(record, "g"), 0.3 * dem::standard_gravity);
  const auto              rows  = all_rows(dir / "history.csv");
  double                  start = 0, previous = 0, worst_velocity = 0, worst_acceleration = 0, dt = 0;
  bool                    begun = false;
  std::size_t             n     = 0;
  for (std::size_t k = 1; k < rows.size(); ++k)
    {
      if (rows[k].at("stage [-]") != 2 || !(rows[k].at("time [s]") > rows[k - 1].at("time [s]")))
        continue;
      if (!begun)
        {
          start = rows[k - 1].at("time [s]");
          dt    = rows[k].at("time step [s]");
          begun = true;
        }
      // the table moved from the last row to this one at v(t - dt / 2)
      const double t = motion.start_time() + rows[k].at("time [s]") - start; // the record's time
      const double v = (rows[k].at("table displacement x [m]") - rows[k - 1].at("table displacement x [m]")) /
                       dt;
      worst_velocity = std::max(worst_velocity, std::abs(v - motion.velocity(t - dt / 2)));
      if (n > 0)
        {
          // (1/dt) integral of a over [t - 3/2 dt, t - dt/2] = (v(t - dt/2) - v(t - 3/2 dt)) / dt
          const double mean_a = (motion.velocity(t - dt / 2) - motion.velocity(t - 1.5 * dt)) / dt;
          worst_acceleration  = std::max(worst_acceleration, std::abs((v - previous) / dt - mean_a));
        }
      previous = v;
      ++n;
    }
  EXPECT_GT(n, 20000u); // 0.5 s of the record, 25 of its samples
  EXPECT_LT(worst_velocity, 1e-9);
  EXPECT_LT(worst_acceleration, 1e-6 * motion.peak_acceleration());
}

// A harmonic sweep of 5 Hz for 1 s (amplitude 1 m/s^2), corrected: the table
// shakes (farther than the sine's own amplitude A / w^2) and ends where it
// started.
TEST(BaseMotion, SweepShakesTheTableAndBringsItBack)
{
  const fs::path dir  = fresh_dir("base_motion_sweep");
  std::string    deck = block_deck(dir, "", "  set base motion sweep = 5, 5, 1\n  set base motion peak = 1");
  deck.replace(deck.find("  set base motion file = \n"), 26, "");
  deck.replace(deck.find("baseline = none"), 15, "baseline = linear");
  std::ofstream(dir / "deck.prm") << deck;
  ASSERT_EQ(studies::run_deck((dir / "deck.prm").string()), 0);
  const double w       = 2 * M_PI * 5;
  double       largest = 0, start = 0, end = 0;
  for (const auto &r : all_rows(dir / "history.csv"))
    {
      const double u = r.at("table displacement x [m]");
      if (r.at("stage [-]") == 1)
        start = u;
      else
        largest = std::max(largest, std::abs(u - start));
      end = u;
    }
  EXPECT_GT(largest, 1 / (w * w));
  EXPECT_LT(std::abs(end - start), 1e-3 * largest);
}

// Bad base motions stop the deck with the section and the key.
TEST(BaseMotion, BadBaseMotionNamesTheKey)
{
  const fs::path dir = fresh_dir("base_motion_bad");
  std::ofstream(dir / "back.csv") << "time,a\n0,0\n0.2,1\n0.1,0\n";
  struct Case
  {
    std::string extra, key, expected;
  };
  const std::vector<Case> cases = {
      {"  set base motion file = back.csv", "base motion file", "line 4: the time 0.1 does not increase"},
      {"  set base motion file = missing.csv", "base motion file", "cannot be read"},
      {"  set base motion file = back.csv\n  set base motion column = a_ew", "base motion file",
       "no column named 'a_ew'"},
      {"  set base motion file = back.csv\n  set base motion walls = plinth", "base motion walls",
       "names of walls"},
      {"  set base motion file = back.csv\n  set base motion walls =", "base motion walls",
       "the walls that the base motion"},
      {"  set base motion peak = 0.3\n  set base motion walls =", "base motion walls",
       "the walls that the base motion"},
      {"  set base motion file = back.csv\n  set wall velocities = table: 1, 0", "base motion walls",
       "do not also drive"},
      {"  set base motion file = back.csv\n  set base motion sweep = 1, 2, 3", "base motion file",
       "one of the two"},
      {"  set base motion sweep = 1, 2", "base motion sweep", "'f0, f1, duration'"},
      {"  set base motion sweep = 1, 2, 3", "base motion peak", "the amplitude of the sweep"},
  };
  for (const auto &c : cases)
    {
      SCOPED_TRACE(c.extra);
      std::string deck = block_deck(dir, "", c.extra);
      deck.replace(deck.find("  set base motion file = \n"), 26, "");
      if (c.extra.find("set base motion walls") != std::string::npos) // the case's walls replace the table
        deck.replace(deck.find("  set base motion walls = table\n"), 32, "");
      std::ofstream(dir / "deck.prm") << deck;
      const std::string what = deck_file_error(dir / "deck.prm");
      EXPECT_NE(what.find("section 'stage shake'"), std::string::npos) << what;
      EXPECT_NE(what.find("key '" + c.key + "'"), std::string::npos) << what;
      EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    }
}
