// Gradation (grain size distribution) curves and the breakage measures built on
// them: Hardin's relative breakage and Einav's breakage index (docs/breakage.md).
#pragma once

#include <dem/core/dimension.h>

#include <cstddef>
#include <vector>

namespace dem
{
  /**
   * A cumulative gradation curve by mass: passing(D) is the mass fraction of
   * the grains of size (diameter) at most D. Built from grains, it is a step
   * function that jumps at each grain size by the grain's mass fraction, the
   * exact curve of a set of grains (no sieves).
   */
  class GradationCurve
  {
  public:
    /// Grains of diameters `sizes` [m] and masses (or volumes: any weight
    /// proportional to mass) `weights`. Throws std::invalid_argument for
    /// lengths that differ, no grain, or a size or weight that is not positive.
    GradationCurve(std::vector<double> sizes, std::vector<double> weights);

    /// Mass fraction of the grains of size <= d.
    double passing(double d) const;

    /// The integral of passing(D) over log D (natural logarithm) from a to b
    /// (0 if b <= a), exact for the step function.
    double integral_log(double a, double b) const;

    double min_size() const { return sizes_.front(); }
    double max_size() const { return sizes_.back(); }

    /// The distinct sizes, ascending, and the passing fraction at each.
    const std::vector<double> &sizes() const { return sizes_; }
    const std::vector<double> &cumulative() const { return cumulative_; }

  private:
    std::vector<double> sizes_, cumulative_;
  };

  /// The gradation of discs (dim 2, unit thickness) or spheres (dim 3) of radii
  /// `radii`, one density: sizes are diameters, weights the volumes.
  template <int dim>
  GradationCurve gradation_from_radii(const std::vector<double> &radii)
  {
    std::vector<double> sizes, volumes;
    sizes.reserve(radii.size());
    volumes.reserve(radii.size());
    for (const double r : radii)
      {
        sizes.push_back(2.0 * r);
        volumes.push_back(Dimension<dim>::volume(r));
      }
    return GradationCurve(std::move(sizes), std::move(volumes));
  }

  /**
   * Hardin's relative breakage Br = Bt / Bp (Hardin 1985, "Crushing of soil
   * particles", J. Geotech. Eng. 111(10), 1177-1192). With b(D) = 1 - passing(D)
   * the breakage potential of size D, on the log-size axis and for sizes above
   * `lower_size` (Hardin: the No. 200 sieve, 0.074 mm):
   *   Bp = int_{lower}^{inf} b_0(D) dlog D        (potential of the initial gradation),
   *   Bt = int_{lower}^{inf} (b_0(D) - b(D)) dlog D (area between initial and current).
   * Br is 0 for no change and at most 1 when the current gradation is nowhere
   * coarser than the initial one. Throws std::invalid_argument when the initial
   * gradation has nothing above `lower_size` (Bp = 0).
   */
  double hardin_relative_breakage(const GradationCurve &initial, const GradationCurve &current,
                                  double lower_size = 0.074e-3);

  /**
   * The ultimate fractal gradation of Einav (2007), by mass:
   *   F_u(d) = (d^(3-a) - d_m^(3-a)) / (d_M^(3-a) - d_m^(3-a)),  d_m <= d <= d_M,
   * a the fractal dimension (2.5 by default, a value often reported for crushed
   * granular materials), d_m the
   * smallest and d_M the largest grain size.
   */
  double ultimate_fractal_passing(double d, double minimum_size, double maximum_size,
                                  double fractal_dimension = 2.5);

  /**
   * Einav's breakage index B = Bt / Bp (Einav 2007, "Breakage mechanics - Part
   * I: Theory", J. Mech. Phys. Solids 55(6), 1274-1297):
   *   Bt = int_{d_m}^{d_M} (F(d) - F_0(d)) dlog d,  Bp = int_{d_m}^{d_M} (F_u(d) - F_0(d)) dlog d,
   * F the current, F_0 the initial and F_u the ultimate (fractal) cumulative
   * gradation, d_M the largest initial size and d_m = `minimum_size`. Areas are
   * taken on the log-size axis on which the curves are drawn; for Einav's
   * gradations F = (1 - B) F_0 + B F_u the ratio is B on any axis. B = 0 for no
   * change and 1 when the current gradation is the ultimate one. Throws
   * std::invalid_argument unless 0 < minimum_size < d_M and 0 < a < 3.
   */
  double einav_breakage_index(const GradationCurve &initial, const GradationCurve &current,
                              double minimum_size, double fractal_dimension = 2.5);
} // namespace dem
