#include <studies/slope/slip_surface.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace studies::slope
{
  std::vector<double> shear_strain(const std::vector<dem::Vector<2>> &reference,
                                   const std::vector<dem::Vector<2>> &current, const double reach)
  {
    if (reference.size() != current.size())
      throw std::invalid_argument("shear_strain: reference and current positions differ in number");
    if (!(reach > 0))
      throw std::invalid_argument("shear_strain: the reach must be above 0");
    // Buckets of side `reach` over the reference positions.
    auto key = [reach](const dem::Vector<2> &x) {
      return std::make_pair(static_cast<long long>(std::floor(x[0] / reach)),
                            static_cast<long long>(std::floor(x[1] / reach)));
    };
    auto hash = [](const std::pair<long long, long long> &k) {
      return std::hash<long long>()(k.first * 1000003LL ^ k.second);
    };
    std::unordered_map<std::pair<long long, long long>, std::vector<std::size_t>, decltype(hash)> buckets(
        reference.size() / 4 + 1, hash);
    for (std::size_t i = 0; i < reference.size(); ++i)
      buckets[key(reference[i])].push_back(i);
    std::vector<double> gamma(reference.size(), 0.0);
    for (std::size_t i = 0; i < reference.size(); ++i)
      {
        const auto           k = key(reference[i]);
        const dem::Vector<2> u = current[i] - reference[i];
        Eigen::Matrix2d      a = Eigen::Matrix2d::Zero(), b = Eigen::Matrix2d::Zero();
        std::size_t          n = 0;
        // Neighbours in the 3 x 3 buckets around, in order of index: the sums
        // do not depend on the buckets' order.
        std::vector<std::size_t> near;
        for (long long dx = -1; dx <= 1; ++dx)
          for (long long dy = -1; dy <= 1; ++dy)
            if (const auto it = buckets.find({k.first + dx, k.second + dy}); it != buckets.end())
              for (const auto j : it->second)
                if (j != i && (reference[j] - reference[i]).squaredNorm() <= reach * reach)
                  near.push_back(j);
        std::sort(near.begin(), near.end());
        for (const auto j : near)
          {
            const Eigen::Vector2d dx = reference[j] - reference[i];
            const Eigen::Vector2d du = current[j] - reference[j] - u;
            a += dx * dx.transpose();
            b += du * dx.transpose();
            ++n;
          }
        // At least three neighbours, not all on one line (the smaller
        // eigenvalue of the spread is a fair share of the larger).
        if (n < 3)
          continue;
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> spread(a);
        if (!(spread.eigenvalues()[0] > 1e-2 * spread.eigenvalues()[1]))
          continue;
        const Eigen::Matrix2d g   = b * a.inverse();
        const double          exx = g(0, 0), eyy = g(1, 1), exy = 0.5 * (g(0, 1) + g(1, 0));
        gamma[i] = std::sqrt((exx - eyy) * (exx - eyy) + 4 * exy * exy);
      }
    return gamma;
  }

  SlipSurface locate_slip_surface(const SlopeProfile &profile, const std::vector<dem::Vector<2>> &reference,
                                  const std::vector<double> &strain, const double width,
                                  const double fraction, const double skin)
  {
    if (reference.size() != strain.size())
      throw std::invalid_argument("locate_slip_surface: one strain per disc");
    if (!(width > 0) || !(fraction > 0) || !(skin >= 0))
      throw std::invalid_argument(
          "locate_slip_surface: a width and a fraction above 0, a skin of at least 0");
    SlipSurface s;
    if (strain.empty())
      return s;
    std::vector<double> sorted = strain;
    const auto          at     = static_cast<std::ptrdiff_t>(0.98 * (sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + at, sorted.end());
    s.threshold = fraction * sorted[at];
    if (!(s.threshold > 0))
      return s;
    const double left = profile.left(), right = profile.right();
    const auto   n = std::max<std::size_t>(1, static_cast<std::size_t>((right - left) / width + 1e-9));
    std::vector<std::ptrdiff_t> largest(n, -1);
    for (std::size_t i = 0; i < reference.size(); ++i)
      {
        const auto  &x = reference[i];
        const double f = std::floor((x[0] - left) / width);
        if (f < 0 || x[1] > profile.surface_at(x[0]) - skin)
          continue;
        auto &l = largest[std::min(n - 1, static_cast<std::size_t>(f))];
        if (l < 0 || strain[i] > strain[static_cast<std::size_t>(l)])
          l = static_cast<std::ptrdiff_t>(i);
      }
    for (const auto l : largest)
      if (l >= 0 && strain[static_cast<std::size_t>(l)] >= s.threshold)
        {
          const auto &x = reference[static_cast<std::size_t>(l)];
          s.points.push_back({x[0], x[1]});
          s.depth = std::max(s.depth, profile.surface_at(x[0]) - x[1]);
        }
    if (!s.points.empty())
      {
        s.left_end  = s.points.front();
        s.right_end = s.points.back();
      }
    return s;
  }
} // namespace studies::slope
