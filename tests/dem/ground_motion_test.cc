// The base motion of a shaken model: a record read, scaled, integrated exactly
// and baseline corrected so that the base ends at rest where it started.
#include <dem/walls/ground_motion.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace
{
  const std::string el_centro = DEMFEM_SOURCE_DIR "/studies/data/ground_motions/elcentro_1940_ns.csv";

  /// A CSV file with `text` in a folder of this process.
  std::string record_file(const std::string &name, const std::string &text)
  {
    const fs::path dir = fs::temp_directory_path() /
                         ("demfem_ground_motion_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }

  /// The message of the error that reading `file` throws, or "".
  std::string error_of(const std::string &file, const std::string &column = "")
  {
    try
      {
        dem::read_acceleration_record(file, "g", column);
      }
    catch (const std::exception &e)
      {
        return e.what();
      }
    return "";
  }

  double largest_abs(const std::vector<double> &v)
  {
    double m = 0;
    for (const double x : v)
      m = std::max(m, std::abs(x));
    return m;
  }
} // namespace

// Uncorrected, a constant and a linearly growing acceleration integrate to
// their closed forms, between the samples too.
TEST(GroundMotion, IntegratesPiecewiseLinearAccelerationExactly)
{
  const dem::GroundMotion constant({{0, 0.5, 2.0}, {3, 3, 3}}, 0, dem::GroundMotion::Baseline::none);
  for (const double t : {0.0, 0.2, 0.5, 1.3, 2.0})
    {
      EXPECT_NEAR(constant.velocity(t), 3 * t, 1e-14);
      EXPECT_NEAR(constant.displacement(t), 1.5 * t * t, 1e-14);
    }
  // a = 2 t: v = t^2, u = t^3 / 3 (samples at uneven times)
  const dem::GroundMotion ramp({{1, 1.1, 1.7, 3}, {2, 2.2, 3.4, 6}}, 0, dem::GroundMotion::Baseline::none);
  for (const double t : {1.0, 1.05, 1.4, 2.9, 3.0})
    {
      EXPECT_NEAR(ramp.acceleration(t), 2 * t, 1e-13);
      EXPECT_NEAR(ramp.velocity(t), t * t - 1, 1e-13);
      EXPECT_NEAR(ramp.displacement(t), (t * t * t - 1) / 3 - (t - 1), 1e-13);
    }
  // at rest before the record; after it, no acceleration and the end velocity
  EXPECT_EQ(ramp.velocity(0.5), 0);
  EXPECT_EQ(ramp.acceleration(3.5), 0);
  EXPECT_NEAR(ramp.velocity(4), 8, 1e-13);
  EXPECT_NEAR(ramp.displacement(4), 26.0 / 3 - 2 + 8, 1e-12);
}

// The El Centro record of the project (the copy of shared/data), scaled to
// 0.3 g: the peak is the target, and with the correction the base ends at rest
// where it started, while the record alone ends 11 % of its largest
// displacement away.
TEST(GroundMotion, ElCentroScaledAndCorrectedEndsAtRestWhereItStarted)
{
  const auto record = dem::read_acceleration_record(el_centro, "g");
  ASSERT_EQ(record.time.size(), 1560u);
  EXPECT_NEAR(largest_abs(record.acceleration), 0.31882 * dem::standard_gravity, 1e-12);
  EXPECT_DOUBLE_EQ(record.time.back(), 31.18);

  const double            pga = 0.3 * dem::standard_gravity;
  const dem::GroundMotion motion(record, pga);
  EXPECT_NEAR(motion.peak_acceleration(), pga, 1e-12 * pga);
  EXPECT_NEAR(motion.scale(), 0.3 / 0.31882, 1e-12);

  const double v_peak = largest_abs(motion.velocities()), u_peak = largest_abs(motion.displacements());
  EXPECT_GT(v_peak, 0.3);
  EXPECT_GT(u_peak, 0.15);
  // the criterion: within 1 % of the peak of zero; the closed-form correction gives round-off
  EXPECT_LT(std::abs(motion.velocity(motion.end_time())), 1e-10 * v_peak);
  EXPECT_LT(std::abs(motion.displacement(motion.end_time())), 1e-10 * u_peak);
  EXPECT_LT(std::abs(motion.displacement(motion.end_time() + 10)), 1e-10 * u_peak);
  EXPECT_GT(std::abs(motion.uncorrected_end_displacement()), 0.1 * u_peak);

  // The correction is small: below 1e-4 of the peak acceleration.
  EXPECT_LT(motion.correction_peak(), 1e-4 * pga);
  EXPECT_GT(motion.correction_peak(), 0);
  // At each sample the acceleration is the scaled record less the linear baseline.
  const dem::GroundMotion plain(record, pga, dem::GroundMotion::Baseline::none);
  for (std::size_t k = 0; k < record.time.size(); ++k)
    {
      EXPECT_NEAR(plain.acceleration(record.time[k]), record.acceleration[k] * motion.scale(), 1e-12 * pga);
      EXPECT_NEAR(motion.acceleration(record.time[k]), plain.acceleration(record.time[k]),
                  1.0001 * motion.correction_peak());
    }
}

// What a wall moved with the base's velocity at half steps sees: the velocity
// differenced over a time step equals the corrected record's acceleration at
// the whole step to 1e-6 of the peak.
TEST(GroundMotion, VelocityDifferencedOverAStepIsTheAccelerationOfTheRecord)
{
  const dem::GroundMotion motion(dem::read_acceleration_record(el_centro, "g"), 0.2 * dem::standard_gravity);
  const double            dt    = 1e-4;
  double                  worst = 0;
  // steps that stay inside one sample interval (where the acceleration is linear)
  for (std::size_t k = 0; k + 1 < motion.times().size(); k += 7)
    {
      const double t = motion.times()[k] + 0.013;
      worst = std::max(worst, std::abs((motion.velocity(t + dt / 2) - motion.velocity(t - dt / 2)) / dt -
                                       motion.acceleration(t)));
      EXPECT_NEAR((motion.displacement(t + dt) - motion.displacement(t - dt)) / (2 * dt), motion.velocity(t),
                  1e-6 * largest_abs(motion.velocities()));
    }
  EXPECT_LT(worst, 1e-6 * motion.peak_acceleration());
}

// A harmonic input of 6 cycles, uncorrected: v = (A/w)(1 - cos wt) ends at
// rest and u = (A/w)(t - sin(wt)/w) drifts to A T / w. Sampled 40 times a
// period (h = T / 240), the record is the sine's linear interpolant, whose
// integral at the samples is the trapezoid sum (A h / 2) cot(w h / 2) (1 - cos wt)
// exactly: 1 - (wh)^2 / 12 = 0.2 % below the sine's. A sweep from 1 to 5 Hz over
// 4 s makes (1 + 5)/2 x 4 = 12 cycles: 24 sign changes.
TEST(GroundMotion, SineSweepIsTheHarmonicOrTheChirp)
{
  const double            peak = 2.0, f = 2.0, T = 3.0, w = 2 * M_PI * f, h = T / 240;
  const dem::GroundMotion harmonic(dem::sine_sweep(f, f, T), peak, dem::GroundMotion::Baseline::none);
  ASSERT_EQ(harmonic.times().size(), 241u);
  EXPECT_NEAR(harmonic.peak_acceleration(), peak, 1e-12);
  for (const int k : {24, 88, 236})
    {
      const double t = harmonic.times()[static_cast<std::size_t>(k)];
      EXPECT_NEAR(harmonic.velocity(t), peak * h / 2 / std::tan(w * h / 2) * (1 - std::cos(w * t)),
                  1e-12 * peak / w);
      EXPECT_NEAR(harmonic.displacement(t), peak / w * (t - std::sin(w * t) / w), 5e-3 * peak * T / w);
    }
  EXPECT_LT(std::abs(harmonic.uncorrected_end_velocity()), 1e-12 * peak / w);
  EXPECT_NEAR(harmonic.uncorrected_end_displacement(), peak * T / w, 5e-3 * peak * T / w);
  // corrected, the base ends at rest where it started
  const dem::GroundMotion corrected(dem::sine_sweep(f, f, T), peak);
  EXPECT_LT(std::abs(corrected.displacement(T)), 1e-12);

  const auto  chirp   = dem::sine_sweep(1.0, 5.0, 4.0);
  std::size_t changes = 0;
  for (std::size_t k = 1; k < chirp.acceleration.size(); ++k)
    changes += (chirp.acceleration[k] > 0) != (chirp.acceleration[k - 1] > 0);
  EXPECT_NEAR(static_cast<double>(changes), 24.0, 1.0);
  EXPECT_THROW(dem::sine_sweep(0, 1, 1), std::invalid_argument);
  EXPECT_THROW(dem::sine_sweep(1, 1, -1), std::invalid_argument);
}

TEST(GroundMotion, ColumnsAndUnitsAreChosenByName)
{
  const auto file = record_file("two.csv", "  # a record\ntime,a_ns,a_ew\n0,0.1,1\n0.5,0.2,2\n1,0.1,3\n");
  const auto ns   = dem::read_acceleration_record(file, "g");
  const auto ew   = dem::read_acceleration_record(file, "m/s^2", "a_ew");
  EXPECT_EQ(ns.time, (std::vector<double>{0, 0.5, 1}));
  EXPECT_DOUBLE_EQ(ns.acceleration[1], 0.2 * dem::standard_gravity);
  EXPECT_EQ(ew.acceleration, (std::vector<double>{1, 2, 3}));
  // no header: the columns are numbers from the first line on
  EXPECT_EQ(dem::read_acceleration_record(record_file("plain.csv", "0, 1\n1, 2\n"), "m/s^2").time.size(), 2u);
}

// A bad record stops with the file, the line and what is wrong.
TEST(GroundMotion, BadRecordsNameTheFileAndTheLine)
{
  struct Case
  {
    std::string name, text, column, expected;
  };
  const std::vector<Case> cases = {
      {"back.csv", "time,a\n0,0.1\n0.02,0.2\n0.01,0.3\n", "", "line 4: the time 0.01 does not increase"},
      {"same.csv", "time,a\n0,0.1\n0,0.2\n", "", "line 3: the time 0 does not increase"},
      {"short.csv", "time,a\n0,0.1\n0.02\n", "", "line 3: expected 2 cells"},
      {"nan.csv", "time,a\n0,0.1\n0.02,nan\n", "", "line 3: the acceleration 'nan' is not a finite number"},
      {"text.csv", "time,a\n0,0.1\n0.0x2,1\n", "", "line 3: the time '0.0x2' is not a finite number"},
      {"column.csv", "time,a_ns\n0,0.1\n1,0.2\n", "a_ew", "line 1: no column named 'a_ew'"},
      {"time.csv", "time,a_ns\n0,0.1\n1,0.2\n", "time", "line 1: 'time' is the time column"},
      {"first.csv", "0.0x2,1\n0.1,2\n0.2,3\n", "", "line 1: the time '0.0x2' is not a finite number"},
      {"one.csv", "# only one\ntime,a\n0,0.1\n", "", "expected at least two samples"},
      {"empty.csv", "", "", "expected at least two samples"},
  };
  for (const auto &c : cases)
    {
      SCOPED_TRACE(c.name);
      const auto file = record_file(c.name, c.text);
      const auto what = error_of(file, c.column);
      EXPECT_NE(what.find(file), std::string::npos) << what;
      EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    }
  EXPECT_NE(error_of("/nonexistent/record.csv").find("/nonexistent/record.csv"), std::string::npos);
  EXPECT_THROW(dem::read_acceleration_record(el_centro, "gal"), std::invalid_argument);
  EXPECT_THROW(dem::GroundMotion({{0, 1}, {0, 0}}, 1.0), std::invalid_argument); // zeros to a peak
  EXPECT_THROW(dem::GroundMotion({{0, 1}, {1, 1}}, -1.0), std::invalid_argument);
}
