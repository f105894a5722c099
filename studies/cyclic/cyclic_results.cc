#include <studies/cyclic/cyclic_results.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace studies::cyclic
{
  double first_loading_modulus(const std::vector<int> &cycle, const std::vector<double> &axial_strain,
                               const std::vector<double> &deviator)
  {
    const double nan   = std::numeric_limits<double>::quiet_NaN();
    std::size_t  first = cycle.size(), tip = cycle.size();
    for (std::size_t k = 0; k < cycle.size() && k < axial_strain.size() && k < deviator.size(); ++k)
      if (cycle[k] == 1)
        {
          if (first == cycle.size())
            first = tip = k;
          if (axial_strain[k] > axial_strain[tip])
            tip = k;
        }
      else if (first < cycle.size())
        break;
    if (first == cycle.size() || tip < first + 2)
      return nan;
    // Least squares of q against eps over [first, tip].
    const double n  = static_cast<double>(tip - first + 1);
    double       se = 0, sq = 0;
    for (std::size_t k = first; k <= tip; ++k)
      {
        se += axial_strain[k];
        sq += deviator[k];
      }
    const double me = se / n, mq = sq / n;
    double       see = 0, seq = 0;
    for (std::size_t k = first; k <= tip; ++k)
      {
        see += (axial_strain[k] - me) * (axial_strain[k] - me);
        seq += (axial_strain[k] - me) * (deviator[k] - mq);
      }
    return see > 0 ? seq / see : nan;
  }

  HardinDrnevich fit_hardin_drnevich(const std::vector<double> &strain_amplitude,
                                     const std::vector<double> &modulus_ratio,
                                     const std::vector<double> &damping_ratio)
  {
    HardinDrnevich      fit;
    std::vector<double> x, y, d;
    for (std::size_t k = 0; k < strain_amplitude.size() && k < modulus_ratio.size(); ++k)
      if (std::isfinite(strain_amplitude[k]) && strain_amplitude[k] > 0 && std::isfinite(modulus_ratio[k]))
        {
          x.push_back(strain_amplitude[k]);
          y.push_back(modulus_ratio[k]);
          d.push_back(k < damping_ratio.size() ? damping_ratio[k] : std::numeric_limits<double>::quiet_NaN());
        }
    if (x.empty())
      return fit;
    // The linearised estimate: 1/y - 1 = eps / eps_ref, least squares through
    // the origin over the points below 1 (a ratio at or above 1 says nothing
    // of eps_ref).
    double sxx = 0, sxz = 0;
    for (std::size_t k = 0; k < x.size(); ++k)
      if (y[k] > 0 && y[k] < 1)
        {
          sxx += x[k] * x[k];
          sxz += x[k] * (1 / y[k] - 1);
        }
    const double guess  = sxz > 0 ? sxx / sxz : *std::max_element(x.begin(), x.end());
    auto         misfit = [&](const double log_ref) {
      const double r = std::exp(log_ref);
      double       s = 0;
      for (std::size_t k = 0; k < x.size(); ++k)
        {
          const double e = y[k] - 1 / (1 + x[k] / r);
          s += e * e;
        }
      return s;
    };
    // Golden-section search on log eps_ref over four decades either side.
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double       a = std::log(guess) - 4 * std::log(10.0), b = std::log(guess) + 4 * std::log(10.0);
    double       c = b - g * (b - a), e = a + g * (b - a), fc = misfit(c), fe = misfit(e);
    for (int it = 0; it < 200 && b - a > 1e-12; ++it)
      if (fc < fe)
        {
          b  = e;
          e  = c;
          fe = fc;
          c  = b - g * (b - a);
          fc = misfit(c);
        }
      else
        {
          a  = c;
          c  = e;
          fc = fe;
          e  = a + g * (b - a);
          fe = misfit(e);
        }
    fit.reference_strain = std::exp(0.5 * (a + b));
    fit.modulus_rms      = std::sqrt(misfit(std::log(fit.reference_strain)) / static_cast<double>(x.size()));

    // D = D_min + (D_max - D_min) (1 - y): least squares in (1 - y).
    double n = 0, su = 0, sd = 0, suu = 0, sud = 0;
    for (std::size_t k = 0; k < x.size(); ++k)
      if (std::isfinite(d[k]))
        {
          const double u = 1 - y[k];
          n += 1;
          su += u;
          sd += d[k];
          suu += u * u;
          sud += u * d[k];
        }
    const double det = n * suu - su * su;
    if (n >= 2 && det > 0)
      {
        const double slope  = (n * sud - su * sd) / det;
        fit.damping_minimum = (sd - slope * su) / n;
        fit.damping_maximum = fit.damping_minimum + slope;
        if (fit.damping_minimum < 0)
          {
            // No negative damping: D = D_max (1 - E/E_max), through the origin.
            fit.damping_minimum = 0;
            fit.damping_maximum = suu > 0 ? sud / suu : 0.0;
          }
        double s = 0;
        for (std::size_t k = 0; k < x.size(); ++k)
          if (std::isfinite(d[k]))
            {
              const double r = d[k] - fit.damping(y[k]);
              s += r * r;
            }
        fit.damping_rms = std::sqrt(s / n);
      }
    return fit;
  }
} // namespace studies::cyclic
