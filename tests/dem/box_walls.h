// Walls of an axis-aligned box for the DEM tests: four segments in 2D, six
// rectangular facets in 3D.
#pragma once

#include <dem/walls/wall.h>

#include <string>
#include <vector>

namespace dem::testing
{
  /**
   * The walls of the box [lower, upper]: for each axis a, the face at
   * lower[a] (named "lower <a>") and the face at upper[a] ("upper <a>"), in that
   * order, axis 0 first. `skip` names faces to leave out (e.g. {"upper 1"} for an
   * open top in 2D). Walls are two-sided, so the vertex order only fixes the
   * facet normal's sign.
   */
  template <int dim>
  std::vector<Wall<dim>> box_walls(const Vector<dim> &lower, const Vector<dim> &upper,
                                   const std::uint16_t material, const std::vector<std::string> &skip = {})
  {
    std::vector<Wall<dim>> out;
    for (int a = 0; a < dim; ++a)
      for (int side = 0; side < 2; ++side)
        {
          const std::string name    = std::string(side ? "upper " : "lower ") + std::to_string(a);
          bool              skipped = false;
          for (const auto &s : skip)
            skipped = skipped || s == name;
          if (skipped)
            continue;
          const double at = side ? upper[a] : lower[a];
          if constexpr (dim == 2)
            {
              const int b = 1 - a;
              Vector<2> p, q;
              p[a] = q[a] = at;
              p[b]        = lower[b];
              q[b]        = upper[b];
              out.emplace_back(name, WallShape<2>::Segment{p, q}, Vector<2>(0.5 * (p + q)), material);
            }
          else
            {
              const int              b = (a + 1) % 3, c = (a + 2) % 3;
              std::vector<Vector<3>> corners(4, Vector<3>::Zero());
              const double           bs[4]  = {lower[b], upper[b], upper[b], lower[b]};
              const double           cs[4]  = {lower[c], lower[c], upper[c], upper[c]};
              Vector<3>              centre = Vector<3>::Zero();
              for (int v = 0; v < 4; ++v)
                {
                  corners[v][a] = at;
                  corners[v][b] = bs[v];
                  corners[v][c] = cs[v];
                  centre += 0.25 * corners[v];
                }
              out.emplace_back(name, walls::make_convex_facet(corners), centre, material);
            }
        }
    return out;
  }
} // namespace dem::testing
