// The ground of a tunnel in plane strain, shared by its models (DEM, FE):
// a circular tunnel of diameter D under a cover C of level ground, in a box
// whose sides and base are far enough from the opening that they do not
// change the trough (the DEM study reports the settlement at the sides).
#pragma once

#include <studies/slope/slope_profile.h>

namespace studies::tunnel
{
  /// Coordinates: the base at y = 0, the tunnel's axis at x = 0.
  struct TunnelGround
  {
    double diameter     = 6;  ///< D [m]
    double cover        = 6;  ///< C, from the crown up to the ground surface [m]
    double side         = 24; ///< from the axis to each side of the box [m]
    double below_invert = 9;  ///< from the invert down to the base [m]

    double radius() const { return 0.5 * diameter; }
    /// Of the ground surface over the base [m].
    double height() const { return below_invert + diameter + cover; }
    /// Of the axis over the base [m].
    double axis_y() const { return below_invert + radius(); }
    /// z0, of the axis below the surface [m].
    double axis_depth() const { return cover + radius(); }
    /// The level ground as a profile (surface from -side to side).
    slope::SlopeProfile profile() const;
    /// Throws std::invalid_argument, naming the quantity, for a diameter not
    /// above 0, a cover not above 0 (a tunnel that cuts the surface), sides
    /// closer to the axis than a diameter or a base closer to the invert than
    /// half a diameter.
    void check() const;
  };
} // namespace studies::tunnel
