// The calibration of a slope's soil: biaxial tests of its discs and contacts
// over a list of contact frictions (a sweep of the biaxial study), their
// macro-properties tabulated, so that the slope can take the micro-parameters
// of a row and the continuum methods the strength of the same row.
#pragma once

#include <dem/core/material.h>
#include <dem/generate/random_packing.h>
#include <studies/deck/deck.h>

#include <cstdint>
#include <string>
#include <vector>

namespace studies::slope
{
  struct CalibrationSettings
  {
    std::vector<double>     frictions;             ///< contact frictions, one row each
    std::vector<double>     pressures;             ///< confining pressures of each row's tests [Pa]
    dem::RadiusDistribution radii;                 ///< the slope's discs
    double                  width = 0, height = 0; ///< of the specimen [m]
    double                  porosity          = 0.16;
    double                  axial_strain_rate = 1e-3; ///< [1/s]
    double                  axial_strain      = 0.1;
    std::uint64_t           seed              = 1;
  };

  /// One row of the calibration table: the biaxial tests at one friction.
  struct CalibrationRow
  {
    double friction = 0;
    /// Mohr-Coulomb fits of the peak and critical states over the pressures.
    double peak_angle = 0, peak_cohesion = 0, critical_angle = 0, critical_cohesion = 0; // [deg], [Pa]
    /// Means over the tests: E50 [Pa], Poisson's ratio, the peak friction angle
    /// with no cohesion [deg].
    double e50 = 0, poisson = 0, mean_peak_angle = 0;
  };

  /// A row's fits and moduli as JSON members (no braces): peak and critical
  /// state friction angles and cohesions, E50, Poisson's ratio.
  std::string calibration_row_json(const CalibrationRow &r);

  /**
   * Biaxial tests of the slope's soil, one deck per friction
   * (`folder`/row_K/biaxial.prm): the material `soil` at that contact
   * friction, its rolling friction scaled by the same ratio (as the strength
   * reduction scales both), frictionless platens and side walls of its
   * stiffness, the model's contact law and local damping, no gravity; run,
   * and their table read back. Throws std::runtime_error where a test fails
   * or a summary lacks a value, naming the file.
   */
  std::vector<CalibrationRow> calibrate(const std::string &folder, const std::string &contact_law,
                                        double local_damping, const dem::Material &soil,
                                        const CalibrationSettings &settings);

  /// Declare 'calibration pressures' (empty: a quarter, a half and one of the
  /// vertical stress at half `height_of`, "the slope's height" say),
  /// 'calibration width', 'calibration inertial number' and 'calibration
  /// axial strain' in the current section.
  void declare_calibration_entries(Deck &deck, const std::string &height_of);

  /// Read them (no frictions yet): tests of the discs `radii` (mean diameter
  /// `diameter`, density `density`) distributed at `porosity` from `seed`;
  /// `half` is the vertical stress at half the height of the default
  /// pressures [Pa]. Fewer than two pressures fail naming the key.
  CalibrationSettings read_calibration_entries(const Deck &deck, const dem::RadiusDistribution &radii,
                                               double diameter, double porosity, std::uint64_t seed,
                                               double density, double half);

  /// The table of a calibration run into `folder` before, for these frictions.
  std::vector<CalibrationRow> read_calibration(const std::string         &folder,
                                               const std::vector<double> &frictions);

  /**
   * A DEM factor of safety on the contact friction as a factor on the
   * continuum's tan(phi'): tan(phi(mu)) / tan(phi(mu / factor)), phi(mu)
   * the peak Mohr-Coulomb friction angle of the table, linear between its
   * rows. NaN where mu / factor or mu lies outside the table's frictions.
   */
  double continuum_factor(const std::vector<CalibrationRow> &table, double friction, double factor);
} // namespace studies::slope
