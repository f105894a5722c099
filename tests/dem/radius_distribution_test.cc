// Radius distributions of specimen generation.
#include <dem/generate/random_packing.h>

#include <gtest/gtest.h>

using namespace dem;

// A gradation curve by mass: the generated particles' mass passing each sieve
// matches the curve (law of large numbers: 2 % for 40,000 particles), for
// discs (mass ~ r^2) and spheres (mass ~ r^3); a rockfill-like range of 20.
TEST(RadiusDistribution, GradationCurveIsReproducedByMass)
{
  for (const int dim : {2, 3})
    {
      RadiusDistribution g;
      g.kind              = RadiusDistribution::Kind::gradation;
      g.dimension         = dim;
      g.sieve_diameters   = {1e-3, 2e-3, 5e-3, 10e-3, 20e-3};
      g.passing_fractions = {0.0, 0.1, 0.35, 0.7, 1.0};
      g.check();
      RandomStream        random(3);
      std::vector<double> r(40000);
      double              total = 0;
      for (auto &x : r)
        {
          x = g.sample(random);
          total += std::pow(x, dim);
        }
      for (std::size_t k = 0; k < g.sieve_diameters.size(); ++k)
        {
          double finer = 0;
          for (const double x : r)
            if (2 * x < g.sieve_diameters[k])
              finer += std::pow(x, dim);
          EXPECT_NEAR(finer / total, g.passing_fractions[k], 0.02)
              << "dim " << dim << ", sieve " << g.sieve_diameters[k];
        }
    }
}

TEST(RadiusDistribution, BadGradationIsRejected)
{
  RadiusDistribution g;
  g.kind              = RadiusDistribution::Kind::gradation;
  g.sieve_diameters   = {1e-3, 2e-3};
  g.passing_fractions = {0.0, 0.9};
  EXPECT_THROW(g.check(), std::invalid_argument); // does not reach 1
  g.passing_fractions = {0.5, 0.2};
  EXPECT_THROW(g.check(), std::invalid_argument); // decreasing
  g.sieve_diameters   = {2e-3, 1e-3};
  g.passing_fractions = {0.0, 1.0};
  EXPECT_THROW(g.check(), std::invalid_argument); // diameters not increasing
}

// Uniform radii by number: mean (a + b)/2.
TEST(RadiusDistribution, UniformMean)
{
  RadiusDistribution u;
  u.minimum = 1e-3;
  u.maximum = 2e-3;
  RandomStream random(5);
  double       sum = 0;
  for (int k = 0; k < 100000; ++k)
    sum += u.sample(random);
  EXPECT_NEAR(sum / 100000, 1.5e-3, 0.01 * 1.5e-3);
}
