// The motion of a shaken base: an acceleration record read from CSV, scaled to
// a target peak, integrated exactly to velocity and displacement, and baseline
// corrected so that the base ends at rest where it started.
#pragma once

#include <string>
#include <vector>

namespace dem
{
  /// Standard gravity [m/s^2], the unit 'g' of acceleration records.
  inline constexpr double standard_gravity = 9.80665;

  /// An acceleration record: increasing times [s] and accelerations [m/s^2].
  struct AccelerationRecord
  {
    std::vector<double> time;
    std::vector<double> acceleration;
  };

  /**
   * Read an acceleration record from a CSV file. Lines starting with '#'
   * (after blanks) are comments; the first other line is a header if none of
   * its cells is a number.
   * Time is the first column; the acceleration is the column named `column`
   * in the header, or the second column when `column` is empty. `unit` is "g"
   * (multiplied by standard_gravity) or "m/s^2". Throws std::runtime_error
   * naming the file and the line (or the missing column): a row with too few
   * cells, a cell that is not a finite number, a time that does not increase,
   * fewer than two samples.
   */
  AccelerationRecord read_acceleration_record(const std::string &file, const std::string &unit,
                                              const std::string &column = "");

  /**
   * A sine sweep of unit amplitude, a(t) = sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T)))
   * for 0 <= t <= T: its frequency grows linearly from f0 to f1 [Hz] (f0 = f1: a
   * harmonic input), the input of a transfer function or of a resonance test.
   * Sampled `samples_per_period` times per period of the larger frequency;
   * GroundMotion scales it to a peak. Throws std::invalid_argument for a
   * frequency or duration that is not positive and finite.
   */
  AccelerationRecord sine_sweep(double f0, double f1, double duration, int samples_per_period = 40);

  /**
   * A base motion from an acceleration record. The samples are scaled so that
   * the largest |a| is the target peak, and corrected by a baseline linear in
   * time, a_c(t) = a(t) - c0 - c1 (t - t0), with c0 and c1 chosen so that the
   * base velocity and displacement are zero at the end of the record (the two
   * conditions v(T) = 0 and u(T) = 0 fix them in closed form). The corrected
   * acceleration is linear between samples; velocity and displacement are its
   * exact integrals (piecewise quadratic and cubic), zero at the start. Before
   * the record the base is at rest; after it the acceleration is zero and the
   * base keeps its end velocity (zero when corrected). This is the simplest of the
   * baseline corrections of strong-motion processing (Boore and Bommer 2005,
   * Soil Dyn. Earthq. Eng. 25, review them): a polynomial removed from the
   * acceleration, of the lowest degree that brings both v and u back to zero.
   */
  class GroundMotion
  {
  public:
    enum class Baseline
    {
      none,  ///< the record as it is (the base may end moving, or displaced)
      linear ///< the linear correction above (the default)
    };

    /// `peak` [m/s^2] > 0: the largest |a| of the scaled record; 0: unscaled.
    GroundMotion(const AccelerationRecord &record, double peak, Baseline baseline = Baseline::linear);

    double acceleration(double t) const; ///< [m/s^2]
    double velocity(double t) const;     ///< [m/s]
    double displacement(double t) const; ///< [m]

    double start_time() const { return time_.front(); }
    double end_time() const { return time_.back(); }
    /// Scaled record / recorded record.
    double scale() const { return scale_; }
    /// The largest |a| of the scaled record before the correction [m/s^2].
    double peak_acceleration() const { return peak_; }
    /// The largest |c0 + c1 (t - t0)| over the record: the size of the correction [m/s^2].
    double correction_peak() const;
    /// Velocity and displacement the scaled record would end with uncorrected.
    double uncorrected_end_velocity() const { return uncorrected_end_velocity_; }
    double uncorrected_end_displacement() const { return uncorrected_end_displacement_; }

    /// The corrected samples (times and accelerations, velocities and
    /// displacements at the samples).
    const std::vector<double> &times() const { return time_; }
    const std::vector<double> &accelerations() const { return acceleration_; }
    const std::vector<double> &velocities() const { return velocity_; }
    const std::vector<double> &displacements() const { return displacement_; }

  private:
    /// The interval [k, k+1] holding t and the time into it; k < 0 before the start.
    std::ptrdiff_t interval(double t, double &tau) const;
    /// Velocities and displacements at the samples from the accelerations.
    void integrate();

    std::vector<double> time_, acceleration_, velocity_, displacement_;
    double              scale_ = 1, peak_ = 0, c0_ = 0, c1_ = 0;
    double              uncorrected_end_velocity_ = 0, uncorrected_end_displacement_ = 0;
  };
} // namespace dem
