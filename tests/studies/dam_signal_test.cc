// The pieces of the dam study that have closed forms: the section's geometry
// and shear-beam period, and the processing of the accelerometers (the
// derivative, the zero-phase low-pass filter, amplitude spectra).
#include <studies/dam/dam_section.h>
#include <studies/dam/signal.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

using namespace studies::dam;

namespace
{
  std::vector<double> sine(const double f, const double dt, const std::size_t n, const double phase = 0)
  {
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k)
      x[k] = std::sin(2 * M_PI * f * k * dt + phase);
    return x;
  }

  /// The amplitude of a sine from its root mean square over the middle half
  /// (away from the filter's ends; whole periods there).
  double middle_amplitude(const std::vector<double> &x)
  {
    double sum = 0;
    for (std::size_t k = x.size() / 4; k < x.size() - x.size() / 4; ++k)
      sum += x[k] * x[k];
    return std::sqrt(2 * sum / static_cast<double>(x.size() - 2 * (x.size() / 4)));
  }
} // namespace

TEST(DamSection, GeometryAndShearBeamPeriod)
{
  DamSection s;
  s.height            = 10;
  s.crest_width       = 4;
  s.upstream_slope    = 1.5;
  s.downstream_slope  = 2;
  s.foundation_length = 3;
  EXPECT_DOUBLE_EQ(s.upstream_toe(), -17);
  EXPECT_DOUBLE_EQ(s.downstream_toe(), 22);
  EXPECT_DOUBLE_EQ(s.left(), -20);
  EXPECT_DOUBLE_EQ(s.area(), 10 * (4 + 39) / 2.0);
  EXPECT_NEAR(s.upstream_angle(), 33.690, 1e-3);
  const auto profile = s.profile();
  EXPECT_NEAR(profile.area(), s.area(), 1e-9);
  EXPECT_DOUBLE_EQ(profile.surface_at(0), 10);
  EXPECT_DOUBLE_EQ(profile.surface_at(12), 5);
  EXPECT_DOUBLE_EQ(profile.surface_at(-19), 0);
  // T1 = 2.61 H / V_s (Dakoulas and Gazetas 1985).
  EXPECT_NEAR(s.shear_beam_period(100) / (10 / 100.0), 2.6128, 1e-4);
  s.upstream_slope = 0.4;
  try
    {
      s.check();
      ADD_FAILURE() << "a face of 1:0.4 was accepted";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("upstream slope"), std::string::npos) << e.what();
    }
}

TEST(DamSignal, DerivativeOfASine)
{
  const double f = 2, dt = 1e-3;
  const auto   v = sine(f, dt, 2000);
  const auto   a = differentiate(v, dt);
  const double w = 2 * M_PI * f;
  for (std::size_t k = 1; k + 1 < v.size(); k += 97)
    EXPECT_NEAR(a[k], w * std::cos(w * k * dt), w * w * w * dt * dt) << k;
}

TEST(DamSignal, LowPassGainAndNoPhase)
{
  const double dt = 0.005, fc = 20;
  // Far below the cut-off: unchanged, no shift (zero phase).
  const auto slow     = sine(1, dt, 4000);
  const auto filtered = low_pass(slow, dt, fc);
  for (std::size_t k = 1000; k < 3000; k += 101)
    EXPECT_NEAR(filtered[k], slow[k], 2e-4) << k;
  // At the cut-off: the gain squared of a second-order Butterworth, 1/2.
  EXPECT_NEAR(middle_amplitude(low_pass(sine(fc, dt, 4000, 0.3), dt, fc)), 0.5, 0.005);
  // At twice the cut-off: the bilinear transform's gain squared,
  // 1 / (1 + (tan(2 pi fc dt) / tan(pi fc dt))^4), about 1/26 here.
  const double twice = middle_amplitude(low_pass(sine(2 * fc, dt, 4000, 0.3), dt, fc));
  const double ratio = std::tan(2 * M_PI * fc * dt) / std::tan(M_PI * fc * dt);
  EXPECT_NEAR(twice, 1 / (1 + std::pow(ratio, 4)), 0.02 / (1 + std::pow(ratio, 4)));
  EXPECT_THROW(low_pass(slow, dt, 100), std::invalid_argument); // the Nyquist frequency
}

