// The settlement trough over a tunnel: the Gaussian curve of Peck (1969),
//
//   S(x) = S_max exp(-(x - x0)^2 / (2 i^2)),
//
// fitted by least squares to measured settlements, its volume sqrt(2 pi) i
// S_max per metre of tunnel, the inflection points x0 +- i and the trough
// width parameter K = i / z0 (O'Reilly and New 1982) for an axis z0 deep.
// Model-independent: the DEM and the FE tunnels report through it.
#pragma once

#include <cstddef>
#include <vector>

namespace studies::tunnel
{
  /// A Gaussian trough fitted to settlements (down positive).
  struct GaussianTrough
  {
    double      maximum    = 0; ///< S_max [m]
    double      width      = 0; ///< i, from the centre to an inflection point [m]
    double      centre     = 0; ///< x0 [m]
    double      rms        = 0; ///< root-mean-square misfit of the points [m]
    std::size_t iterations = 0;
    bool        converged  = false;
    /// The trough's volume per metre of tunnel, sqrt(2 pi) i S_max [m^2].
    double volume() const;
    /// S(x) [m].
    double at(double x) const;
  };

  /**
   * The Gaussian trough that fits the settlements `s` at the points `x`
   * best in the least-squares sense (Levenberg-Marquardt from the moments of
   * the settlements above a fifth of the largest), its centre kept within
   * the points and its width within their spread. Throws
   * std::invalid_argument for fewer than four points, sizes that differ or
   * no settlement above zero.
   */
  GaussianTrough fit_gaussian_trough(const std::vector<double> &x, const std::vector<double> &s);

  /// The area under the settlements by the trapezoidal rule over the points
  /// (x increasing) [m^2 per m]; the troughs' volume without a fitted shape.
  double trough_area(const std::vector<double> &x, const std::vector<double> &s);
} // namespace studies::tunnel
