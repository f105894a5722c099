#include <dem/measure/gradation.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace dem
{
  GradationCurve::GradationCurve(std::vector<double> sizes, std::vector<double> weights)
  {
    if (sizes.size() != weights.size() || sizes.empty())
      throw std::invalid_argument("a gradation needs as many weights as sizes, and one grain");
    std::vector<std::size_t> order(sizes.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    for (std::size_t k = 0; k < sizes.size(); ++k)
      if (!(sizes[k] > 0) || !(weights[k] > 0) || !std::isfinite(sizes[k]) || !std::isfinite(weights[k]))
        throw std::invalid_argument("a gradation's sizes and weights must be positive");
    std::sort(order.begin(), order.end(), [&](const std::size_t a, const std::size_t b) {
      return sizes[a] < sizes[b] || (sizes[a] == sizes[b] && weights[a] < weights[b]);
    });
    double total = 0;
    for (const auto k : order)
      total += weights[k];
    double sum = 0;
    for (const auto k : order)
      {
        sum += weights[k];
        if (!sizes_.empty() && sizes_.back() == sizes[k])
          cumulative_.back() = sum / total;
        else
          {
            sizes_.push_back(sizes[k]);
            cumulative_.push_back(sum / total);
          }
      }
    cumulative_.back() = 1.0;
  }

  double GradationCurve::passing(const double d) const
  {
    const auto it = std::upper_bound(sizes_.begin(), sizes_.end(), d);
    return it == sizes_.begin() ? 0.0 : cumulative_[std::size_t(it - sizes_.begin()) - 1];
  }

  double GradationCurve::integral_log(const double a, const double b) const
  {
    if (!(b > a) || !(a > 0))
      return 0.0;
    // passing = cumulative_[k] on [sizes_[k], sizes_[k+1]), 0 below the first
    // size, 1 from the last one on.
    double sum = 0;
    for (std::size_t k = 0; k < sizes_.size(); ++k)
      {
        const double lo = std::max(a, sizes_[k]);
        const double hi = std::min(b, k + 1 < sizes_.size() ? sizes_[k + 1] : b);
        if (hi > lo)
          sum += cumulative_[k] * std::log(hi / lo);
      }
    return sum;
  }

  double hardin_relative_breakage(const GradationCurve &initial, const GradationCurve &current,
                                  const double lower_size)
  {
    if (!(lower_size > 0))
      throw std::invalid_argument("Hardin's relative breakage: the lower size must be positive");
    // Above the largest size of both curves b = 0: the integrals end there.
    const double top  = std::max(initial.max_size(), current.max_size());
    const double span = top > lower_size ? std::log(top / lower_size) : 0.0;
    // int b dlogD = span - int passing dlogD.
    const double potential = span - initial.integral_log(lower_size, top);
    if (!(potential > 0))
      throw std::invalid_argument(
          "Hardin's relative breakage: the initial gradation has no grain above the lower size");
    const double total = current.integral_log(lower_size, top) - initial.integral_log(lower_size, top);
    return total / potential;
  }

  double ultimate_fractal_passing(const double d, const double minimum_size, const double maximum_size,
                                  const double fractal_dimension)
  {
    if (d <= minimum_size)
      return 0.0;
    if (d >= maximum_size)
      return 1.0;
    const double a = 3.0 - fractal_dimension;
    return (std::pow(d, a) - std::pow(minimum_size, a)) /
           (std::pow(maximum_size, a) - std::pow(minimum_size, a));
  }

  double einav_breakage_index(const GradationCurve &initial, const GradationCurve &current,
                              const double minimum_size, const double fractal_dimension)
  {
    const double d_M = initial.max_size(), d_m = minimum_size;
    if (!(d_m > 0) || !(d_m < d_M))
      throw std::invalid_argument("Einav's breakage index: the minimum size must lie between 0 "
                                  "and the largest initial size");
    if (!(fractal_dimension > 0) || !(fractal_dimension < 3))
      throw std::invalid_argument("Einav's breakage index: the fractal dimension must lie in (0, 3)");
    // int_{d_m}^{d_M} F_u dlog d in closed form, with int d^a dlog d = d^a / a:
    // [(d_M^a - d_m^a) / a - d_m^a log(d_M / d_m)] / (d_M^a - d_m^a).
    const double a = 3.0 - fractal_dimension, pm = std::pow(d_m, a), pM = std::pow(d_M, a);
    const double ultimate  = ((pM - pm) / a - pm * std::log(d_M / d_m)) / (pM - pm);
    const double f0        = initial.integral_log(d_m, d_M);
    const double potential = ultimate - f0;
    if (!(potential > 0))
      throw std::invalid_argument("Einav's breakage index: the initial gradation is not coarser "
                                  "than the ultimate one");
    return (current.integral_log(d_m, d_M) - f0) / potential;
  }
} // namespace dem