TEST(DamSignal, SpectrumAndRatioOfASine)
{
  // A sine of amplitude A over N samples: |X(f)| = A N dt / 2 at its own
  // frequency (f a multiple of 1 / (N dt)), nothing at the others.
  const double        dt = 0.01, f = 5, A = 3;
  const auto          x = sine(f, dt, 1000);
  std::vector<double> xa(x.size());
  for (std::size_t k = 0; k < x.size(); ++k)
    xa[k] = A * x[k];
  const auto X = amplitude_spectrum(xa, dt, {f, 3, 7});
  EXPECT_NEAR(X[0], A * 1000 * dt / 2, 1e-6 * A * 1000 * dt);
  EXPECT_LT(X[1], 1e-6 * X[0]);
  EXPECT_LT(X[2], 1e-6 * X[0]);
  // Far from the sine's frequency the input has no energy: no ratio there.
  const auto r = spectral_ratio(xa, x, dt, 1, 10, 50);
  EXPECT_EQ(r.ratio.front(), 0);
  EXPECT_EQ(r.ratio.back(), 0);
}

TEST(DamSignal, TransferFunctionOfATwoTapFilter)
{
  // A broadband input through y_k = x_k + x_{k-1}, whose gain is
  // |H(f)| = 2 |cos(pi f dt)|: the ratio of the smoothed spectra follows it.
  const double        dt = 0.005;
  std::vector<double> x(8000), y(8000);
  std::uint64_t       state = 12345;
  for (auto &v : x)
    {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      v     = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
    }
  for (std::size_t k = 0; k < x.size(); ++k)
    y[k] = x[k] + (k ? x[k - 1] : 0.0);
  const auto r = spectral_ratio(y, x, dt, 2, 40, 300);
  for (std::size_t k = 0; k < r.frequency.size(); k += 37)
    EXPECT_NEAR(r.ratio[k], 2 * std::cos(M_PI * r.frequency[k] * dt), 0.05) << r.frequency[k];
}

TEST(DamSignal, KonnoOhmachiWindowAndAPeak)
{
  // The window's first zero lies at b log10(f / fc) = pi: a spike there adds
  // nothing at fc, and something nearer.
  {
    const double        b = 20, fc = 5, zero = fc * std::pow(10, M_PI / b);
    std::vector<double> f{fc, 0.5 * (fc + zero), zero}, spike{0, 0, 1};
    const auto          s = konno_ohmachi(f, spike, b);
    EXPECT_NEAR(s[0], 0, 1e-30);
    EXPECT_GT(s[1], 0);
  }
  // A resonance peak keeps its frequency and loses height.
  std::vector<double> f, resonance;
  for (int k = 0; k <= 400; ++k)
    {
      f.push_back(1 + 19.0 * k / 400);
      const double x = f.back() / 6;
      resonance.push_back(1 / std::sqrt((1 - x * x) * (1 - x * x) + 0.01 * x * x)); // damping 5 %
    }
  const auto  s   = konno_ohmachi(f, resonance);
  std::size_t top = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k] > s[top])
      top = k;
  EXPECT_NEAR(f[top], 6, 0.15);
  EXPECT_LT(s[top], 10.0);
  EXPECT_GT(s[top], 2.0);
}

// The fundamental of a transfer function is its first resonance: of two
// humps of nearly the same height the lower one, of a lower first hump
// (below 90 % of the largest) the higher one, of a single hump its top.
TEST(DamSignal, FundamentalIsTheFirstResonance)
{
  std::vector<double> f, two, low_first, one;
  auto                hump = [](const double x, const double at, const double height) {
    return height * std::exp(-0.5 * (x - at) * (x - at));
  };
  for (int k = 0; k <= 400; ++k)
    {
      const double x = 0.05 * k;
      f.push_back(x);
      two.push_back(0.5 + hump(x, 5, 2.3) + hump(x, 10, 2.5));
      low_first.push_back(0.5 + hump(x, 5, 1.5) + hump(x, 10, 2.5));
      one.push_back(0.5 + hump(x, 7, 3));
    }
  EXPECT_NEAR(fundamental_frequency(f, two), 5, 0.051);
  EXPECT_NEAR(fundamental_frequency(f, low_first), 10, 0.051);
  EXPECT_NEAR(fundamental_frequency(f, one), 7, 0.051);
  EXPECT_EQ(fundamental_frequency(f, std::vector<double>(f.size(), 0.0)), 0);
  EXPECT_THROW(fundamental_frequency(f, one.empty() ? one : std::vector<double>(3, 1.0)),
               std::invalid_argument);
}
