// Plane polygons given by their vertices.
#pragma once

#include <cstddef>
#include <vector>

namespace dem
{
  /// True if p lies inside the polygon (even-odd rule of a ray along +x);
  /// any point type with [0] and [1].
  template <typename Point>
  bool inside_polygon(const std::vector<Point> &polygon, const Point &p)
  {
    bool in = false;
    for (std::size_t k = 0, l = polygon.size() - 1; k < polygon.size(); l = k++)
      {
        const Point &a = polygon[k], &b = polygon[l];
        if ((a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
          in = !in;
      }
    return in;
  }
} // namespace dem
