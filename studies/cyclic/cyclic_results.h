// What the cyclic-loading study reads off its runs at several strain
// amplitudes: the small-strain modulus of the first loading, and the
// Hardin-Drnevich fits of the modulus-reduction and damping curves.
#pragma once

#include <limits>
#include <vector>

namespace studies::cyclic
{
  /**
   * The small-strain modulus of a strain-controlled test from its first
   * loading: the least-squares slope of the deviator q against the axial
   * strain over the rows of cycle 1 from its first row to the row of the
   * largest axial strain of that cycle (the first quarter of a wave that
   * starts at zero and rises to the amplitude) [Pa]. NaN with fewer than
   * three such rows or no strain range.
   */
  double first_loading_modulus(const std::vector<int> &cycle, const std::vector<double> &axial_strain,
                               const std::vector<double> &deviator);

  /**
   * Hardin and Drnevich (1972) hyperbola of the modulus reduction, E/E_max =
   * 1 / (1 + eps / eps_ref), and the damping that goes with it, D = D_min +
   * (D_max - D_min) (1 - E/E_max).
   */
  struct HardinDrnevich
  {
    static constexpr double nan              = std::numeric_limits<double>::quiet_NaN();
    double                  reference_strain = nan; ///< eps_ref: the strain amplitude where E/E_max = 1/2
    double                  modulus_rms      = nan; ///< root mean square misfit of E/E_max
    double                  damping_minimum  = nan; ///< D_min: the damping at E/E_max = 1
    double                  damping_maximum  = nan; ///< D_max: the damping at E/E_max = 0
    double                  damping_rms      = nan; ///< root mean square misfit of D

    /// E/E_max of the fit at the strain amplitude `strain`.
    double modulus_ratio(double strain) const { return 1.0 / (1.0 + strain / reference_strain); }
    /// D of the fit at the modulus ratio `ratio`.
    double damping(double ratio) const
    {
      return damping_minimum + (damping_maximum - damping_minimum) * (1.0 - ratio);
    }
  };

  /**
   * The fit to the points (strain amplitude, E/E_max, damping ratio), points
   * with a number in each: eps_ref minimises the squared misfit of E/E_max
   * (a search on log eps_ref from the linearised estimate); D_min and D_max
   * are the least squares of D against 1 - E/E_max as measured (D_min
   * held at 0 where the free fit would make it negative). NaN fields
   * where there are too few points (one for eps_ref, two for the damping).
   */
  HardinDrnevich fit_hardin_drnevich(const std::vector<double> &strain_amplitude,
                                     const std::vector<double> &modulus_ratio,
                                     const std::vector<double> &damping_ratio);
} // namespace studies::cyclic
