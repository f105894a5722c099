// Bishop's simplified method and the critical-circle search against closed
// forms and published factors of safety.
#include <studies/slope/limit_equilibrium.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace studies::slope;

namespace
{
  constexpr double gamma_soil = 20e3; // N/m^3

  std::vector<SoilLayer> one_layer(const double c, const double phi)
  {
    SoilLayer l;
    l.cohesion       = c;
    l.friction_angle = phi;
    l.unit_weight    = gamma_soil;
    return {l};
  }

  /// The first moment about x = x0 and the area of the region between the
  /// ground surface and the circle's lower arc over [a, b], by Green's
  /// theorem on its boundary (the surface's segments and the arc), written
  /// apart from the slices of bishop_factor(). Returns {area, moment}.
  std::array<double, 2> region_by_boundary(const SlopeProfile &p, const SlipCircle &c, const double a,
                                           const double b)
  {
    // Area = -oint y dx; moment (of x) = oint x^2 / 2 dy, counter-clockwise:
    // along the arc from a to b (below), back along the surface from b to a.
    double area = 0, moment = 0;
    auto   line = [&](const Point2 &s, const Point2 &e) {
      area -= 0.5 * (s[1] + e[1]) * (e[0] - s[0]);
      // x linear in y along a segment: x^2 / 2 dy integrated exactly.
      moment += (e[1] - s[1]) * (s[0] * s[0] + s[0] * e[0] + e[0] * e[0]) / 6;
    };
    // The arc by its angle: x = xc + R sin t, y = yc - R cos t.
    const double t0 = std::asin((a - c.x) / c.radius), t1 = std::asin((b - c.x) / c.radius);
    const int    n = 20000;
    for (int i = 0; i < n; ++i)
      {
        // Gauss-Legendre, 3 points, on each of n pieces.
        const double ta = t0 + (t1 - t0) * i / n, tb = t0 + (t1 - t0) * (i + 1) / n;
        const double w[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9}, g[3] = {-std::sqrt(0.6), 0, std::sqrt(0.6)};
        for (int k = 0; k < 3; ++k)
          {
            const double t = 0.5 * (ta + tb) + 0.5 * (tb - ta) * g[k], dt = 0.5 * (tb - ta) * w[k];
            const double x = c.x + c.radius * std::sin(t), y = c.y - c.radius * std::cos(t);
            const double dx = c.radius * std::cos(t), dy = c.radius * std::sin(t);
            area -= y * dx * dt;
            moment += 0.5 * x * x * dy * dt;
          }
      }
    std::vector<Point2> back{{b, p.surface_at(b)}};
    for (auto v = p.surface().rbegin(); v != p.surface().rend(); ++v)
      if ((*v)[0] < b && (*v)[0] > a)
        back.push_back(*v);
    back.push_back({a, p.surface_at(a)});
    for (std::size_t i = 0; i + 1 < back.size(); ++i)
      line(back[i], back[i + 1]);
    return {area, moment};
  }
} // namespace

TEST(LimitEquilibrium, UndrainedCircleIsTheExactRatioOfMoments)
{
  // phi = 0: F = c R L / (gamma |int (x - xc) dA|), L the arc's length.
  const auto       profile = SlopeProfile::simple(10, 45, 20, 10, 5);
  const double     c       = 30e3;
  const SlipCircle circle{3, 16, 17};
  for (const unsigned int n : {10u, 100u})
    {
      BishopSettings s;
      s.n_slices           = n;
      const CircleResult r = bishop_factor(profile, one_layer(c, 0), circle, s);
      ASSERT_TRUE(r.valid) << r.reason;
      const auto   region   = region_by_boundary(profile, circle, r.left_end[0], r.right_end[0]);
      const double arc      = circle.radius * (std::asin((r.right_end[0] - circle.x) / circle.radius) -
                                          std::asin((r.left_end[0] - circle.x) / circle.radius));
      const double expected = c * circle.radius * arc /
                              (gamma_soil * std::abs(region[1] - circle.x * region[0]));
      EXPECT_NEAR(r.factor, expected, 1e-9 * expected) << n << " slices";
      EXPECT_NEAR(r.weight, gamma_soil * region[0], 1e-9 * r.weight);
      std::cout << n << " slices: F " << r.factor << " expected " << expected << "\n";
    }
}

