#include <studies/tunnel/trough.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace studies::tunnel
{
  double GaussianTrough::volume() const { return std::sqrt(2 * M_PI) * width * maximum; }

  double GaussianTrough::at(const double x) const
  {
    const double u = (x - centre) / width;
    return maximum * std::exp(-0.5 * u * u);
  }

  double trough_area(const std::vector<double> &x, const std::vector<double> &s)
  {
    if (x.size() != s.size())
      throw std::invalid_argument("trough_area: as many settlements as points");
    double a = 0;
    for (std::size_t k = 1; k < x.size(); ++k)
      a += 0.5 * (s[k] + s[k - 1]) * (x[k] - x[k - 1]);
    return a;
  }

  GaussianTrough fit_gaussian_trough(const std::vector<double> &x, const std::vector<double> &s)
  {
    if (x.size() != s.size())
      throw std::invalid_argument("fit_gaussian_trough: as many settlements as points");
    if (x.size() < 4)
      throw std::invalid_argument("fit_gaussian_trough: at least four points");
    const double largest = *std::max_element(s.begin(), s.end());
    if (!(largest > 0))
      throw std::invalid_argument("fit_gaussian_trough: no settlement above zero");
    // The start: the centre and spread of the settlements above a fifth of the largest.
    double sum = 0, first = 0, second = 0;
    for (std::size_t k = 0; k < x.size(); ++k)
      if (s[k] > 0.2 * largest)
        {
          sum += s[k];
          first += s[k] * x[k];
        }
    const double centre = first / sum;
    for (std::size_t k = 0; k < x.size(); ++k)
      if (s[k] > 0.2 * largest)
        second += s[k] * (x[k] - centre) * (x[k] - centre);
    const double lowest  = *std::min_element(x.begin(), x.end()),
                 highest = *std::max_element(x.begin(), x.end());
    const double span    = highest - lowest;
    // A Gaussian cut at a fifth of its height has a variance 0.78 i^2.
    double          w = std::sqrt(second / sum / 0.78);
    Eigen::Vector3d p(largest, std::max(w, 1e-6 * span), centre);
    auto            misfit = [&](const Eigen::Vector3d &q) {
      double r = 0;
      for (std::size_t k = 0; k < x.size(); ++k)
        {
          const double u = (x[k] - q[2]) / q[1];
          const double e = s[k] - q[0] * std::exp(-0.5 * u * u);
          r += e * e;
        }
      return r;
    };
    double         lambda = 1e-3, r = misfit(p);
    GaussianTrough t;
    for (t.iterations = 0; t.iterations < 200; ++t.iterations)
      {
        Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
        Eigen::Vector3d b = Eigen::Vector3d::Zero();
        for (std::size_t k = 0; k < x.size(); ++k)
          {
            const double    u = (x[k] - p[2]) / p[1], g = std::exp(-0.5 * u * u);
            const double    e = s[k] - p[0] * g;
            Eigen::Vector3d J(g, p[0] * g * u * u / p[1], p[0] * g * u / p[1]);
            A += J * J.transpose();
            b += J * e;
          }
        bool stepped = false;
        for (int tries = 0; tries < 30 && !stepped; ++tries)
          {
            Eigen::Matrix3d M = A;
            M.diagonal() *= 1 + lambda;
            const Eigen::Vector3d d = M.ldlt().solve(b);
            Eigen::Vector3d       q = p + d;
            q[1]                    = std::abs(q[1]);
            // A trough centred within the points, no wider than they spread.
            const bool   inside = q[1] > 1e-6 * span && q[1] <= span && q[2] >= lowest && q[2] <= highest;
            const double rq     = inside ? misfit(q) : r;
            if (rq < r)
              {
                const bool small = d.cwiseAbs().maxCoeff() <= 1e-12 * (1 + p.cwiseAbs().maxCoeff()) ||
                                   r - rq <= 1e-15 * r;
                p       = q;
                r       = rq;
                lambda  = std::max(lambda / 10, 1e-12);
                stepped = true;
                if (small)
                  t.converged = true;
              }
            else
              lambda *= 10;
          }
        if (!stepped)
          t.converged = true; // no step lowers the misfit: at its least
        if (t.converged)
          break;
      }
    t.maximum = p[0];
    t.width   = p[1];
    t.centre  = p[2];
    t.rms     = std::sqrt(r / x.size());
    return t;
  }
} // namespace studies::tunnel
