#include <studies/common/curve_measures.h>
#include <studies/common/stage_loop.h>
#include <studies/compression/compression_results.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace studies::compression
{
  namespace
  {
    constexpr double degrees = 180.0 / 3.14159265358979323846;

    /// Mobilised friction angle of the circle (sigma_1, sigma_3), no cohesion.
    double friction_angle(const double sigma_1, const double sigma_3)
    {
      const double sum = sigma_1 + sigma_3;
      return sum > 0 ? std::asin(std::clamp((sigma_1 - sigma_3) / sum, -1.0, 1.0)) * degrees
                     : std::numeric_limits<double>::quiet_NaN();
    }
  } // namespace

  TestResults analyse(const Curves &c, const double critical_share, const double window,
                      const double modulus_strain)
  {
    const std::size_t n = c.axial_strain.size();
    if (n < 2 || c.lateral_strain.size() != n || c.volumetric_strain.size() != n ||
        c.axial_stress.size() != n || c.lateral_stress.size() != n)
      throw std::invalid_argument("a compression test needs at least two rows of equal length");
    TestResults         r;
    std::vector<double> q(n);
    for (std::size_t k = 0; k < n; ++k)
      q[k] = c.axial_stress[k] - c.lateral_stress[k];

    const std::size_t peak = std::max_element(q.begin(), q.end()) - q.begin();
    r.peak_deviator        = q[peak];
    r.axial_strain_at_peak = c.axial_strain[peak];
    r.peak_friction_angle  = friction_angle(c.axial_stress[peak], c.lateral_stress[peak]);
    r.peak_axial_stress    = c.axial_stress[peak];
    r.peak_lateral_stress  = c.lateral_stress[peak];

    // Critical state: mean stresses over the last share of the axial strain.
    const double from = c.axial_strain.back() -
                        critical_share * (c.axial_strain.back() - c.axial_strain.front());
    double s1 = 0, s3 = 0, count = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (c.axial_strain[k] >= from)
        {
          s1 += c.axial_stress[k];
          s3 += c.lateral_stress[k];
          count += 1;
        }
    r.critical_axial_stress   = s1 / count;
    r.critical_lateral_stress = s3 / count;
    r.critical_deviator       = (s1 - s3) / count;
    r.critical_friction_angle = friction_angle(s1 / count, s3 / count);

    // Secant modulus and Poisson's ratio at half the peak deviator.
    const double half = q[0] + 0.5 * (r.peak_deviator - q[0]);
    std::size_t  k50  = 1;
    while (k50 < peak && q[k50] < half)
      ++k50;
    const double t  = q[k50] > q[k50 - 1] ? std::clamp((half - q[k50 - 1]) / (q[k50] - q[k50 - 1]), 0.0, 1.0)
                                          : 1.0;
    auto         at = [&](const std::vector<double> &v) { return v[k50 - 1] + t * (v[k50] - v[k50 - 1]); };
    const double de = at(c.axial_strain) - c.axial_strain[0];
    r.secant_modulus_50        = de > 0 ? (half - q[0]) / de : std::numeric_limits<double>::quiet_NaN();
    r.poisson_ratio_50         = de > 0 ? -(at(c.lateral_strain) - c.lateral_strain[0]) / de
                                        : std::numeric_limits<double>::quiet_NaN();
    r.secant_modulus_at_strain = secant_modulus_at_strain(c.axial_strain, q, modulus_strain);

    // Dilatancy: the least slope of eps_v against eps_a over the windows.
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < n; ++k)
      {
        std::vector<double> x, y;
        for (std::size_t j = k; j < n && c.axial_strain[j] <= c.axial_strain[k] + window; ++j)
          {
            x.push_back(c.axial_strain[j]);
            y.push_back(c.volumetric_strain[j]);
          }
        if (x.size() < 3 || x.back() - x.front() < 0.5 * window)
          continue;
        least = std::min(least, fit_line(x, y).second);
      }
    r.dilatancy_angle           = std::isfinite(least)
                                      ? std::asin(std::clamp(-least / (2 - least), -1.0, 1.0)) * degrees
                                      : std::numeric_limits<double>::quiet_NaN();
    r.final_volumetric_strain   = c.volumetric_strain.back();
    r.largest_volumetric_strain = *std::max_element(c.volumetric_strain.begin(), c.volumetric_strain.end());
    return r;
  }

  std::vector<CycleResult> analyse_cycles(const std::vector<int> &cycle, const std::vector<double> &q,
                                          const std::vector<double> &e, const std::vector<double> &ev,
                                          const bool stress_controlled, const std::vector<double> &mean)
  {
    std::vector<CycleResult> out;
    const std::size_t        n = std::min({cycle.size(), q.size(), e.size(), ev.size()});
    for (std::size_t begin = 0; begin < n;)
      {
        std::size_t end = begin;
        while (end < n && cycle[end] == cycle[begin])
          ++end;
        if (cycle[begin] > 0 && end - begin >= 4)
          {
            CycleResult c;
            c.cycle             = cycle[begin];
            const auto &control = stress_controlled ? q : e;
            std::size_t hi = begin, lo = begin;
            for (std::size_t k = begin; k < end; ++k)
              {
                if (control[k] > control[hi])
                  hi = k;
                if (control[k] < control[lo])
                  lo = k;
              }
            c.deviator_maximum   = *std::max_element(q.begin() + begin, q.begin() + end);
            c.deviator_minimum   = *std::min_element(q.begin() + begin, q.begin() + end);
            c.axial_strain_range = e[hi] - e[lo];
            const double dq      = q[hi] - q[lo];
            c.secant_modulus     = c.axial_strain_range != 0 ? dq / c.axial_strain_range
                                                             : std::numeric_limits<double>::quiet_NaN();
            // Loop area by the trapezoidal rule, closed from the last row to the first.
            double area = 0;
            for (std::size_t k = begin; k < end; ++k)
              {
                const std::size_t next = k + 1 < end ? k + 1 : begin;
                area += 0.5 * (q[k] + q[next]) * (e[next] - e[k]);
              }
            const double energy = 0.5 * (0.5 * dq) * (0.5 * c.axial_strain_range);
            c.damping_ratio = energy != 0 ? std::abs(area) / (4 * 3.14159265358979323846 * std::abs(energy))
                                          : std::numeric_limits<double>::quiet_NaN();
            c.accumulated_axial_strain      = e[end - 1];
            c.accumulated_volumetric_strain = ev[end - 1];
            c.axial_strain_maximum          = *std::max_element(e.begin() + begin, e.begin() + end);
            c.axial_strain_minimum          = *std::min_element(e.begin() + begin, e.begin() + end);
            if (mean.size() >= end)
              {
                c.mean_stress_end     = mean[end - 1];
                c.mean_stress_minimum = *std::min_element(mean.begin() + begin, mean.begin() + end);
              }
            out.push_back(c);
          }
        begin = end;
      }
    return out;
  }

  MohrCoulomb fit_mohr_coulomb(const std::vector<double> &sigma_1, const std::vector<double> &sigma_3)
  {
    std::vector<double> s, t;
    for (std::size_t k = 0; k < std::min(sigma_1.size(), sigma_3.size()); ++k)
      {
        s.push_back(0.5 * (sigma_1[k] + sigma_3[k]));
        t.push_back(0.5 * (sigma_1[k] - sigma_3[k]));
      }
    const auto   line = fit_line(s, t);
    MohrCoulomb  mc;
    const double phi  = std::asin(std::clamp(line.second, -1.0, 1.0));
    mc.friction_angle = std::isnan(line.second) ? line.second : phi * degrees;
    mc.cohesion       = std::isnan(line.second) ? line.second : line.first / std::cos(phi);
    return mc;
  }
} // namespace studies::compression
