// The extent of a DEM zone inside the far field and the part of its boundary
// that is coupled to the far field (COUPLING.md, section 2).
#pragma once

#include <deal.II/base/point.h>

#include <vector>

namespace coupling
{
  /**
   * Where the particles of a coupled model are: a box (2D, 3D), a polygon
   * (2D), an annulus (2D) or a thick-walled cylinder (3D). Only part of the
   * boundary may be coupled: a free surface (a slope face, a dam crest) or a
   * tunnel opening carries no band. depth() is the distance from the coupled
   * boundary, measured inside; the overlap band is the strip of points with a
   * depth below its width.
   */
  template <int dim>
  class DemRegion
  {
  public:
    enum class Shape
    {
      box,
      polygon,
      annulus,
      cylinder
    };

    /// The box [lower, upper]; `coupled_faces` in the order x-, x+, y-, y+
    /// (z-, z+): true where the face is coupled (empty: all).
    static DemRegion box(const dealii::Point<dim> &lower, const dealii::Point<dim> &upper,
                         std::vector<bool> coupled_faces = {});
    /// A simple polygon (2D), vertices in either orientation; `coupled_edges`
    /// per edge from vertex i to i + 1 (empty: all).
    static DemRegion polygon(const std::vector<dealii::Point<dim>> &vertices,
                             std::vector<bool>                      coupled_edges = {});
    /// The ring inner_radius <= |x - centre| <= outer_radius (2D), coupled at
    /// the outer circle (the inner one is an opening: a tunnel).
    static DemRegion annulus(const dealii::Point<dim> &centre, double inner_radius, double outer_radius);
    /// The tube inner_radius <= distance from the axis <= outer_radius (3D),
    /// unbounded along the axis, coupled at the outer surface.
    static DemRegion cylinder(const dealii::Point<dim> &point_on_axis, const dealii::Tensor<1, dim> &axis,
                              double inner_radius, double outer_radius);

    Shape shape() const { return shape_; }
    bool  contains(const dealii::Point<dim> &x) const;
    /// Distance from the coupled boundary for a point inside (>= 0); negative
    /// outside. A region with no coupled boundary has infinite depth.
    double depth(const dealii::Point<dim> &x) const;

  private:
    DemRegion() = default;
    /// From the centre (annulus) or the axis (cylinder).
    double                          radial_distance(const dealii::Point<dim> &x) const;
    Shape                           shape_ = Shape::box;
    std::vector<dealii::Point<dim>> points_; // box: lower, upper; polygon: vertices; annulus/cylinder: centre
    std::vector<bool>               coupled_;
    dealii::Tensor<1, dim>          axis_;
    double                          inner_radius_ = 0, outer_radius_ = 0;
  };
} // namespace coupling
