// The macro results of a biaxial or triaxial compression test, from its curves.
#pragma once

#include <limits>
#include <vector>

namespace studies::compression
{
  /// The curves of one test from the start of shearing, compression positive:
  /// axial strain, the mean lateral strain, the volumetric strain (dilation
  /// negative), the axial stress and the mean lateral stress [Pa].
  struct Curves
  {
    std::vector<double> axial_strain, lateral_strain, volumetric_strain;
    std::vector<double> axial_stress, lateral_stress;
  };

  /// What a calibration reads off one test's curves (angles in degrees).
  struct TestResults
  {
    double peak_deviator        = 0; ///< max (sigma_a - sigma_l) [Pa]
    double axial_strain_at_peak = 0;
    /// asin((sigma_a - sigma_l) / (sigma_a + sigma_l)) at the peak (no cohesion).
    double peak_friction_angle = 0;
    double peak_axial_stress = 0, peak_lateral_stress = 0; ///< [Pa] at the peak
    /// The same from the mean stresses over the last `critical_share` of the
    /// axial strain.
    double critical_deviator       = 0;
    double critical_friction_angle = 0;
    double critical_axial_stress = 0, critical_lateral_stress = 0; ///< [Pa]
    /// Secant modulus from the start to half the peak deviator: (q50 - q0) /
    /// (eps_50 - eps_0); Poisson's ratio there, -(d lateral) / (d axial).
    double secant_modulus_50 = 0;
    double poisson_ratio_50  = 0;
    /// Secant modulus of the deviator at the modulus strain: (q(eps_0 + e) -
    /// q0) / e (NaN when the test does not reach it).
    double secant_modulus_at_strain = 0;
    /// From the steepest dilation, the least slope s = d eps_v / d eps_a over
    /// windows of `window` axial strain: sin psi = -s / (2 - s) (negative while
    /// the specimen contracts throughout).
    double dilatancy_angle         = 0;
    double final_volumetric_strain = 0;
    /// Largest contraction (the largest volumetric strain) on the way.
    double largest_volumetric_strain = 0;
  };

  /// Read the results off `c` (at least two rows, axial strain increasing).
  /// `critical_share`: the last share of the axial strain whose mean stresses
  /// give the critical state; `window`: the axial strain of the dilatancy
  /// slope's windows; `modulus_strain`: the axial strain of the secant
  /// modulus. Throws std::invalid_argument on too few rows.
  TestResults analyse(const Curves &c, double critical_share, double window, double modulus_strain = 1e-3);

  /// One cycle of a cyclic test, read off its loop of deviator stress q
  /// against axial strain.
  struct CycleResult
  {
    int    cycle                         = 0;
    double accumulated_axial_strain      = 0; ///< at the end of the cycle
    double accumulated_volumetric_strain = 0;
    double deviator_maximum = 0, deviator_minimum = 0; ///< [Pa]
    double axial_strain_range = 0;                     ///< between the loop's tips
    /// Secant modulus between the tips, the rows where the controlled
    /// quantity (q under stress control, the strain under strain control) is
    /// largest and least: (q_hi - q_lo) / (eps_hi - eps_lo) [Pa].
    double secant_modulus = 0;
    /// D = A / (4 pi W), A the area of the loop (closed from its last row to
    /// its first), W = (dq / 2)(d eps / 2) / 2 the energy of the secant at the
    /// amplitudes [-].
    double damping_ratio = 0;
    /// The largest and least axial strain of the cycle's rows.
    double axial_strain_maximum = 0, axial_strain_minimum = 0;
    /// The mean stress at the cycle's last row and its least over the cycle
    /// [Pa] (NaN without mean stresses).
    double mean_stress_end     = std::numeric_limits<double>::quiet_NaN();
    double mean_stress_minimum = std::numeric_limits<double>::quiet_NaN();
  };

  /// The cycles of a cyclic test from its rows: cycle number (0 before the
  /// first; rows of one cycle consecutive), deviator stress, axial and
  /// volumetric strain, and the mean stress when `mean` has a value per row.
  /// `stress_controlled` picks the tips. Cycles with fewer than four rows are
  /// left out.
  std::vector<CycleResult> analyse_cycles(const std::vector<int> &cycle, const std::vector<double> &deviator,
                                          const std::vector<double> &axial_strain,
                                          const std::vector<double> &volumetric_strain,
                                          bool stress_controlled, const std::vector<double> &mean = {});

  /// The Mohr-Coulomb envelope through the circles (sigma_1, sigma_3) of
  /// several tests: least squares of t = (sigma_1 - sigma_3) / 2 against
  /// s = (sigma_1 + sigma_3) / 2, t = s sin phi + c cos phi.
  struct MohrCoulomb
  {
    double friction_angle = 0; ///< [deg]; NaN with fewer than two tests
    double cohesion       = 0; ///< [Pa]
  };
  MohrCoulomb fit_mohr_coulomb(const std::vector<double> &sigma_1, const std::vector<double> &sigma_3);
} // namespace studies::compression
