#include <dem/clumps/mass_properties.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace dem
{
  template <int dim>
  MassProperties<dim> union_mass_properties(const std::vector<Pebble<dim>> &pebbles,
                                            const unsigned int              resolution)
  {
    if (pebbles.empty())
      throw std::invalid_argument("clump mass properties: no pebble");
    if (resolution < 8)
      throw std::invalid_argument("clump mass properties: the resolution must be at least 8 rows, "
                                  "not " +
                                  std::to_string(resolution));
    Vector<dim> lower = pebbles[0].centre, upper = pebbles[0].centre;
    for (const auto &p : pebbles)
      {
        if (!(p.radius > 0) || !p.centre.allFinite())
          throw std::invalid_argument("clump mass properties: a pebble with a radius that is not "
                                      "positive or a centre that is not finite");
        lower = lower.cwiseMin(p.centre - Vector<dim>::Constant(p.radius));
        upper = upper.cwiseMax(p.centre + Vector<dim>::Constant(p.radius));
      }
    // Coordinates relative to the box centre keep the second moments free of
    // cancellation.
    const Vector<dim> origin   = 0.5 * (lower + upper);
    const double      h        = (upper - lower).maxCoeff() / resolution;
    const double      row_area = std::pow(h, dim - 1); // the cross-section of a row

    // Rows: lines parallel to x through the centres of a grid of cells of side
    // h over the box's other sides, centred on the box.
    std::array<long, dim>   n_rows{};
    std::array<double, dim> first{};
    for (int d = 1; d < dim; ++d)
      {
        n_rows[d] = std::max(1L, static_cast<long>(std::ceil((upper[d] - lower[d]) / h)));
        first[d]  = -0.5 * n_rows[d] * h + 0.5 * h;
      }
    long total_rows = 1;
    for (int d = 1; d < dim; ++d)
      total_rows *= n_rows[d];

    std::vector<Vector<dim>> centre(pebbles.size());
    for (std::size_t k = 0; k < pebbles.size(); ++k)
      centre[k] = pebbles[k].centre - origin;

    double                                 s0 = 0;
    Vector<dim>                            s1 = Vector<dim>::Zero();
    Eigen::Matrix<double, dim, dim>        s2 = Eigen::Matrix<double, dim, dim>::Zero();
    std::vector<std::pair<double, double>> intervals;
    intervals.reserve(pebbles.size());
    Vector<dim> t = Vector<dim>::Zero();
    for (long row = 0; row < total_rows; ++row)
      {
        long rest = row;
        for (int d = 1; d < dim; ++d)
          {
            t[d] = first[d] + (rest % n_rows[d]) * h;
            rest /= n_rows[d];
          }
        intervals.clear();
        for (std::size_t k = 0; k < pebbles.size(); ++k)
          {
            double q = pebbles[k].radius * pebbles[k].radius;
            for (int d = 1; d < dim; ++d)
              q -= (t[d] - centre[k][d]) * (t[d] - centre[k][d]);
            if (q > 0)
              {
                const double half = std::sqrt(q);
                intervals.emplace_back(centre[k][0] - half, centre[k][0] + half);
              }
          }
        if (intervals.empty())
          continue;
        std::sort(intervals.begin(), intervals.end());
        // Moments of 1, x and x^2 along the row over the merged intervals.
        double a0 = 0, a1 = 0, a2 = 0;
        double a = intervals[0].first, b = intervals[0].second;
        for (std::size_t k = 1; k <= intervals.size(); ++k)
          {
            if (k < intervals.size() && intervals[k].first <= b)
              {
                b = std::max(b, intervals[k].second);
                continue;
              }
            a0 += b - a;
            a1 += 0.5 * (b * b - a * a);
            a2 += (b * b * b - a * a * a) / 3.0;
            if (k < intervals.size())
              {
                a = intervals[k].first;
                b = intervals[k].second;
              }
          }
        s0 += row_area * a0;
        s1[0] += row_area * a1;
        s2(0, 0) += row_area * a2;
        for (int d = 1; d < dim; ++d)
          {
            s1[d] += row_area * t[d] * a0;
            s2(0, d) += row_area * t[d] * a1;
            // The mean of y^2 over a cell [y - h/2, y + h/2] is y^2 + h^2/12.
            s2(d, d) += row_area * (t[d] * t[d] + h * h / 12.0) * a0;
            for (int e = d + 1; e < dim; ++e)
              s2(d, e) += row_area * t[d] * t[e] * a0;
          }
      }
    for (int d = 0; d < dim; ++d)
      for (int e = d + 1; e < dim; ++e)
        s2(e, d) = s2(d, e);

    MassProperties<dim> out;
    out.volume          = s0;
    const Vector<dim> c = s1 / s0;
    out.centroid        = origin + c;
    // Second moments about the centroid, C = int x x^T - V c c^T.
    const Eigen::Matrix<double, dim, dim> central = s2 - s0 * c * c.transpose();
    if constexpr (dim == 2)
      out.inertia(0, 0) = central(0, 0) + central(1, 1); // polar moment about z
    else
      out.inertia = central.trace() * Eigen::Matrix3d::Identity() - central;
    return out;
  }

  template MassProperties<2> union_mass_properties(const std::vector<Pebble<2>> &, unsigned int);
  template MassProperties<3> union_mass_properties(const std::vector<Pebble<3>> &, unsigned int);
} // namespace dem
