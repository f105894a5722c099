// The failure surface of a DEM slope from its discs' motion: a strain per
// disc from the relative displacements of its neighbours, and the slip
// surface where that strain localises.
#pragma once

#include <dem/core/dimension.h>
#include <studies/slope/slope_profile.h>

#include <vector>

namespace studies::slope
{
  /**
   * The largest shear strain of each disc from `reference` to `current`
   * positions: the displacement gradient G that fits the relative
   * displacements of its neighbours (the discs whose reference centres lie
   * within `reach`) best in least squares, its symmetric part eps, and
   * gamma_max = sqrt((eps_xx - eps_yy)^2 + (2 eps_xy)^2), the engineering
   * shear strain on the plane of the largest (Mohr's circle of strain).
   * A rigid motion gives 0; u = (g y, 0) gives g. A disc with fewer than
   * three neighbours, or neighbours all on one line, gets 0.
   */
  std::vector<double> shear_strain(const std::vector<dem::Vector<2>> &reference,
                                   const std::vector<dem::Vector<2>> &current, double reach);

  /// Where the shear strain of a slope localises.
  struct SlipSurface
  {
    /// Per stretch of the ground surface where the strain localises: the
    /// centre (in the reference positions) of the disc of largest strain
    /// under it, left to right [m].
    std::vector<Point2> points;
    double              threshold = 0; ///< the strain a stretch's largest must reach [-]
    /// The points' largest depth under the ground surface [m] and the
    /// outermost points: the slip surface's ends (the toe's side left) [m].
    double depth = 0;
    Point2 left_end{}, right_end{};
  };

  /**
   * The slip surface in `strain` (per disc, at `reference` positions in
   * `profile`): over each stretch of `width` along x, the disc of largest
   * strain; the stretch counts where that strain reaches `fraction` of the
   * 98th percentile of all discs' strains (a few stray discs cannot set
   * the scale). Discs within `skin` of the ground surface are left out (a
   * surface disc has neighbours on one side only, and its strain is the
   * least certain). No points where the 98th percentile is 0 (fewer than
   * one disc in fifty strained at all).
   */
  SlipSurface locate_slip_surface(const SlopeProfile &profile, const std::vector<dem::Vector<2>> &reference,
                                  const std::vector<double> &strain, double width, double fraction,
                                  double skin);
} // namespace studies::slope
