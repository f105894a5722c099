#include <coupling/dem_region.h>
#include <dem/core/polygon.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace coupling
{
  using namespace dealii;

  namespace
  {
    /// Distance from x to the segment [a, b].
    template <int dim>
    double segment_distance(const Point<dim> &x, const Point<dim> &a, const Point<dim> &b)
    {
      const Tensor<1, dim> ab = b - a;
      const double         t  = std::clamp((x - a) * ab / ab.norm_square(), 0.0, 1.0);
      return (x - (a + t * ab)).norm();
    }

    std::vector<bool> coupled_mask(std::vector<bool> mask, const std::size_t n, const char *what)
    {
      if (mask.empty())
        return std::vector<bool>(n, true);
      if (mask.size() != n)
        {
          std::ostringstream s;
          s << "DEM region: " << n << " coupled-" << what << " flags expected, " << mask.size() << " given";
          throw std::invalid_argument(s.str());
        }
      return mask;
    }

    void check_radii(const double inner, const double outer, const char *shape)
    {
      if (!(inner >= 0) || !(outer > inner))
        {
          std::ostringstream s;
          s << "DEM region: the " << shape << " needs 0 <= inner radius < outer radius, given " << inner
            << " and " << outer;
          throw std::invalid_argument(s.str());
        }
    }
  } // namespace

  template <int dim>
  DemRegion<dim> DemRegion<dim>::box(const Point<dim> &lower, const Point<dim> &upper,
                                     std::vector<bool> coupled_faces)
  {
    for (unsigned int d = 0; d < dim; ++d)
      if (!(upper[d] > lower[d]))
        {
          std::ostringstream s;
          s << "DEM region: the box's upper corner (" << upper << ") must lie above its lower corner ("
            << lower << ") in every direction";
          throw std::invalid_argument(s.str());
        }
    DemRegion r;
    r.shape_   = Shape::box;
    r.points_  = {lower, upper};
    r.coupled_ = coupled_mask(std::move(coupled_faces), 2 * dim, "face");
    return r;
  }

  template <int dim>
  DemRegion<dim> DemRegion<dim>::polygon(const std::vector<Point<dim>> &vertices,
                                         std::vector<bool>              coupled_edges)
  {
    if (dim != 2)
      throw std::invalid_argument("DEM region: a polygon is a 2D region (in 3D use a box or a cylinder)");
    if (vertices.size() < 3)
      throw std::invalid_argument("DEM region: a polygon needs at least 3 vertices");
    DemRegion r;
    r.shape_   = Shape::polygon;
    r.points_  = vertices;
    r.coupled_ = coupled_mask(std::move(coupled_edges), vertices.size(), "edge");
    return r;
  }

  template <int dim>
  DemRegion<dim> DemRegion<dim>::annulus(const Point<dim> &centre, const double inner_radius,
                                         const double outer_radius)
  {
    if (dim != 2)
      throw std::invalid_argument("DEM region: an annulus is a 2D region (in 3D use a cylinder)");
    check_radii(inner_radius, outer_radius, "annulus");
    DemRegion r;
    r.shape_        = Shape::annulus;
    r.points_       = {centre};
    r.inner_radius_ = inner_radius;
    r.outer_radius_ = outer_radius;
    return r;
  }

  template <int dim>
  DemRegion<dim> DemRegion<dim>::cylinder(const Point<dim> &point_on_axis, const Tensor<1, dim> &axis,
                                          const double inner_radius, const double outer_radius)
  {
    if (dim != 3)
      throw std::invalid_argument("DEM region: a cylinder is a 3D region (in 2D use an annulus)");
    if (!(axis.norm() > 0))
      throw std::invalid_argument("DEM region: the cylinder's axis must not be zero");
    check_radii(inner_radius, outer_radius, "cylinder");
    DemRegion r;
    r.shape_        = Shape::cylinder;
    r.points_       = {point_on_axis};
    r.axis_         = axis / axis.norm();
    r.inner_radius_ = inner_radius;
    r.outer_radius_ = outer_radius;
    return r;
  }

  template <int dim>
  double DemRegion<dim>::radial_distance(const Point<dim> &x) const
  {
    Tensor<1, dim> r = x - points_[0];
    if (shape_ == Shape::cylinder)
      r -= (r * axis_) * axis_;
    return r.norm();
  }

  template <int dim>
  bool DemRegion<dim>::contains(const Point<dim> &x) const
  {
    switch (shape_)
      {
      case Shape::box:
        for (unsigned int d = 0; d < dim; ++d)
          if (x[d] < points_[0][d] || x[d] > points_[1][d])
            return false;
        return true;
      case Shape::polygon: return dem::inside_polygon(points_, x);
      case Shape::annulus:
      case Shape::cylinder:
        {
          const double radius = radial_distance(x);
          return radius >= inner_radius_ && radius <= outer_radius_;
        }
      }
    return false;
  }

  template <int dim>
  double DemRegion<dim>::depth(const Point<dim> &x) const
  {
    constexpr double infinite = std::numeric_limits<double>::infinity();
    switch (shape_)
      {
      case Shape::box:
        {
          if (!contains(x))
            {
              double outside = 0;
              for (unsigned int d = 0; d < dim; ++d)
                {
                  const double e = std::max({points_[0][d] - x[d], x[d] - points_[1][d], 0.0});
                  outside += e * e;
                }
              return -std::sqrt(outside);
            }
          double d_min = infinite;
          for (unsigned int d = 0; d < dim; ++d)
            {
              if (coupled_[2 * d])
                d_min = std::min(d_min, x[d] - points_[0][d]);
              if (coupled_[2 * d + 1])
                d_min = std::min(d_min, points_[1][d] - x[d]);
            }
          return d_min;
        }
      case Shape::polygon:
        {
          const bool        inside = contains(x);
          double            d_min  = infinite;
          const std::size_t n      = points_.size();
          for (std::size_t i = 0; i < n; ++i)
            if (!inside || coupled_[i])
              d_min = std::min(d_min, segment_distance(x, points_[i], points_[(i + 1) % n]));
          return inside ? d_min : -d_min;
        }
      case Shape::annulus:
      case Shape::cylinder:
        {
          const double radius = radial_distance(x);
          if (radius < inner_radius_)
            return radius - inner_radius_;
          return outer_radius_ - radius;
        }
      }
    return -infinite;
  }

  template class DemRegion<2>;
  template class DemRegion<3>;
} // namespace coupling
