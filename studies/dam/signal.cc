#include <studies/dam/signal.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace studies::dam
{
  std::vector<double> differentiate(const std::vector<double> &v, const double dt)
  {
    const std::size_t   n = v.size();
    std::vector<double> a(n, 0.0);
    if (n < 2)
      return a;
    a.front() = (v[1] - v[0]) / dt;
    a.back()  = (v[n - 1] - v[n - 2]) / dt;
    for (std::size_t k = 1; k + 1 < n; ++k)
      a[k] = (v[k + 1] - v[k - 1]) / (2 * dt);
    return a;
  }

  namespace
  {
    /// One pass of the biquad y_n = b0 x_n + b1 x_{n-1} + b2 x_{n-2} - a1 y_{n-1} - a2 y_{n-2},
    /// the history before the first sample steady at x_0 (the filter's DC gain is 1).
    void biquad(std::vector<double> &x, const double b0, const double b1, const double b2, const double a1,
                const double a2)
    {
      if (x.empty())
        return;
      double x1 = x[0], x2 = x[0], y1 = x[0], y2 = x[0];
      for (double &s : x)
        {
          const double y = b0 * s + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
          x2             = x1;
          x1             = s;
          y2             = y1;
          y1             = y;
          s              = y;
        }
    }
  } // namespace

  std::vector<double> low_pass(const std::vector<double> &x, const double dt, const double cutoff)
  {
    if (!(cutoff > 0) || !(cutoff * 2 * dt < 1))
      throw std::invalid_argument(
          "low-pass filter: the cut-off must lie between 0 and the Nyquist frequency " +
          std::to_string(0.5 / dt) + " Hz");
    // Bilinear transform of H(s) = 1 / (s^2 + sqrt(2) s + 1), s = (z - 1) / (K (z + 1))
    // with K = tan(pi fc dt), the cut-off prewarped (e.g. Oppenheim and Schafer,
    // Discrete-Time Signal Processing, section 7.1).
    const double        K = std::tan(M_PI * cutoff * dt), r = std::sqrt(2.0);
    const double        d  = 1 + r * K + K * K;
    const double        b0 = K * K / d, b1 = 2 * b0, b2 = b0;
    const double        a1 = 2 * (K * K - 1) / d, a2 = (1 - r * K + K * K) / d;
    std::vector<double> y = x;
    biquad(y, b0, b1, b2, a1, a2);
    std::reverse(y.begin(), y.end());
    biquad(y, b0, b1, b2, a1, a2);
    std::reverse(y.begin(), y.end());
    return y;
  }

  std::vector<double> amplitude_spectrum(const std::vector<double> &x, const double dt,
                                         const std::vector<double> &f)
  {
    std::vector<double> a(f.size());
    for (std::size_t j = 0; j < f.size(); ++j)
      {
        // The phase advanced by a rotation per sample (no sin/cos per term).
        const double w = 2 * M_PI * f[j] * dt;
        const double c = std::cos(w), s = std::sin(w);
        double       re = 0, im = 0, pc = 1, ps = 0;
        for (std::size_t k = 0; k < x.size(); ++k)
          {
            re += x[k] * pc;
            im -= x[k] * ps;
            const double nc = pc * c - ps * s;
            ps              = ps * c + pc * s;
            pc              = nc;
            if ((k & 1023) == 1023) // renormalise the rotation
              {
                const double m = std::hypot(pc, ps);
                pc /= m;
                ps /= m;
              }
          }
        a[j] = dt * std::hypot(re, im);
      }
    return a;
  }

  std::vector<double> konno_ohmachi(const std::vector<double> &f, const std::vector<double> &y,
                                    const double b)
  {
    std::vector<double> s(y.size(), 0.0);
    for (std::size_t k = 0; k < f.size(); ++k)
      {
        double sum = 0, weights = 0;
        for (std::size_t j = 0; j < f.size(); ++j)
          {
            const double x = b * std::log10(f[j] / f[k]);
            const double w = std::abs(x) < 1e-12 ? 1.0 : std::pow(std::sin(x) / x, 4);
            sum += w * y[j];
            weights += w;
          }
        s[k] = sum / weights;
      }
    return s;
  }

  double peak(const std::vector<double> &x)
  {
    double p = 0;
    for (const double v : x)
      p = std::max(p, std::abs(v));
    return p;
  }

  SpectralRatio spectral_ratio(const std::vector<double> &response, const std::vector<double> &input,
                               const double dt, const double f0, const double f1, const int n, const double b,
                               const double floor)
  {
    if (!(f0 > 0) || !(f1 > f0))
      throw std::invalid_argument("spectral ratio: frequencies 0 < f0 < f1");
    if (response.size() != input.size())
      throw std::invalid_argument("spectral ratio: the response and the input must be sampled together");
    SpectralRatio r;
    for (int k = 0; k < n; ++k)
      r.frequency.push_back(f0 + (f1 - f0) * k / std::max(1, n - 1));
    const auto   out = konno_ohmachi(r.frequency, amplitude_spectrum(response, dt, r.frequency), b);
    const auto   in  = konno_ohmachi(r.frequency, amplitude_spectrum(input, dt, r.frequency), b);
    const double top = in.empty() ? 0 : *std::max_element(in.begin(), in.end());
    r.ratio.assign(r.frequency.size(), 0.0);
    for (std::size_t k = 0; k < r.frequency.size(); ++k)
      if (in[k] > floor * top && in[k] > 0)
        {
          r.ratio[k] = out[k] / in[k];
          if (r.ratio[k] > r.peak_ratio)
            {
              r.peak_ratio     = r.ratio[k];
              r.peak_frequency = r.frequency[k];
            }
        }
    r.fundamental = fundamental_frequency(r.frequency, r.ratio);
    return r;
  }

  double fundamental_frequency(const std::vector<double> &frequency, const std::vector<double> &ratio,
                               const double share)
  {
    if (frequency.size() != ratio.size())
      throw std::invalid_argument("fundamental frequency: as many ratios as frequencies");
    const double largest = ratio.empty() ? 0 : *std::max_element(ratio.begin(), ratio.end());
    if (!(largest > 0))
      return 0;
    const std::size_t n = ratio.size();
    for (std::size_t k = 0; k < n; ++k)
      {
        const bool above_left  = k == 0 || ratio[k] >= ratio[k - 1];
        const bool above_right = k + 1 == n || ratio[k] >= ratio[k + 1];
        if (ratio[k] >= share * largest && above_left && above_right)
          return frequency[k];
      }
    return frequency[std::max_element(ratio.begin(), ratio.end()) - ratio.begin()];
  }
} // namespace studies::dam
