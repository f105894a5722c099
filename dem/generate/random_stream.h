// A random stream whose numbers are the same on every platform and compiler.
#pragma once

#include <dem/core/dimension.h>

#include <cmath>
#include <cstdint>
#include <random>

namespace dem
{
  /**
   * Uniform and normal variates from a 64-bit Mersenne twister. std::mt19937_64
   * is specified bit for bit by the C++ standard, but the standard distributions
   * are not, so the conversions are written here: the same seed gives the same
   * specimen everywhere.
   */
  class RandomStream
  {
  public:
    explicit RandomStream(const std::uint64_t seed) : engine_(seed) {}

    /// Uniform in [0, 1), 53 random bits.
    double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

    /// Uniform in [a, b).
    double uniform(const double a, const double b) { return a + (b - a) * uniform(); }

    /// Standard normal variate (Box-Muller).
    double normal()
    {
      double u1 = uniform();
      while (u1 <= 0.0)
        u1 = uniform();
      const double u2 = uniform();
      return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * pi * u2);
    }

  private:
    std::mt19937_64 engine_;
  };
} // namespace dem
