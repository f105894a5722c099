// Where the fragments of a crushed particle go inside it (docs/breakage.md).
#pragma once

#include <dem/core/dimension.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem
{
  /**
   * Equal fragments inside a parent of unit radius: their radius and the
   * offsets of their centres. Every fragment lies inside the parent
   * (|offset| + radius = 1) and the fragments touch without overlapping, so a
   * replacement creates no new overlap: a fragment overlaps a neighbour at most
   * as much as the parent did. The offsets sum to zero.
   *  - 2 fragments (2D and 3D): radius 1/2, offsets +-axis/2;
   *  - 3 discs (2D): radius 2 sqrt(3) - 3, centres at 1 - radius on an
   *    equilateral triangle, the first along the axis;
   *  - 4 spheres (3D): radius 1 / (1 + sqrt(3/2)), centres at 1 - radius on a
   *    regular tetrahedron, the first along the axis.
   */
  template <int dim>
  struct FragmentPattern
  {
    double                   radius = 0;
    std::vector<Vector<dim>> offsets;
  };

  /// The numbers of fragments fragment_pattern() knows in dimension dim.
  template <int dim>
  inline std::vector<unsigned int> fragment_counts()
  {
    return dim == 2 ? std::vector<unsigned int>{2, 3} : std::vector<unsigned int>{2, 4};
  }

  /// The pattern of n fragments turned so that the first lies along `axis`
  /// (normalised here; a zero axis means the x axis). Throws
  /// std::invalid_argument for a count not in fragment_counts<dim>().
  template <int dim>
  FragmentPattern<dim> fragment_pattern(const unsigned int n, Vector<dim> axis)
  {
    const double length = axis.norm();
    if (!(length > 0) || !axis.allFinite())
      axis = Vector<dim>::UnitX();
    else
      axis /= length;
    FragmentPattern<dim> p;
    if (n == 2)
      {
        p.radius  = 0.5;
        p.offsets = {Vector<dim>(0.5 * axis), Vector<dim>(-0.5 * axis)};
        return p;
      }
    if constexpr (dim == 2)
      if (n == 3)
        {
          // Three touching discs in the unit disc: (1 - r) sqrt(3) = 2 r.
          p.radius            = 2.0 * std::sqrt(3.0) - 3.0;
          const double    rho = 1.0 - p.radius;
          const Vector<2> normal(-axis[1], axis[0]);
          const double    c = -0.5, s = 0.5 * std::sqrt(3.0);
          p.offsets = {Vector<2>(rho * axis), Vector<2>(rho * (c * axis + s * normal)),
                       Vector<2>(rho * (c * axis - s * normal))};
          // The first offset balances the other two (zero sum to round-off).
          p.offsets[0] = -(p.offsets[1] + p.offsets[2]);
          return p;
        }
    if constexpr (dim == 3)
      if (n == 4)
        {
          // Regular tetrahedron of edge 2 r with vertices at 1 - r: edge =
          // (1 - r) sqrt(8/3), so r = 1 / (1 + sqrt(3/2)).
          p.radius         = 1.0 / (1.0 + std::sqrt(1.5));
          const double rho = 1.0 - p.radius;
          // An orthonormal frame (axis, b, c).
          const Vector<3> helper = std::abs(axis[0]) < 0.9 ? Vector<3>::UnitX() : Vector<3>::UnitY();
          const Vector<3> b      = axis.cross(helper).normalized();
          const Vector<3> c      = axis.cross(b);
          const double    h = -1.0 / 3.0, w = std::sqrt(8.0) / 3.0;
          p.offsets.push_back(rho * axis);
          for (int k = 0; k < 3; ++k)
            {
              const double t = 2.0 * pi * k / 3.0;
              p.offsets.push_back(rho * (h * axis + w * (std::cos(t) * b + std::sin(t) * c)));
            }
          p.offsets[0] = -(p.offsets[1] + p.offsets[2] + p.offsets[3]); // zero sum
          return p;
        }
    throw std::invalid_argument("a particle cannot be split into " + std::to_string(n) + " fragments in " +
                                std::to_string(dim) + "D (2 or 3 discs, 2 or 4 spheres)");
  }
} // namespace dem
