#include <coupling/overlap_band.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace coupling
{
  template <int dim>
  OverlapBand<dim>::OverlapBand(DemRegion<dim> region, const double width, const double alpha_min)
      : region_(std::move(region)), width_(width), alpha_min_(alpha_min)
  {
    if (!(width > 0) || !std::isfinite(width))
      {
        std::ostringstream s;
        s << "overlap band: the width must be a positive length, given " << width;
        throw std::invalid_argument(s.str());
      }
    if (!(alpha_min > 0) || !(alpha_min < 0.5))
      {
        std::ostringstream s;
        s << "overlap band: alpha_min must lie in (0, 0.5), given " << alpha_min;
        throw std::invalid_argument(s.str());
      }
  }

  template <int dim>
  bool OverlapBand<dim>::in_band(const dealii::Point<dim> &x) const
  {
    const double depth = region_.depth(x);
    return depth >= 0 && depth < width_;
  }

  template <int dim>
  double OverlapBand<dim>::dem_weight(const dealii::Point<dim> &x) const
  {
    const double depth = region_.depth(x);
    if (depth < 0)
      return 0;
    if (depth >= width_)
      return 1;
    // phi = width - depth from the DEM-side edge (COUPLING.md, section 2).
    const double phi   = width_ - depth;
    const double alpha = 0.5 * (1 + std::cos(M_PI * phi / width_));
    return std::clamp(alpha, alpha_min_, 1 - alpha_min_);
  }

  template class OverlapBand<2>;
  template class OverlapBand<3>;
} // namespace coupling