TEST(LimitEquilibrium, IdenticalLayersGiveTheHomogeneousFactor)
{
  const auto       profile = SlopeProfile::simple(10, 30, 20, 10, 5);
  const SlipCircle circle{4, 18, 19};
  auto             layers = one_layer(10e3, 25);
  const auto       one    = bishop_factor(profile, layers, circle);
  layers.push_back(layers[0]);
  layers.push_back(layers[0]);
  layers[1].top    = 6;
  layers[2].top    = 1;
  const auto three = bishop_factor(profile, layers, circle);
  ASSERT_TRUE(one.valid && three.valid);
  EXPECT_NEAR(three.factor, one.factor, 1e-12 * one.factor);
  EXPECT_NEAR(three.weight, one.weight, 1e-12 * one.weight);
  // The top layer reaches up to the surface whatever its top.
  layers[0].top  = 7;
  const auto low = bishop_factor(profile, layers, circle);
  EXPECT_NEAR(low.weight, one.weight, 1e-12 * one.weight);
  layers[0].top = std::numeric_limits<double>::infinity();
  // A weak bottom layer under the circle's lowest part (down to y = -1) lowers F.
  layers[2].cohesion       = 1e3;
  layers[2].friction_angle = 10;
  const auto weak          = bishop_factor(profile, layers, circle);
  ASSERT_TRUE(weak.valid);
  EXPECT_LT(weak.factor, 0.95 * one.factor);
}

TEST(LimitEquilibrium, InvalidCirclesSayWhy)
{
  const auto profile = SlopeProfile::simple(10, 45, 20, 10, 5);
  const auto soil    = one_layer(10e3, 30);
  const auto above   = bishop_factor(profile, soil, {5, 30, 5});
  EXPECT_FALSE(above.valid);
  EXPECT_NE(above.reason.find("does not cut"), std::string::npos) << above.reason;
  const auto deep = bishop_factor(profile, soil, {5, 12, 17.5});
  EXPECT_FALSE(deep.valid);
  EXPECT_NE(deep.reason.find("below the base"), std::string::npos) << deep.reason;
  const auto side = bishop_factor(profile, soil, {30, 15, 10});
  EXPECT_FALSE(side.valid);
  EXPECT_NE(side.reason.find("side"), std::string::npos) << side.reason;
}

