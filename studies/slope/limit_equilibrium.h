// The factor of safety of a slope by limit equilibrium: Bishop's simplified
// method of slices on circular slip surfaces, and the search for the
// critical circle. The check that a slope's DEM and FE answers are held
// against.
#pragma once

#include <studies/slope/slope_profile.h>

#include <cstddef>
#include <string>
#include <vector>

namespace studies::slope
{
  /// A circular slip surface: its centre and radius [m].
  struct SlipCircle
  {
    double x = 0, y = 0, radius = 0;
  };

  /// Settings of Bishop's method and of the search.
  struct BishopSettings
  {
    unsigned int n_slices       = 100;   ///< of the sliding mass, about
    double       tolerance      = 1e-10; ///< relative change of F that ends the iteration
    unsigned int max_iterations = 500;
    /// Circles on which a slice's m_alpha = cos(alpha) + sin(alpha) tan(phi) /
    /// F falls below this are rejected: there the method's normal forces
    /// lose their meaning (Whitman and Bailey 1967, J. Soil Mech. Found. Div.
    /// 93(SM4), suggest 0.2).
    double minimum_m_alpha = 0.2;
    /// Circles whose sliding mass is nowhere thicker than this are rejected
    /// [m] (0: none), e.g. a few particle diameters for a DEM slope.
    double minimum_depth = 0;
    /// Points per parameter of the search's start grid (centre x, centre y,
    /// lowest point of the circle).
    unsigned int grid = 16;
  };

  /// Bishop's factor of safety on one circle, and the sliding mass.
  struct CircleResult
  {
    bool        valid = false;
    std::string reason;     ///< why the circle is not valid
    double      factor = 0; ///< F: available over mobilised shear strength [-]
    /// Where the slip surface meets the ground surface, left and right.
    Point2       left_end{}, right_end{};
    double       weight     = 0; ///< of the sliding mass, per metre of slope [N/m]
    double       depth      = 0; ///< largest vertical thickness of the sliding mass [m]
    std::size_t  n_slices   = 0;
    unsigned int iterations = 0;
  };

  /**
   * Bishop's simplified method (Bishop 1955, Geotechnique 5(1)) on `circle`:
   * moment equilibrium of the sliding mass about the centre, the slices'
   * interface forces horizontal, dry soil:
   *   F = sum_i (c_i l_i cos(alpha_i) + W_i tan(phi_i)) / m_i / sum_i W_i sin(alpha_i),
   *   m_i = cos(alpha_i) + sin(alpha_i) tan(phi_i) / F,
   * solved by fixed-point iteration from the ordinary method's F. Each
   * slice's area, centroid and base length are those of the exact region
   * between a linear piece of the ground surface and the arc, so that for
   * phi = 0 the factor is the exact ratio of the moments. alpha is the
   * base's inclination at its middle, sin(alpha) of the weight that of its
   * line of action. The mass may slide either way (the sense of the driving
   * moment). The strength is that of the layer at the base's middle; a
   * slice's weight is split over the layers by their thickness at its
   * middle. Invalid (with the reason): a circle that does not cut the
   * ground surface in one stretch, leaves the model through its sides or
   * goes below the base, a sliding mass thinner than the set depth, an
   * m_alpha below the set value.
   */
  CircleResult bishop_factor(const SlopeProfile &profile, const std::vector<SoilLayer> &layers,
                             const SlipCircle &circle, const BishopSettings &settings = {});

  /// The critical circle found by the search, and how many were tried.
  struct CriticalCircle
  {
    SlipCircle   circle;
    CircleResult result;
    std::size_t  n_circles = 0;
  };

  /**
   * The circle of least factor of safety: a grid of centres from three
   * reliefs (the surface's highest less its lowest point) before the model's
   * left side to three beyond its right, and from the surface's lowest
   * point to three reliefs above its highest, each with lowest points from the base to the
   * highest surface point, and a second family of circles through two
   * points of the ground surface; then a pattern search from the best few
   * grid circles of each that lie apart, until the steps are below 1e-6 of
   * the grid's. Throws
   * std::runtime_error where no circle of the grid is valid.
   */
  CriticalCircle critical_circle(const SlopeProfile &profile, const std::vector<SoilLayer> &layers,
                                 const BishopSettings &settings = {});
} // namespace studies::slope
