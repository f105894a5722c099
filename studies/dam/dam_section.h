// The cross-section of an embankment dam in plane strain, shared by its
// models (DEM now, FE and the coupled model later): a trapezoid of given
// height, crest width and face slopes on a level foundation.
#pragma once

#include <studies/slope/slope_profile.h>

namespace studies::dam
{
  using slope::Point2;

  /**
   * A dam section: the crest of `crest_width` centred on x = 0 at y =
   * `height`, the upstream face falling towards -x and the downstream face
   * towards +x, `upstream_slope` and `downstream_slope` horizontal per
   * vertical (1.5 for a face of 1:1.5), on a level foundation at y = 0 that
   * extends `foundation_length` beyond each toe.
   */
  struct DamSection
  {
    double height = 10, crest_width = 4;
    double upstream_slope = 1.5, downstream_slope = 1.5;
    double foundation_length = 2;

    /// Throws std::invalid_argument naming the quantity: a height or crest
    /// width not above 0, a face steeper than `steepest` (horizontal per
    /// vertical, > 0; the default 0.5 is a face of 63 degrees, steeper than any
    /// rockfill stands), a negative foundation length.
    void check(double steepest = 0.5) const;

    double upstream_toe() const { return -0.5 * crest_width - upstream_slope * height; }
    double downstream_toe() const { return 0.5 * crest_width + downstream_slope * height; }
    double left() const { return upstream_toe() - foundation_length; }
    double right() const { return downstream_toe() + foundation_length; }
    /// The section's area per metre of dam [m^2].
    double area() const
    {
      return height * (crest_width + 0.5 * (upstream_slope + downstream_slope) * height);
    }
    /// Width of the section at elevation y (0 <= y <= height) [m].
    double width_at(double y) const
    {
      return crest_width + (upstream_slope + downstream_slope) * (height - y);
    }
    /// Face angles from the horizontal [deg].
    double upstream_angle() const;
    double downstream_angle() const;

    /// The ground surface from the left end of the foundation to its right
    /// end, over the dam, with the base at y = 0: the shape the model's
    /// particles are trimmed to.
    slope::SlopeProfile profile() const;

    /**
     * Fundamental period of the dam as a shear beam of a triangular section
     * (Ambraseys 1960; Dakoulas and Gazetas 1985): T1 = 2 pi H / (2.404 V_s)
     * = 2.61 H / V_s, the first root of J0 being 2.404 [s].
     */
    double shear_beam_period(double shear_wave_velocity) const;
  };
} // namespace studies::dam
