// Geometry of DEM walls: for a particle centre x, the closest point of a wall,
// and from it the contact normal and the overlap.
//
// Walls here are
//  - 2D line segments (a wall of discs),
//  - 3D planar convex polygons ("facets", triangles the common case),
//  - 3D finite cylinders (the lateral surface, no caps).
//
// The query functions run inside the time-step loop for every particle near a
// wall: they allocate nothing and call nothing virtual. Only make_convex_facet,
// run once when a wall is set up, validates its input and may throw.
#pragma once

#include <dem/core/dimension.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem::walls
{
  /// Result of a proximity query.
  template <int dim>
  struct WallProximity
  {
    /// The point of the wall closest to the particle centre.
    Vector<dim> closest_point;
    /// Unit contact normal, from the wall towards the particle centre.
    Vector<dim> normal;
    /// |x - closest_point| (>= 0).
    double distance;
    /// False where the query has no contact direction (see each query). The
    /// other fields are still filled in, for diagnostics.
    bool found;
  };

  /// Overlap of a particle of the given radius with the wall: radius - distance.
  /// Positive means contact.
  template <int dim>
  double overlap(const WallProximity<dim> &p, const double radius)
  {
    return radius - p.distance;
  }

  // ---------------------------------------------------------------------------
  // 2D segment
  // ---------------------------------------------------------------------------

  /**
   * Proximity of a disc centre x to the closed line segment from a to b.
   *
   * The closest point may be an end point, so a disc beyond the end of the
   * segment touches the end point. If x lies on the segment (distance 0) the
   * normal is the left normal of the segment, (b - a) rotated by +90 degrees.
   * found is false only when the segment is degenerate (a == b) and x == a; the
   * normal is then zero.
   */
  inline WallProximity<2> segment_proximity(const Vector<2> &a, const Vector<2> &b, const Vector<2> &x)
  {
    WallProximity<2> p;
    const Vector<2>  d       = b - a;
    const double     length2 = d.squaredNorm();

    // Parameter of the foot of the perpendicular on the line a + t d, clamped to
    // the segment t in [0, 1]. The end points are taken as they are (not
    // a + 1 * d) so that a contact at an end is exactly at that end.
    double t = 0.0;
    if (length2 > 0.0)
      t = d.dot(x - a) / length2;
    if (t <= 0.0)
      p.closest_point = a;
    else if (t >= 1.0)
      p.closest_point = b;
    else
      p.closest_point = a + t * d;

    const Vector<2> offset = x - p.closest_point;
    p.distance             = offset.norm();
    p.found                = true;
    if (p.distance > 0.0)
      p.normal = offset / p.distance;
    else if (length2 > 0.0)
      // Left normal: (dx, dy) rotated by +90 degrees is (-dy, dx).
      p.normal = Vector<2>(-d[1], d[0]) / std::sqrt(length2);
    else
      {
        p.normal = Vector<2>::Zero();
        p.found  = false;
      }
    return p;
  }

  // ---------------------------------------------------------------------------
  // 3D convex facet
  // ---------------------------------------------------------------------------

  /// Most vertices a ConvexFacet holds.
  constexpr int max_facet_vertices = 8;

  /**
   * A planar convex polygon in 3D, two-sided. The vertices run counter-clockwise
   * seen from the side unit_normal points to. Build one with make_convex_facet,
   * which checks these properties; vertices past n_vertices are unused.
   */
  struct ConvexFacet
  {
    /// Corners, counter-clockwise about unit_normal; the first n_vertices count.
    std::array<Vector<3>, max_facet_vertices> vertices;
    /// Number of corners, 3..max_facet_vertices.
    int n_vertices;
    /// Unit normal of the plane, by the right-hand rule from the vertex order.
    Vector<3> unit_normal;
  };

  /**
   * Builds a ConvexFacet from its corners, given counter-clockwise seen from the
   * side the normal is to point to (right-hand rule).
   *
   * Throws std::invalid_argument unless there are 3..8 finite vertices that are
   * coplanar within 1e-9 times the facet's size, no two of them coincide, the
   * area is not zero, and the polygon is convex and simple (every vertex on the
   * inner side of every edge line, within the same tolerance, and the boundary
   * winding once around). Collinear consecutive vertices are accepted.
   */
  inline ConvexFacet make_convex_facet(const std::vector<Vector<3>> &vertices)
  {
    const std::string where = "make_convex_facet: ";
    const std::size_t n     = vertices.size();
    if (n < 3 || n > std::size_t(max_facet_vertices))
      throw std::invalid_argument(where + "a facet needs 3 to " + std::to_string(max_facet_vertices) +
                                  " vertices, got " + std::to_string(n));
    for (const Vector<3> &v : vertices)
      if (!v.allFinite())
        throw std::invalid_argument(where + "vertex coordinates must be finite");

    // Size of the facet, the scale of the relative tolerances: the largest
    // distance between two vertices.
    double size = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        size = std::max(size, (vertices[i] - vertices[j]).norm());
    const double coincidence = 1e-12 * size;
    const double tolerance   = 1e-9 * size;

    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        if (!((vertices[i] - vertices[j]).norm() > coincidence))
          throw std::invalid_argument(where + "vertices " + std::to_string(i) + " and " + std::to_string(j) +
                                      " coincide (degenerate facet)");

    // Newell's normal: the sum over the edges of w_i x w_{i+1} is twice the
    // vector area of the polygon (for a slightly non-planar one, a normal of a
    // best-fitting plane); its direction follows the right-hand rule from the
    // vertex order. Taking w_i = v_i - v_0 (any origin gives the same sum)
    // avoids cancellation for a facet far from the origin.
    Vector<3> area2 = Vector<3>::Zero();
    for (std::size_t i = 1; i + 1 < n; ++i)
      area2 += (vertices[i] - vertices[0]).cross(vertices[i + 1] - vertices[0]);
    // Twice the area against the square of the size: a sliver below 1e-12 of
    // that has no meaningful normal.
    if (!(area2.norm() > 1e-12 * size * size))
      throw std::invalid_argument(where + "the vertices enclose no area (degenerate facet)");
    const Vector<3> normal = area2.normalized();

    // Planarity: every vertex within tolerance of the plane through the
    // centroid with that normal.
    Vector<3> centroid = Vector<3>::Zero();
    for (const Vector<3> &v : vertices)
      centroid += v;
    centroid /= double(n);
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(normal.dot(vertices[i] - centroid)) > tolerance)
        throw std::invalid_argument(where + "vertex " + std::to_string(i) +
                                    " is off the plane of the others (non-planar facet)");

    // Convexity: every vertex on the inner (left, seen from the normal) side of
    // the line of every edge. The signed distance of v from the line of edge
    // a->b is n . (e x (v - a)) / |e| with e = b - a.
    for (std::size_t i = 0; i < n; ++i)
      {
        const Vector<3> &a = vertices[i];
        const Vector<3>  e = vertices[(i + 1) % n] - a;
        for (std::size_t j = 0; j < n; ++j)
          if (normal.dot(e.cross(vertices[j] - a)) / e.norm() < -tolerance)
            throw std::invalid_argument(where + "vertex " + std::to_string(j) + " lies outside edge " +
                                        std::to_string(i) + " (non-convex or self-intersecting facet)");
      }

    // Simplicity: the turning angles at the corners add up to one full turn.
    // (None is negative after the check above; a boundary that winds around
    // twice, e.g. a triangle traversed twice, adds up to two.)
    double turning = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      {
        const Vector<3> e0 = vertices[(i + 1) % n] - vertices[i];
        const Vector<3> e1 = vertices[(i + 2) % n] - vertices[(i + 1) % n];
        // Signed angle from e0 to e1 about the normal.
        turning += std::atan2(normal.dot(e0.cross(e1)), e0.dot(e1));
      }
    if (std::abs(turning - 2.0 * pi) > 1e-6)
      throw std::invalid_argument(where + "the boundary does not wind once around "
                                          "(self-intersecting facet)");

    ConvexFacet facet;
    for (Vector<3> &v : facet.vertices)
      v = Vector<3>::Zero();
    for (std::size_t i = 0; i < n; ++i)
      facet.vertices[i] = vertices[i];
    facet.n_vertices  = int(n);
    facet.unit_normal = normal;
    return facet;
  }

  /**
   * Proximity of a sphere centre x to a facet (closed polygon: interior, edges
   * and vertices). The facet is two-sided.
   *
   * Where x projects into the polygon, the closest point is that projection and
   * the distance is the distance to the plane; the normal is the facet normal or
   * its opposite, whichever side x is on (the facet normal if x is in the
   * facet). Otherwise the closest point is on the boundary. found is always true.
   */
  inline WallProximity<3> facet_proximity(const ConvexFacet &facet, const Vector<3> &x)
  {
    WallProximity<3> p;
    p.found            = true;
    const Vector<3> &n = facet.unit_normal;
    const int        m = facet.n_vertices;

    bool   inside  = true;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i)
      {
        const Vector<3> &a  = facet.vertices[i];
        const Vector<3> &b  = facet.vertices[i + 1 == m ? 0 : i + 1];
        const Vector<3>  e  = b - a;
        const Vector<3>  ax = x - a;
        // n . (e x (x - a)) >= 0: the projection of x on the plane is on the
        // inner side of this edge's line (the component of x - a along n drops
        // out of the triple product, so x need not be projected first).
        if (n.dot(e.cross(ax)) >= 0.0)
          continue;
        inside = false;
        // For a convex polygon, a point outside it is closest to an edge (ends
        // included) whose line it is outside of: only those edges are tried.
        // The closest point of the segment to x is the one to x's projection,
        // as x - projection is normal to the plane holding the segment.
        const double t = ax.dot(e) / e.squaredNorm();
        Vector<3>    q;
        if (t <= 0.0)
          q = a;
        else if (t >= 1.0)
          q = b;
        else
          q = a + t * e;
        const double d2 = (x - q).squaredNorm();
        if (d2 < best_d2)
          {
            best_d2         = d2;
            p.closest_point = q;
          }
      }

    if (inside)
      {
        // Signed height of x above the plane; the projection is x - h n.
        const double h  = n.dot(x - facet.vertices[0]);
        p.closest_point = x - h * n;
        p.distance      = std::abs(h);
        p.normal        = h < 0.0 ? Vector<3>(-n) : n;
      }
    else
      {
        p.distance = std::sqrt(best_d2);
        if (p.distance > 0.0)
          p.normal = (x - p.closest_point) / p.distance;
        else
          p.normal = n;
      }
    return p;
  }

  // ---------------------------------------------------------------------------
  // 3D cylinder
  // ---------------------------------------------------------------------------

  /// The lateral surface of a finite circular cylinder (no caps).
  struct Cylinder
  {
    /// Centre of the base circle.
    Vector<3> base_centre;
    /// Unit axis; the surface runs from base_centre to base_centre + height * axis.
    Vector<3> axis;
    /// Radius of the surface.
    double radius;
    /// Length of the surface along axis from base_centre.
    double height;
    /// True: particles are inside the cylinder (a drum, a silo); false: outside
    /// (a post).
    bool contact_from_inside;
  };

  namespace detail
  {
    /// A unit vector perpendicular to the unit vector axis, the same every time:
    /// axis x e_k, with e_k the coordinate direction of axis' smallest component
    /// (so |axis x e_k| >= sqrt(2/3), never near zero).
    inline Vector<3> perpendicular(const Vector<3> &axis)
    {
      int k = 0;
      for (int i = 1; i < 3; ++i)
        if (std::abs(axis[i]) < std::abs(axis[k]))
          k = i;
      return axis.cross(Vector<3>::Unit(k)).normalized();
    }
  } // namespace detail

  /**
   * Proximity of a sphere centre x to the lateral surface of a cylinder,
   * between and including the base and top circles (so a sphere poking past an
   * end touches the rim).
   *
   * The normal points from the surface towards x: inwards (towards the axis
   * side) for contact from inside, outwards for contact from outside, also when
   * x is on the surface. found is false when x is on the wrong side of the
   * surface: farther than the radius from the axis with contact_from_inside (the
   * particle has escaped), nearer than the radius without. A centre on the axis
   * with contact from inside takes detail::perpendicular(axis) as its radial
   * direction.
   */
  inline WallProximity<3> cylinder_proximity(const Cylinder &c, const Vector<3> &x)
  {
    WallProximity<3> p;
    const Vector<3>  d = x - c.base_centre;
    // Axial coordinate s and the radial offset of x from the axis.
    const double    s      = d.dot(c.axis);
    const Vector<3> radial = d - s * c.axis;
    const double    rho    = radial.norm();
    // Unit radial direction; arbitrary but fixed on the axis.
    const Vector<3> u = rho > std::numeric_limits<double>::min() ? Vector<3>(radial / rho)
                                                                 : detail::perpendicular(c.axis);

    // On the surface point (z, theta) the squared distance is
    // (s - z)^2 + rho^2 + R^2 - 2 rho R cos(theta - theta_x): it separates, and
    // is least at theta = theta_x and z = s clamped to [0, height], from either
    // side.
    const double z  = std::clamp(s, 0.0, c.height);
    p.closest_point = c.base_centre + z * c.axis + c.radius * u;

    // x - closest = dz axis + dr u with axis and u orthonormal.
    const double dz = s - z;
    const double dr = rho - c.radius;
    p.distance      = std::hypot(dz, dr);
    if (p.distance > 0.0)
      p.normal = (dz * c.axis + dr * u) / p.distance;
    else
      p.normal = c.contact_from_inside ? Vector<3>(-u) : u;

    p.found = c.contact_from_inside ? rho <= c.radius : rho >= c.radius;
    return p;
  }
} // namespace dem::walls
