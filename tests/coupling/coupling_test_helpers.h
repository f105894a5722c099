// What the coupler's tests share.
#pragma once

#include <deal.II/base/point.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace coupling_test
{
  /// The message of the std::invalid_argument that f() throws ("" if none).
  template <typename F>
  std::string error_of(F &&f)
  {
    try
      {
        f();
      }
    catch (const std::invalid_argument &e)
      {
        return e.what();
      }
    return "";
  }

  /// Particle centres on a lattice filling the box [lower, upper]: hexagonal
  /// rows of `spacing` in 2D, simple cubic in 3D, half a spacing from the walls
  /// (touching them, to 1e-9 of a spacing).
  template <int dim>
  std::vector<dealii::Point<dim>> lattice(const dealii::Point<dim> &lower, const dealii::Point<dim> &upper,
                                          const double spacing)
  {
    std::vector<dealii::Point<dim>> points;
    if constexpr (dim == 2)
      {
        const double row = spacing * std::sqrt(3.0) / 2;
        for (unsigned int j = 0;; ++j)
          {
            const double y = lower[1] + spacing / 2 + j * row;
            if (y > upper[1] - spacing / 2 + 1e-9 * spacing)
              break;
            for (unsigned int i = 0;; ++i)
              {
                const double x = lower[0] + spacing / 2 + i * spacing + (j % 2) * spacing / 2;
                if (x > upper[0] - spacing / 2 + 1e-9 * spacing)
                  break;
                points.emplace_back(x, y);
              }
          }
      }
    else
      {
        const auto n = [&](unsigned int d) {
          return static_cast<unsigned int>((upper[d] - lower[d]) / spacing + 1e-9);
        };
        for (unsigned int k = 0; k < n(2); ++k)
          for (unsigned int j = 0; j < n(1); ++j)
            for (unsigned int i = 0; i < n(0); ++i)
              points.emplace_back(lower[0] + (i + 0.5) * spacing, lower[1] + (j + 0.5) * spacing,
                                  lower[2] + (k + 0.5) * spacing);
      }
    return points;
  }
} // namespace coupling_test
