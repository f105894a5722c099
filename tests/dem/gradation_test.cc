// Gradation curves and breakage measures (dem/measure/gradation.h) against
// hand-computed cases.
#include <dem/measure/gradation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

using namespace dem;

namespace
{
  /// n grains of diameter d and equal mass.
  GradationCurve uniform(const double d, const std::size_t n = 10)
  {
    return GradationCurve(std::vector<double>(n, d), std::vector<double>(n, 1.0));
  }

  /// Half the mass at 1 mm, half at 0.5 mm.
  GradationCurve split_in_halves()
  {
    return GradationCurve({1e-3, 1e-3, 0.5e-3, 0.5e-3, 0.5e-3, 0.5e-3}, {1.0, 1.0, 0.5, 0.5, 0.5, 0.5});
  }
} // namespace

TEST(Gradation, PassingIsTheMassFractionAtMostTheSize)
{
  const GradationCurve g({2e-3, 1e-3, 1e-3, 4e-3}, {1.0, 1.0, 2.0, 4.0});
  EXPECT_DOUBLE_EQ(g.passing(0.5e-3), 0.0);
  EXPECT_DOUBLE_EQ(g.passing(1e-3), 3.0 / 8.0);
  EXPECT_DOUBLE_EQ(g.passing(3e-3), 4.0 / 8.0);
  EXPECT_DOUBLE_EQ(g.passing(4e-3), 1.0);
  ASSERT_EQ(g.sizes().size(), 3u);
  // int passing dlog D over [1, 4] mm: 3/8 log 2 + 1/2 log 2.
  EXPECT_NEAR(g.integral_log(1e-3, 4e-3), (3.0 / 8 + 0.5) * std::log(2.0), 1e-15);
  EXPECT_NEAR(g.integral_log(0.1e-3, 8e-3), (3.0 / 8 + 0.5 + 1.0) * std::log(2.0), 1e-15);
  EXPECT_THROW(GradationCurve({1e-3}, {0.0}), std::invalid_argument);
  EXPECT_THROW(GradationCurve({1e-3, 2e-3}, {1.0}), std::invalid_argument);
}

TEST(Gradation, RadiiGiveVolumeWeights)
{
  // A disc of radius 2 has four times the area of one of radius 1.
  const auto g2 = gradation_from_radii<2>({1e-3, 2e-3});
  EXPECT_DOUBLE_EQ(g2.passing(2e-3), 0.2);
  const auto g3 = gradation_from_radii<3>({1e-3, 2e-3});
  EXPECT_DOUBLE_EQ(g3.passing(2e-3), 1.0 / 9.0);
}

TEST(Gradation, HardinRelativeBreakageOfAGradationSplitInHalves)
{
  const auto initial = uniform(1e-3);
  EXPECT_DOUBLE_EQ(hardin_relative_breakage(initial, initial), 0.0);
  // Bp = log(1 / 0.074), Bt = 1/2 log 2 (half the mass moved from 1 to 0.5 mm).
  const double br = hardin_relative_breakage(initial, split_in_halves());
  EXPECT_NEAR(br, 0.5 * std::log(2.0) / std::log(1.0 / 0.074), 1e-14);
  // All the mass below the lower size: Br = 1; any gradation in between: in [0, 1].
  EXPECT_NEAR(hardin_relative_breakage(initial, uniform(0.05e-3)), 1.0, 1e-14);
  for (const double d : {0.9e-3, 0.5e-3, 0.2e-3, 0.1e-3, 0.074e-3, 0.01e-3})
    {
      const GradationCurve current({1e-3, d}, {1.0, 3.0});
      const double         b = hardin_relative_breakage(initial, current);
      EXPECT_GE(b, 0.0);
      EXPECT_LE(b, 1.0);
    }
  // Another lower size: Bp = log(1 / 0.25).
  EXPECT_NEAR(hardin_relative_breakage(initial, split_in_halves(), 0.25e-3),
              0.5 * std::log(2.0) / std::log(4.0), 1e-14);
  EXPECT_THROW(hardin_relative_breakage(uniform(0.05e-3), initial), std::invalid_argument);
}

TEST(Gradation, EinavBreakageIndexIsZeroForNoChangeAndOneAtTheUltimateGradation)
{
  const double d_M = 1e-3, d_m = 0.01e-3, alpha = 2.5;
  const auto   initial = uniform(d_M);
  EXPECT_DOUBLE_EQ(einav_breakage_index(initial, initial, d_m), 0.0);

  // The ultimate gradation sampled by N grains of equal mass at the mid
  // quantiles of F_u: F_u^-1(u) = (d_m^a + u (d_M^a - d_m^a))^(1/a), a = 3 - alpha.
  const double        a = 3 - alpha;
  const std::size_t   n = 4000;
  std::vector<double> sizes, masses(n, 1.0);
  for (std::size_t k = 0; k < n; ++k)
    {
      const double u = (k + 0.5) / n;
      sizes.push_back(std::pow(std::pow(d_m, a) + u * (std::pow(d_M, a) - std::pow(d_m, a)), 1 / a));
    }
  const GradationCurve ultimate(sizes, masses);
  EXPECT_NEAR(ultimate.passing(0.1e-3), ultimate_fractal_passing(0.1e-3, d_m, d_M, alpha), 1e-3);
  EXPECT_NEAR(einav_breakage_index(initial, ultimate, d_m, alpha), 1.0, 2e-4);

  // Half way along Einav's path, F = (F_0 + F_u)/2: the sample's grains at
  // half mass plus the initial grains at the other half.
  std::vector<double> mixed_sizes = sizes, mixed_masses(n, 1.0);
  mixed_sizes.push_back(d_M);
  mixed_masses.push_back(double(n));
  EXPECT_NEAR(einav_breakage_index(initial, GradationCurve(mixed_sizes, mixed_masses), d_m, alpha), 0.5,
              1e-4);

  // The split in halves by hand: Bt = 1/2 log 2; int F_u dlog d in closed form.
  const double pm = std::pow(d_m, a), pM = std::pow(d_M, a);
  const double bp = ((pM - pm) / a - pm * std::log(d_M / d_m)) / (pM - pm);
  EXPECT_NEAR(einav_breakage_index(initial, split_in_halves(), d_m, alpha), 0.5 * std::log(2.0) / bp, 1e-13);
  EXPECT_THROW(einav_breakage_index(initial, initial, 2e-3), std::invalid_argument);
  EXPECT_THROW(einav_breakage_index(initial, initial, d_m, 3.0), std::invalid_argument);
}
