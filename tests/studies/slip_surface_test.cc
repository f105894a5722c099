// The strain per disc from its neighbours' motion (closed forms: simple
// shear, a rigid rotation) and the slip surface of a known circular
// mechanism.
#include <studies/slope/slip_surface.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

using namespace studies::slope;

namespace
{
  /// A square lattice of spacing h over [x0, x1] x [y0, y1].
  std::vector<dem::Vector<2>> lattice(const double x0, const double x1, const double y0, const double y1,
                                      const double h)
  {
    std::vector<dem::Vector<2>> p;
    for (double y = y0; y <= y1 + 1e-9; y += h)
      for (double x = x0; x <= x1 + 1e-9; x += h)
        p.emplace_back(x, y);
    return p;
  }
} // namespace

TEST(SlipSurface, SimpleShearAndRigidRotation)
{
  const auto reference = lattice(0, 2, 0, 2, 0.1);
  // u = (g y, 0): eps_xy = g / 2, gamma_max = g everywhere.
  auto sheared = reference;
  for (auto &x : sheared)
    x[0] += 0.01 * x[1];
  for (const double g : shear_strain(reference, sheared, 0.15))
    EXPECT_NEAR(g, 0.01, 1e-12);
  // Pure extension along x by e: gamma_max = e (Mohr's circle of strain).
  auto stretched = reference;
  for (auto &x : stretched)
    x[0] *= 1.02;
  for (const double g : shear_strain(reference, stretched, 0.15))
    EXPECT_NEAR(g, 0.02, 1e-12);
  // A rigid rotation: G = R - I, whose symmetric part (cos a - 1) I is
  // isotropic: no shear strain.
  auto turned = reference;
  for (auto &x : turned)
    {
      const dem::Vector<2> d = x - dem::Vector<2>(1, 1);
      x                      = dem::Vector<2>(1 + std::cos(1e-3) * d[0] - std::sin(1e-3) * d[1],
                         1 + std::sin(1e-3) * d[0] + std::cos(1e-3) * d[1]);
    }
  for (const double g : shear_strain(reference, turned, 0.15))
    EXPECT_LT(g, 1e-9);
  // One disc alone, or two: no neighbourhood to fit.
  EXPECT_EQ(shear_strain({{0, 0}, {1, 0}}, {{0, 0}, {1.5, 0}}, 2), (std::vector<double>{0, 0}));
  EXPECT_THROW(shear_strain(reference, {}, 0.15), std::invalid_argument);
}

// Discs on a lattice in the 2:1 slope of the study's example; those inside a
// circle through the slope turn about its centre, the rest stay: the slip
// surface found lies on the circle, as deep as it and ending where it does.
TEST(SlipSurface, FindsACircularMechanism)
{
  const SlopeProfile          profile = SlopeProfile::simple(10, 26.565, 8, 5, 3);
  const double                h       = 0.25;
  const dem::Vector<2>        centre(4, 17);
  const double                radius = 17.5;
  std::vector<dem::Vector<2>> reference, current;
  for (const auto &x : lattice(profile.left() + 0.5 * h, profile.right(), profile.base() + 0.5 * h, 10, h))
    if (x[1] < profile.surface_at(x[0]))
      {
        reference.push_back(x);
        const dem::Vector<2> d = x - centre;
        const double         a = d.norm() < radius ? 0.02 : 0;
        current.push_back(centre + dem::Vector<2>(std::cos(a) * d[0] - std::sin(a) * d[1],
                                                  std::sin(a) * d[0] + std::cos(a) * d[1]));
      }
  const auto        strain = shear_strain(reference, current, 1.5 * h);
  const SlipSurface slip   = locate_slip_surface(profile, reference, strain, 2 * h, 0.5, h);
  ASSERT_GT(slip.points.size(), 20u);
  for (const auto &p : slip.points)
    EXPECT_NEAR(std::hypot(p[0] - centre[0], p[1] - centre[1]), radius, 1.5 * h) << p[0] << ", " << p[1];
  // The circle's depth under the surface and its exits on it.
  double depth = 0, first = 1e9, last = -1e9;
  for (double x = profile.left(); x <= profile.right(); x += 1e-3)
    {
      const double d2 = radius * radius - (x - centre[0]) * (x - centre[0]);
      if (d2 <= 0)
        continue;
      const double below = profile.surface_at(x) - (centre[1] - std::sqrt(d2));
      if (below > 0)
        {
          depth = std::max(depth, below);
          first = std::min(first, x);
          last  = std::max(last, x);
        }
    }
  std::cout << "circle: depth " << depth << " m, exits at x = " << first << " and " << last
            << "; found: depth " << slip.depth << " m, ends at x = " << slip.left_end[0] << " and "
            << slip.right_end[0] << " (" << slip.points.size() << " points)\n";
  EXPECT_NEAR(slip.depth, depth, 2 * h);
  EXPECT_NEAR(slip.left_end[0], first, 4 * h);
  EXPECT_NEAR(slip.right_end[0], last, 4 * h);
}
