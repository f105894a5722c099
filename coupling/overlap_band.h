// The overlap band and its weights (COUPLING.md, section 2).
#pragma once

#include <coupling/dem_region.h>

#include <deal.II/base/point.h>

namespace coupling
{
  /**
   * The strip of a DEM region within `width` of its coupled boundary, where
   * both models exist. The DEM share of mass and stiffness is alpha, the far
   * field's 1 - alpha: with phi = width - depth the distance from the band's
   * DEM-side edge, alpha = (1 + cos(pi phi / width)) / 2, clamped to
   * [alpha_min, 1 - alpha_min] inside the band (a share of 0 would make the
   * constrained system singular); 1 deeper in the region, 0 outside it.
   */
  template <int dim>
  class OverlapBand
  {
  public:
    /// Throws std::invalid_argument unless width > 0 and 0 < alpha_min < 1/2.
    OverlapBand(DemRegion<dim> region, double width, double alpha_min = 0.05);

    const DemRegion<dim> &region() const { return region_; }
    double                width() const { return width_; }
    double                alpha_min() const { return alpha_min_; }

    /// In the band: inside the region, closer than the width to its coupled boundary.
    bool in_band(const dealii::Point<dim> &x) const;
    /// The DEM share alpha at x.
    double dem_weight(const dealii::Point<dim> &x) const;
    /// The far field's share 1 - alpha at x.
    double fe_weight(const dealii::Point<dim> &x) const { return 1 - dem_weight(x); }

  private:
    DemRegion<dim> region_;
    double         width_, alpha_min_;
  };
} // namespace coupling
