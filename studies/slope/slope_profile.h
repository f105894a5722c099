// The geometry of a slope in plane strain, shared by its models (DEM, FE)
// and its limit-equilibrium check: the ground surface as a polyline, a
// rough base under it and horizontal soil layers.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace studies::slope
{
  /// A point (x, y) of the plane of the slope, y upwards [m].
  using Point2 = std::array<double, 2>;

  /// Strength and weight of a soil layer, from its top down to the next
  /// layer's top (the lowest one down to the base; the highest one reaches
  /// up to the ground surface whatever its top).
  struct SoilLayer
  {
    double top            = std::numeric_limits<double>::infinity(); ///< elevation of its top [m]
    double cohesion       = 0;                                       ///< c' [Pa]
    double friction_angle = 0;                                       ///< phi' [deg]
    double unit_weight    = 0;                                       ///< gamma [N/m^3]
  };

  /**
   * The ground of a slope: the ground surface, a polyline with x strictly
   * increasing from the model's left side to its right, and a level base
   * below it (it may touch the base, as at the toe of a slope without a
   * foundation). The soil is what lies between them.
   */
  class SlopeProfile
  {
  public:
    /// Throws std::invalid_argument where the surface has fewer than two
    /// points, its x do not increase, or it dips below the base or nowhere
    /// rises above it.
    SlopeProfile(std::vector<Point2> surface, double base);

    /// A slope of `height` whose face rises at `angle` [deg] from the toe at
    /// the origin to the crest at (height / tan(angle), height), with `crest`
    /// of level ground behind the crest, `toe` in front of the toe and the
    /// base `foundation` below the toe (0: the base at the toe, as in the FE
    /// study's mesh, fem::slope()). Throws std::invalid_argument for an angle
    /// outside (0, 90], a height or crest length not above 0, a negative
    /// foundation or toe length, or a toe length without a foundation; the
    /// message names the quantity.
    static SlopeProfile simple(double height, double angle, double crest, double toe, double foundation);

    const std::vector<Point2> &surface() const { return surface_; }
    double                     base() const { return base_; }
    double                     left() const { return surface_.front()[0]; }
    double                     right() const { return surface_.back()[0]; }
    /// The highest and lowest points of the ground surface [m].
    double top() const;
    double bottom() const;
    /// Elevation of the ground surface at x (in [left(), right()]) [m].
    double surface_at(double x) const;
    /// Whether (x, y) lies in the soil (on or between surface and base).
    bool contains(const Point2 &p) const;
    /// The soil's area (per metre of slope) [m^2].
    double area() const;
    /// The soil as a closed polygon, counter-clockwise: the base from left to
    /// right, then the surface from right to left.
    std::vector<Point2> polygon() const;

  private:
    std::vector<Point2> surface_;
    double              base_;
  };

  /// Soil layers ordered from the top down, checked: at least one, each
  /// top below the one above, each with a unit weight above 0, a cohesion
  /// not below 0 and a friction angle in [0, 90). Throws
  /// std::invalid_argument naming the layer and the quantity.
  void check_layers(const std::vector<SoilLayer> &layers);

  /// The layer that holds elevation y (the lowest where y is below all tops).
  const SoilLayer &layer_at(const std::vector<SoilLayer> &layers, double y);
} // namespace studies::slope