TEST(LimitEquilibrium, BadProfilesAndLayersNameTheQuantity)
{
  auto message = [](auto f) {
    try
      {
        f();
      }
    catch (const std::invalid_argument &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  EXPECT_NE(message([] { SlopeProfile::simple(10, 0, 20, 0, 0); }).find("slope angle"), std::string::npos);
  EXPECT_NE(message([] { SlopeProfile::simple(10, 95, 20, 0, 0); }).find("slope angle"), std::string::npos);
  EXPECT_NE(message([] { SlopeProfile::simple(0, 30, 20, 0, 0); }).find("height"), std::string::npos);
  EXPECT_NE(message([] { SlopeProfile::simple(10, 30, 20, 5, 0); }).find("toe length"), std::string::npos);
  EXPECT_NE(message([] { SlopeProfile({{0, 0}, {0, 1}}, -1); }).find("must increase"), std::string::npos);
  EXPECT_NE(message([] { SlopeProfile({{0, 0}, {1, 1}}, 0.5); }).find("base"), std::string::npos);
  auto layers = one_layer(1e3, 30);
  layers.push_back(layers[0]);
  EXPECT_NE(message([&] { check_layers(layers); }).find("soil layer 2"), std::string::npos);
  layers[1].top            = 0;
  layers[1].friction_angle = 90;
  EXPECT_NE(message([&] { check_layers(layers); }).find("friction angle"), std::string::npos);
}

// Taylor (1937, J. Boston Soc. Civ. Eng. 24(3)): for phi = 0 and slopes
// steeper than 53 degrees the critical circle passes through the toe, with
// stability number c / (gamma H F) = 0.261 for a vertical face (the critical
// height 3.83 c / gamma) and 0.191 at 60 degrees. With c = N gamma H, F = 1.
TEST(LimitEquilibrium, TaylorsStabilityNumbersOfSteepSlopes)
{
  struct Case
  {
    double angle, number, foundation, toe;
  };
  for (const Case k : {Case{90, 0.261, 0, 0}, Case{60, 0.191, 0, 0}, Case{60, 0.191, 10, 20}})
    {
      const auto profile = SlopeProfile::simple(10, k.angle, 30, k.toe, k.foundation);
      const auto best    = critical_circle(profile, one_layer(k.number * gamma_soil * 10, 0));
      EXPECT_NEAR(best.result.factor, 1, 0.01) << k.angle << " deg, foundation " << k.foundation;
      // A toe circle.
      EXPECT_NEAR(best.result.left_end[0], 0, 0.05) << k.angle << " deg, foundation " << k.foundation;
      std::cout << k.angle << " deg, foundation depth " << k.foundation << " m: F " << best.result.factor
                << " (Taylor: 1), centre (" << best.circle.x << ", " << best.circle.y << "), radius "
                << best.circle.radius << " m, " << best.n_circles << " circles\n";
    }
}

// The search finds the least factor that a dense scan of toe circles finds
// (60 degrees, phi = 0: the critical circle is a toe circle), and its circle.
TEST(LimitEquilibrium, SearchFindsTheScannedCriticalCircle)
{
  const auto profile = SlopeProfile::simple(10, 60, 30, 0, 0);
  const auto soil    = one_layer(0.191 * gamma_soil * 10, 0);
  double     scanned = 1e9;
  SlipCircle scanned_circle;
  for (double x = -5; x <= 5; x += 0.05)
    for (double y = 10; y <= 20; y += 0.05)
      {
        const SlipCircle c{x, y, std::hypot(x, y)};
        const auto       r = bishop_factor(profile, soil, c);
        if (r.valid && r.factor < scanned)
          {
            scanned        = r.factor;
            scanned_circle = c;
          }
      }
  const auto best = critical_circle(profile, soil);
  EXPECT_LE(best.result.factor, scanned + 1e-4);
  EXPECT_NEAR(best.circle.x, scanned_circle.x, 0.5);
  EXPECT_NEAR(best.circle.y, scanned_circle.y, 0.5);
  EXPECT_NEAR(best.circle.radius, scanned_circle.radius, 0.5);
}

// Griffiths and Lane (1999, Geotechnique 49(3), example 1; the FE study
// studies/slope_fe): 2:1, H = 10 m, base at the toe, phi' = 20 deg,
// c' / (gamma H) = 0.05; Bishop and Morgenstern's (1960) charts: F = 1.380.
TEST(LimitEquilibrium, GriffithsAndLaneExampleOne)
{
  const auto profile = SlopeProfile::simple(10, std::atan(0.5) * 180 / M_PI, 12, 0, 0);
  const auto best    = critical_circle(profile, one_layer(0.05 * gamma_soil * 10, 20));
  EXPECT_NEAR(best.result.factor, 1.380, 0.01 * 1.380);
  std::cout << "F " << best.result.factor
            << " (Bishop and Morgenstern: 1.380), ends x = " << best.result.left_end[0] << " and "
            << best.result.right_end[0] << " m, depth " << best.result.depth << " m\n";
}

// A dry cohesionless slope: the critical surface is a shallow one along the
// face, F = tan(phi) / tan(beta) (the infinite slope).
TEST(LimitEquilibrium, CohesionlessSlopeGivesTheInfiniteSlopeFactor)
{
  for (const double phi : {30.0, 35.0})
    {
      const double beta     = std::atan(0.5) * 180 / M_PI;
      const auto   profile  = SlopeProfile::simple(10, beta, 30, 0, 0);
      const auto   best     = critical_circle(profile, one_layer(0, phi));
      const double infinite = std::tan(phi * M_PI / 180) / std::tan(beta * M_PI / 180);
      EXPECT_NEAR(best.result.factor, infinite, 0.01 * infinite) << phi;
      // With a least depth of a metre the surface is deeper and F a little higher.
      BishopSettings s;
      s.minimum_depth  = 1;
      const auto thick = critical_circle(profile, one_layer(0, phi), s);
      EXPECT_GE(thick.result.depth, 1 - 1e-9);
      EXPECT_GE(thick.result.factor, best.result.factor);
      EXPECT_NEAR(thick.result.factor, infinite, 0.05 * infinite) << phi;
    }
}
