// The pieces of the tunnel study with closed forms: Peck's Gaussian trough
// fitted to settlements (exact without noise, within 1 % with it), its
// volume sqrt(2 pi) i S_max against the trapezoidal area, and the ground's
// checks.
#include <studies/tunnel/trough.h>
#include <studies/tunnel/tunnel_ground.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

using namespace studies::tunnel;

namespace
{
  /// Settlements of a Gaussian trough at 81 points over +- 5 i, with uniform
  /// noise of +- `noise` times S_max from a fixed seed.
  void synthetic(const double maximum, const double width, const double centre, const double noise,
                 std::vector<double> &x, std::vector<double> &s)
  {
    std::mt19937                           random(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k <= 80; ++k)
      {
        x.push_back(centre + width * (-5 + 0.125 * k));
        const double v = (x.back() - centre) / width;
        s.push_back(maximum * std::exp(-0.5 * v * v) + noise * maximum * u(random));
      }
  }
} // namespace

TEST(GaussianTrough, ExactWithoutNoise)
{
  std::vector<double> x, s;
  synthetic(0.025, 4.2, 0.7, 0, x, s);
  const auto t = fit_gaussian_trough(x, s);
  EXPECT_TRUE(t.converged);
  EXPECT_NEAR(t.maximum, 0.025, 1e-9 * 0.025);
  EXPECT_NEAR(t.width, 4.2, 1e-8 * 4.2);
  EXPECT_NEAR(t.centre, 0.7, 1e-8 * 4.2);
  EXPECT_LT(t.rms, 1e-12);
  // The volume against the area under the points (the tails beyond 5 i
  // hold 6e-7 of it; the trapezoidal rule errs by about h^2 / 12 of the
  // curvature).
  EXPECT_NEAR(t.volume(), std::sqrt(2 * M_PI) * 4.2 * 0.025, 1e-12);
  EXPECT_NEAR(trough_area(x, s) / t.volume(), 1, 1e-5);
  EXPECT_NEAR(t.at(0.7 + 4.2), 0.025 * std::exp(-0.5), 1e-12); // the inflection point
}

TEST(GaussianTrough, WithinOnePercentWithNoise)
{
  // Noise of +- 3 % of the largest settlement at every gauge.
  std::vector<double> x, s;
  synthetic(0.012, 7.5, -1.3, 0.03, x, s);
  const auto t = fit_gaussian_trough(x, s);
  EXPECT_NEAR(t.maximum / 0.012, 1, 0.01);
  EXPECT_NEAR(t.width / 7.5, 1, 0.01);
  EXPECT_NEAR(t.centre, -1.3, 0.01 * 7.5);
  // The misfit is the noise's: a uniform noise of +- a has rms a / sqrt(3).
  EXPECT_NEAR(t.rms / (0.03 * 0.012 / std::sqrt(3.0)), 1, 0.25);
}

TEST(GaussianTrough, BadPointsAreRefused)
{
  EXPECT_THROW(fit_gaussian_trough({0, 1, 2}, {1, 2, 1}), std::invalid_argument);
  EXPECT_THROW(fit_gaussian_trough({0, 1, 2, 3}, {1, 2, 1}), std::invalid_argument);
  EXPECT_THROW(fit_gaussian_trough({0, 1, 2, 3}, {0, -1, 0, 0}), std::invalid_argument);
  EXPECT_THROW(trough_area({0, 1}, {1}), std::invalid_argument);
}

TEST(TunnelGround, GeometryAndChecks)
{
  TunnelGround g;
  g.diameter     = 6;
  g.cover        = 9;
  g.side         = 30;
  g.below_invert = 6;
  EXPECT_DOUBLE_EQ(g.height(), 21);
  EXPECT_DOUBLE_EQ(g.axis_y(), 9);
  EXPECT_DOUBLE_EQ(g.axis_depth(), 12);
  EXPECT_DOUBLE_EQ(g.profile().area(), 60 * 21);
  EXPECT_NO_THROW(g.check());
  auto message = [](TunnelGround bad) {
    try
      {
        bad.check();
      }
    catch (const std::invalid_argument &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  auto no_cover  = g;
  no_cover.cover = 0;
  EXPECT_EQ(message(no_cover).rfind("cover:", 0), 0u) << message(no_cover);
  EXPECT_NE(message(no_cover).find("cuts"), std::string::npos);
  auto narrow = g;
  narrow.side = 5;
  EXPECT_EQ(message(narrow).rfind("side distance:", 0), 0u);
  auto shallow         = g;
  shallow.below_invert = 2;
  EXPECT_EQ(message(shallow).rfind("depth below invert:", 0), 0u);
}
