// Tests of dem/walls/geometry.h: every proximity query against a brute-force
// reference from a dense sampling of the wall, plus the special cases.
#include <dem/walls/geometry.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
  using dem::Vector;
  using dem::walls::ConvexFacet;
  using dem::walls::Cylinder;
  using dem::walls::WallProximity;

  /// Points sampled on a wall and the sampling resolution: every point of the
  /// wall is within `resolution` of a sample.
  struct Samples
  {
    /// x, y, z of each sample in turn: plain doubles, so that the brute force
    /// stays quick in a debug build.
    std::vector<double> coordinates;
    double              resolution = 0.0;

    void add(const Vector<3> &q) { coordinates.insert(coordinates.end(), {q[0], q[1], q[2]}); }
  };

  /// The smallest distance from x to a sample.
  double brute_force_distance(const Samples &samples, const Vector<3> &x)
  {
    const double  x0 = x[0], x1 = x[1], x2 = x[2];
    double        best = std::numeric_limits<double>::infinity();
    const double *q    = samples.coordinates.data();
    const double *end  = q + samples.coordinates.size();
    for (; q != end; q += 3)
      {
        const double dx = x0 - q[0], dy = x1 - q[1], dz = x2 - q[2];
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < best)
          best = d2;
      }
    return std::sqrt(best);
  }

  double uniform(std::mt19937 &rng, const double lo, const double hi)
  {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  }

  Vector<3> random_unit(std::mt19937 &rng)
  {
    Vector<3> v;
    do
      v = Vector<3>(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    while (v.norm() < 0.1 || v.norm() > 1.0);
    return v.normalized();
  }

  // ---------------------------------------------------------------------------
  // Segment
  // ---------------------------------------------------------------------------

  void check_segment_against_samples(const Vector<2> &a, const Vector<2> &b, std::mt19937 &rng)
  {
    constexpr int n_samples = 2000;
    const double  length    = (b - a).norm();
    Samples       samples;
    for (int i = 0; i < n_samples; ++i)
      {
        const Vector<2> q = a + (double(i) / (n_samples - 1)) * (b - a);
        samples.add(Vector<3>(q[0], q[1], 0.0));
      }
    samples.resolution = length / (n_samples - 1);
    const double tight = 1e-12 * length;

    int n_end = 0, n_middle = 0;
    for (int k = 0; k < 300; ++k)
      {
        const Vector<2>        lo = a.cwiseMin(b) - Vector<2>::Constant(length);
        const Vector<2>        hi = a.cwiseMax(b) + Vector<2>::Constant(length);
        const Vector<2>        x(uniform(rng, lo[0], hi[0]), uniform(rng, lo[1], hi[1]));
        const WallProximity<2> p = dem::walls::segment_proximity(a, b, x);
        ASSERT_TRUE(p.found);

        // The closest point is on the segment.
        const Vector<2> d = (b - a) / length;
        const double    t = d.dot(p.closest_point - a) / length;
        EXPECT_GE(t, -1e-12);
        EXPECT_LE(t, 1.0 + 1e-12);
        EXPECT_LE(std::abs(d[0] * (p.closest_point - a)[1] - d[1] * (p.closest_point - a)[0]), tight);
        (t < 1e-12 || t > 1 - 1e-12 ? n_end : n_middle) += 1;

        // Distance and normal agree with the closest point.
        EXPECT_NEAR(p.distance, (x - p.closest_point).norm(), tight);
        EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
        EXPECT_LE((p.closest_point + p.distance * p.normal - x).norm(), 1e-12 * length);

        // Against the samples: none is closer, and one is within the resolution.
        const double reference = brute_force_distance(samples, Vector<3>(x[0], x[1], 0));
        EXPECT_GE(reference, p.distance - tight);
        EXPECT_LE(reference, p.distance + samples.resolution);
      }
    // Both the interior and the end points were exercised.
    EXPECT_GT(n_end, 20);
    EXPECT_GT(n_middle, 20);
  }

  TEST(WallGeometrySegment, MatchesBruteForce)
  {
    std::mt19937 rng(20240611);
    check_segment_against_samples(Vector<2>(0.0, 0.0), Vector<2>(1.0, 0.0), rng);
    check_segment_against_samples(Vector<2>(-0.3, 1.7), Vector<2>(2.1, -0.4), rng);
    check_segment_against_samples(Vector<2>(1e-3, 2e-3), Vector<2>(4e-3, -1e-3), rng);
  }

  TEST(WallGeometrySegment, BeyondTheEndGivesTheEndPoint)
  {
    const Vector<2>        a(0.0, 0.0), b(1.0, 0.0);
    const WallProximity<2> p = dem::walls::segment_proximity(a, b, Vector<2>(1.3, 0.4));
    EXPECT_TRUE(p.found);
    EXPECT_EQ(p.closest_point, b);
    EXPECT_NEAR(p.distance, 0.5, 1e-15);
    EXPECT_NEAR(p.normal[0], 0.6, 1e-15);
    EXPECT_NEAR(p.normal[1], 0.8, 1e-15);

    const WallProximity<2> q = dem::walls::segment_proximity(a, b, Vector<2>(-2.0, 0.0));
    EXPECT_EQ(q.closest_point, a);
    EXPECT_DOUBLE_EQ(q.distance, 2.0);
    EXPECT_DOUBLE_EQ(q.normal[0], -1.0);
    // A disc of radius 2.1 there overlaps the end point by 0.1.
    EXPECT_NEAR(dem::walls::overlap(q, 2.1), 0.1, 1e-14);
    EXPECT_LT(dem::walls::overlap(q, 1.9), 0.0);
  }

  TEST(WallGeometrySegment, InteriorPointAndCentreOnTheSegment)
  {
    const Vector<2>        a(1.0, 1.0), b(3.0, 1.0);
    const WallProximity<2> p = dem::walls::segment_proximity(a, b, Vector<2>(2.5, 0.25));
    EXPECT_TRUE(p.found);
    EXPECT_DOUBLE_EQ(p.distance, 0.75);
    EXPECT_DOUBLE_EQ(p.closest_point[0], 2.5);
    EXPECT_DOUBLE_EQ(p.closest_point[1], 1.0);
    EXPECT_DOUBLE_EQ(p.normal[1], -1.0);

    // On the segment: the left normal of (b - a) = (2, 0) is (0, 1).
    const WallProximity<2> on = dem::walls::segment_proximity(a, b, Vector<2>(1.5, 1.0));
    EXPECT_TRUE(on.found);
    EXPECT_EQ(on.distance, 0.0);
    EXPECT_DOUBLE_EQ(on.normal[0], 0.0);
    EXPECT_DOUBLE_EQ(on.normal[1], 1.0);
    // Reversed segment: the left normal flips.
    const WallProximity<2> back = dem::walls::segment_proximity(b, a, Vector<2>(1.5, 1.0));
    EXPECT_DOUBLE_EQ(back.normal[1], -1.0);
  }

  TEST(WallGeometrySegment, DegenerateSegment)
  {
    const Vector<2> a(0.5, -0.5);
    // x elsewhere: the segment is a point, still a contact.
    const WallProximity<2> p = dem::walls::segment_proximity(a, a, Vector<2>(0.5, 1.5));
    EXPECT_TRUE(p.found);
    EXPECT_DOUBLE_EQ(p.distance, 2.0);
    EXPECT_DOUBLE_EQ(p.normal[1], 1.0);
    // x on it: no direction.
    const WallProximity<2> q = dem::walls::segment_proximity(a, a, a);
    EXPECT_FALSE(q.found);
    EXPECT_EQ(q.distance, 0.0);
  }

  // ---------------------------------------------------------------------------
  // Facet
  // ---------------------------------------------------------------------------

  /// Samples a convex polygon: each triangle of a fan from vertex 0 on an
  /// n x n barycentric grid (edges and corners included).
  Samples sample_polygon(const std::vector<Vector<3>> &v, const int n)
  {
    Samples samples;
    for (std::size_t k = 1; k + 1 < v.size(); ++k)
      {
        const Vector<3> e1 = v[k] - v[0], e2 = v[k + 1] - v[0];
        for (int i = 0; i <= n; ++i)
          for (int j = 0; i + j <= n; ++j)
            {
              const Vector<3> q = v[0] + (double(i) / n) * e1 + (double(j) / n) * e2;
              samples.add(q);
            }
        // A point of a grid cell is within the cell's longest edge of a corner.
        const double longest = std::max({e1.norm(), e2.norm(), (e2 - e1).norm()});
        samples.resolution   = std::max(samples.resolution, longest / n);
      }
    return samples;
  }

  void check_facet_against_samples(const std::vector<Vector<3>> &vertices, const int n_grid,
                                   std::mt19937 &rng)
  {
    const ConvexFacet facet   = dem::walls::make_convex_facet(vertices);
    const Samples     samples = sample_polygon(vertices, n_grid);
    const Vector<3>  &n       = facet.unit_normal;

    Vector<3> lo = vertices[0], hi = vertices[0];
    for (const Vector<3> &v : vertices)
      {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
    const double size  = (hi - lo).norm();
    const double tight = 1e-12 * size;

    int n_interior = 0, n_edge = 0, n_vertex = 0;
    for (int k = 0; k < 300; ++k)
      {
        Vector<3> x(uniform(rng, lo[0] - 0.5 * size, hi[0] + 0.5 * size),
                    uniform(rng, lo[1] - 0.5 * size, hi[1] + 0.5 * size),
                    uniform(rng, lo[2] - 0.5 * size, hi[2] + 0.5 * size));
        if (k % 3 == 1)
          // Moved close to the plane, to probe the edges.
          x += (uniform(rng, -0.02, 0.02) * size - n.dot(x - vertices[0])) * n;
        else if (k % 3 == 2)
          {
            // Over (or under) a random point of the polygon, to probe the
            // interior: a point of a random fan triangle, (u, v) folded into it.
            const std::size_t t = 1 + std::size_t(uniform(rng, 0, 1) * double(vertices.size() - 2));
            double            u = uniform(rng, 0, 1), v = uniform(rng, 0, 1);
            if (u + v > 1)
              {
                u = 1 - u;
                v = 1 - v;
              }
            x = vertices[0] + u * (vertices[t] - vertices[0]) + v * (vertices[t + 1] - vertices[0]) +
                uniform(rng, -0.5, 0.5) * size * n;
          }

        const WallProximity<3> p = dem::walls::facet_proximity(facet, x);
        ASSERT_TRUE(p.found);

        // The closest point is in the plane and inside (or on) every edge.
        EXPECT_LE(std::abs(n.dot(p.closest_point - vertices[0])), tight);
        double    inner_margin = std::numeric_limits<double>::infinity();
        const int m            = int(vertices.size());
        for (int i = 0; i < m; ++i)
          {
            const Vector<3> e = vertices[(i + 1) % m] - vertices[i];
            const double    s = n.dot(e.cross(p.closest_point - vertices[i])) / e.norm();
            EXPECT_GE(s, -tight);
            inner_margin = std::min(inner_margin, s);
          }
        bool at_vertex = false;
        for (const Vector<3> &v : vertices)
          at_vertex = at_vertex || (p.closest_point - v).norm() <= tight;
        (at_vertex ? n_vertex : inner_margin > tight ? n_interior : n_edge) += 1;

        // Distance and normal agree with the closest point.
        EXPECT_NEAR(p.distance, (x - p.closest_point).norm(), tight);
        EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
        EXPECT_LE((p.closest_point + p.distance * p.normal - x).norm(), tight);

        const double reference = brute_force_distance(samples, x);
        EXPECT_GE(reference, p.distance - tight);
        EXPECT_LE(reference, p.distance + samples.resolution);
      }
    // The interior, the edges and the corners were all exercised.
    EXPECT_GT(n_interior, 20);
    EXPECT_GT(n_edge, 20);
    EXPECT_GT(n_vertex, 5);
  }

  /// A regular polygon of m corners and circumradius r, centred at c, in the
  /// plane spanned by the orthonormal u, v (counter-clockwise about u x v).
  std::vector<Vector<3>> regular_polygon(const int m, const double r, const Vector<3> &c, const Vector<3> &u,
                                         const Vector<3> &v)
  {
    std::vector<Vector<3>> vertices;
    for (int i = 0; i < m; ++i)
      {
        const double angle = 2.0 * dem::pi * i / m;
        vertices.push_back(c + r * (std::cos(angle) * u + std::sin(angle) * v));
      }
    return vertices;
  }

  TEST(WallGeometryFacet, TriangleMatchesBruteForce)
  {
    std::mt19937 rng(7);
    check_facet_against_samples({Vector<3>(0.1, -0.2, 0.3), Vector<3>(1.4, 0.1, -0.2),
                                 Vector<3>(0.3, 1.1, 0.9)},
                                400, rng);
    // An obtuse sliver of a triangle.
    check_facet_against_samples({Vector<3>(0, 0, 0), Vector<3>(2, 0.1, 0), Vector<3>(1.0, 0.3, 0.2)}, 400,
                                rng);
  }

  TEST(WallGeometryFacet, QuadMatchesBruteForce)
  {
    std::mt19937 rng(11);
    // A convex quad that is not a parallelogram, tilted in space.
    const Vector<3> u = Vector<3>(1, 1, 0).normalized();
    const Vector<3> v = Vector<3>(-1, 1, 2).normalized();
    const Vector<3> o(0.5, -1.0, 2.0);
    check_facet_against_samples({o, o + 2.0 * u, o + 1.6 * u + 1.2 * v, o + 0.3 * u + 0.9 * v}, 400, rng);
  }

  TEST(WallGeometryFacet, HexagonMatchesBruteForce)
  {
    std::mt19937    rng(13);
    const Vector<3> u = Vector<3>(0, 0.6, 0.8);
    const Vector<3> v = Vector<3>(1, 0, 0);
    check_facet_against_samples(regular_polygon(6, 0.7, Vector<3>(3, 2, 1), u, v), 250, rng);
  }

  TEST(WallGeometryFacet, InteriorGivesThePlaneDistanceExactly)
  {
    const ConvexFacet f = dem::walls::make_convex_facet(
        {Vector<3>(0, 0, 0.5), Vector<3>(1, 0, 0.5), Vector<3>(0, 1, 0.5)});
    EXPECT_EQ(f.unit_normal, Vector<3>(0, 0, 1));

    const WallProximity<3> above = dem::walls::facet_proximity(f, Vector<3>(0.2, 0.3, 1.75));
    EXPECT_TRUE(above.found);
    EXPECT_EQ(above.distance, 1.25);
    EXPECT_EQ(above.closest_point, Vector<3>(0.2, 0.3, 0.5));
    EXPECT_EQ(above.normal, Vector<3>(0, 0, 1));

    // Two-sided: from below the normal points down.
    const WallProximity<3> below = dem::walls::facet_proximity(f, Vector<3>(0.2, 0.3, -0.25));
    EXPECT_TRUE(below.found);
    EXPECT_EQ(below.distance, 0.75);
    EXPECT_EQ(below.normal, Vector<3>(0, 0, -1));
    EXPECT_NEAR(dem::walls::overlap(below, 0.8), 0.05, 1e-15);

    // In the facet: distance 0 and the facet normal.
    const WallProximity<3> in = dem::walls::facet_proximity(f, Vector<3>(0.25, 0.25, 0.5));
    EXPECT_TRUE(in.found);
    EXPECT_EQ(in.distance, 0.0);
    EXPECT_EQ(in.normal, Vector<3>(0, 0, 1));

    // A tilted facet: the distance is that to the plane.
    const ConvexFacet t = dem::walls::make_convex_facet(
        {Vector<3>(0, 0, 0), Vector<3>(1, 0, 1), Vector<3>(0, 1, 0)});
    const Vector<3>        n(-1 / std::sqrt(2.0), 0, 1 / std::sqrt(2.0));
    const Vector<3>        x = Vector<3>(0.2, 0.2, 0.2) + 0.6 * n;
    const WallProximity<3> q = dem::walls::facet_proximity(t, x);
    EXPECT_NEAR(q.distance, 0.6, 1e-15);
    EXPECT_LE((q.normal - n).norm(), 1e-15);
  }

  TEST(WallGeometryFacet, EdgeAndVertexRegions)
  {
    const ConvexFacet f = dem::walls::make_convex_facet(
        {Vector<3>(0, 0, 0), Vector<3>(1, 0, 0), Vector<3>(0, 1, 0)});

    // Past a corner: the corner itself.
    const WallProximity<3> corner = dem::walls::facet_proximity(f, Vector<3>(-1, -1, 0.5));
    EXPECT_EQ(corner.closest_point, Vector<3>(0, 0, 0));
    EXPECT_DOUBLE_EQ(corner.distance, 1.5);

    // Past an edge, in the plane: the normal lies in the plane.
    const WallProximity<3> edge = dem::walls::facet_proximity(f, Vector<3>(0.5, -1, 0));
    EXPECT_DOUBLE_EQ(edge.distance, 1.0);
    EXPECT_DOUBLE_EQ(edge.closest_point[0], 0.5);
    EXPECT_EQ(edge.normal, Vector<3>(0, -1, 0));

    // Past the hypotenuse.
    const WallProximity<3> hyp = dem::walls::facet_proximity(f, Vector<3>(1, 1, 0));
    EXPECT_NEAR(hyp.distance, std::sqrt(0.5), 1e-15);
    EXPECT_NEAR(hyp.closest_point[0], 0.5, 1e-15);
    EXPECT_NEAR(hyp.closest_point[1], 0.5, 1e-15);
  }

  TEST(WallGeometryFacet, NormalByTheRightHandRule)
  {
    const Vector<3> a(0, 0, 0), b(1, 0, 0), c(1, 1, 0), d(0, 1, 0);
    EXPECT_EQ(dem::walls::make_convex_facet({a, b, c, d}).unit_normal, Vector<3>(0, 0, 1));
    EXPECT_EQ(dem::walls::make_convex_facet({d, c, b, a}).unit_normal, Vector<3>(0, 0, -1));
    const ConvexFacet f = dem::walls::make_convex_facet({a, b, c});
    EXPECT_EQ(f.n_vertices, 3);
    EXPECT_EQ(f.vertices[2], c);
    // Small and far from the origin is fine (the tolerances are relative).
    const Vector<3> o(1e3, -2e3, 5e2);
    EXPECT_NO_THROW(dem::walls::make_convex_facet({o + 1e-3 * a, o + 1e-3 * b, o + 1e-3 * c}));
    // Off-plane by far less than 1e-9 of the size is accepted.
    EXPECT_NO_THROW(dem::walls::make_convex_facet({a, b, Vector<3>(1, 1, 1e-12), d}));
    // A collinear extra vertex on an edge is accepted.
    EXPECT_NO_THROW(dem::walls::make_convex_facet({a, Vector<3>(0.5, 0, 0), b, c, d}));
  }

  TEST(WallGeometryFacet, InvalidFacetsThrow)
  {
    using dem::walls::make_convex_facet;
    const Vector<3> a(0, 0, 0), b(1, 0, 0), c(1, 1, 0), d(0, 1, 0);
    // Two vertices.
    EXPECT_THROW(make_convex_facet({a, b}), std::invalid_argument);
    // Nine vertices.
    EXPECT_THROW(make_convex_facet(regular_polygon(9, 1.0, a, Vector<3>(1, 0, 0), Vector<3>(0, 1, 0))),
                 std::invalid_argument);
    // Non-planar quads, grossly and slightly (still a million times the
    // tolerance) warped.
    EXPECT_THROW(make_convex_facet({a, b, Vector<3>(1, 1, 0.1), d}), std::invalid_argument);
    EXPECT_THROW(make_convex_facet({a, b, Vector<3>(1, 1, 1e-3), d}), std::invalid_argument);
    // A non-convex pentagon (a reflex corner at (1, 0.5)).
    EXPECT_THROW(make_convex_facet(
                     {a, Vector<3>(2, 0, 0), Vector<3>(2, 2, 0), Vector<3>(1, 0.5, 0), Vector<3>(0, 2, 0)}),
                 std::invalid_argument);
    // A pentagram (every corner turns the same way, but it is self-intersecting).
    const std::vector<Vector<3>> pentagon = regular_polygon(5, 1.0, a, Vector<3>(1, 0, 0),
                                                            Vector<3>(0, 1, 0));
    EXPECT_THROW(make_convex_facet({pentagon[0], pentagon[2], pentagon[4], pentagon[1], pentagon[3]}),
                 std::invalid_argument);
    // A triangle traversed twice, on the same corners and on corners moved by
    // 1e-10 (distinct, and within the convexity tolerance).
    EXPECT_THROW(make_convex_facet({a, b, d, a, b, d}), std::invalid_argument);
    const Vector<3> shift(1e-10, 2e-10, 0);
    EXPECT_THROW(make_convex_facet({a, b, d, a + shift, b - shift, d + shift}), std::invalid_argument);
    // Collinear points; a repeated corner; a repeated point on an edge; a
    // non-finite coordinate.
    EXPECT_THROW(make_convex_facet({a, b, Vector<3>(2, 0, 0)}), std::invalid_argument);
    EXPECT_THROW(make_convex_facet({a, b, b, c}), std::invalid_argument);
    const Vector<3> m(0.5, 0, 0);
    EXPECT_THROW(make_convex_facet({a, m, m, b, c, d}), std::invalid_argument);
    EXPECT_THROW(make_convex_facet({a, b, Vector<3>(1, std::nan(""), 0)}), std::invalid_argument);

    // The message says what is wrong.
    try
      {
        make_convex_facet({a, b});
        FAIL() << "no exception";
      }
    catch (const std::invalid_argument &e)
      {
        EXPECT_NE(std::string(e.what()).find("3 to 8 vertices"), std::string::npos) << e.what();
      }
  }

  // ---------------------------------------------------------------------------
  // Cylinder
  // ---------------------------------------------------------------------------

  /// Samples the lateral surface on an n_angle x n_axial grid (rims included).
  Samples sample_cylinder(const Cylinder &c, const int n_angle, const int n_axial)
  {
    const Vector<3> e1 = dem::walls::detail::perpendicular(c.axis);
    const Vector<3> e2 = c.axis.cross(e1);
    Samples         samples;
    for (int i = 0; i < n_angle; ++i)
      for (int j = 0; j < n_axial; ++j)
        {
          const double    angle = 2.0 * dem::pi * i / n_angle;
          const Vector<3> q     = c.base_centre + (c.height * j / (n_axial - 1)) * c.axis +
                              c.radius * (std::cos(angle) * e1 + std::sin(angle) * e2);
          samples.add(q);
        }
    // Grid spacings: an arc (longer than its chord) and an axial step.
    const double arc   = 2.0 * dem::pi * c.radius / n_angle;
    const double step  = c.height / (n_axial - 1);
    samples.resolution = std::hypot(arc, step);
    return samples;
  }

  void check_cylinder_against_samples(const Cylinder &c, std::mt19937 &rng)
  {
    const Samples   samples = sample_cylinder(c, 720, 200);
    const double    scale   = std::max(c.radius, c.height);
    const double    tight   = 1e-12 * scale;
    const Vector<3> e1      = dem::walls::detail::perpendicular(c.axis);
    const Vector<3> e2      = c.axis.cross(e1);

    int n_side = 0, n_rim = 0;
    for (int k = 0; k < 300; ++k)
      {
        // On the contact side of the surface, some past the ends.
        const double    rho    = c.contact_from_inside ? c.radius * std::sqrt(uniform(rng, 0, 0.999))
                                                       : c.radius * uniform(rng, 1.001, 2.5);
        const double    angle  = uniform(rng, 0, 2 * dem::pi);
        const double    s      = uniform(rng, -0.3, 1.3) * c.height;
        const Vector<3> radial = std::cos(angle) * e1 + std::sin(angle) * e2;
        const Vector<3> x      = c.base_centre + s * c.axis + rho * radial;

        const WallProximity<3> p = dem::walls::cylinder_proximity(c, x);
        ASSERT_TRUE(p.found);

        // The closest point is on the surface between the rims.
        const Vector<3> dq = p.closest_point - c.base_centre;
        const double    sq = dq.dot(c.axis);
        EXPECT_GE(sq, -tight);
        EXPECT_LE(sq, c.height + tight);
        EXPECT_NEAR((dq - sq * c.axis).norm(), c.radius, tight);
        (s < 0 || s > c.height ? n_rim : n_side) += 1;

        // Distance and normal agree with the closest point.
        EXPECT_NEAR(p.distance, (x - p.closest_point).norm(), tight);
        EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
        EXPECT_LE((p.closest_point + p.distance * p.normal - x).norm(), tight);
        // The normal points to the axis side from inside, away from outside.
        if (c.contact_from_inside)
          EXPECT_LE(p.normal.dot(radial), 1e-12);
        else
          EXPECT_GE(p.normal.dot(radial), -1e-12);

        const double reference = brute_force_distance(samples, x);
        EXPECT_GE(reference, p.distance - tight);
        EXPECT_LE(reference, p.distance + samples.resolution);

        // The same point seen from the other side has escaped.
        Cylinder other            = c;
        other.contact_from_inside = !c.contact_from_inside;
        EXPECT_FALSE(dem::walls::cylinder_proximity(other, x).found);
      }
    EXPECT_GT(n_side, 50);
    EXPECT_GT(n_rim, 50);
  }

  TEST(WallGeometryCylinder, InsideMatchesBruteForce)
  {
    std::mt19937 rng(3);
    check_cylinder_against_samples({Vector<3>(0.2, -0.1, 0.4), Vector<3>(1, 2, -0.5).normalized(), 0.8, 2.0,
                                    true},
                                   rng);
  }

  TEST(WallGeometryCylinder, OutsideMatchesBruteForce)
  {
    std::mt19937 rng(5);
    check_cylinder_against_samples({Vector<3>(-1.0, 0.5, 0.0), Vector<3>(0.3, -0.2, 0.9).normalized(), 0.5,
                                    1.5, false},
                                   rng);
  }

  TEST(WallGeometryCylinder, InsideNormalPointsTowardsTheAxis)
  {
    const Cylinder drum{Vector<3>(0, 0, 0), Vector<3>(0, 0, 1), 1.0, 2.0, true};

    const WallProximity<3> p = dem::walls::cylinder_proximity(drum, Vector<3>(0.3, 0, 1));
    EXPECT_TRUE(p.found);
    EXPECT_DOUBLE_EQ(p.distance, 0.7);
    EXPECT_EQ(p.closest_point, Vector<3>(1, 0, 1));
    EXPECT_EQ(p.normal, Vector<3>(-1, 0, 0));
    EXPECT_NEAR(dem::walls::overlap(p, 0.75), 0.05, 1e-15);

    // Off the x axis, the normal is minus the radial direction.
    const WallProximity<3> q = dem::walls::cylinder_proximity(drum, Vector<3>(0.3, 0.4, 0.5));
    EXPECT_NEAR(q.distance, 0.5, 1e-15);
    EXPECT_LE((q.normal - Vector<3>(-0.6, -0.8, 0)).norm(), 1e-15);

    // On the surface: distance 0, still inwards.
    const WallProximity<3> on = dem::walls::cylinder_proximity(drum, Vector<3>(1, 0, 1));
    EXPECT_TRUE(on.found);
    EXPECT_EQ(on.distance, 0.0);
    EXPECT_EQ(on.normal, Vector<3>(-1, 0, 0));

    // Past the top: the rim circle.
    const WallProximity<3> rim = dem::walls::cylinder_proximity(drum, Vector<3>(0.8, 0, 2.3));
    EXPECT_TRUE(rim.found);
    EXPECT_EQ(rim.closest_point, Vector<3>(1, 0, 2));
    EXPECT_NEAR(rim.distance, std::sqrt(0.13), 1e-15);
    EXPECT_LE((rim.normal - Vector<3>(-0.2, 0, 0.3) / std::sqrt(0.13)).norm(), 1e-15);

    // On the axis: a radial direction, the same every time.
    const WallProximity<3> axis1 = dem::walls::cylinder_proximity(drum, Vector<3>(0, 0, 1.5));
    const WallProximity<3> axis2 = dem::walls::cylinder_proximity(drum, Vector<3>(0, 0, 1.5));
    EXPECT_TRUE(axis1.found);
    EXPECT_DOUBLE_EQ(axis1.distance, 1.0);
    EXPECT_NEAR(axis1.normal.norm(), 1.0, 1e-15);
    EXPECT_NEAR(axis1.normal.dot(drum.axis), 0.0, 1e-15);
    EXPECT_NEAR((axis1.closest_point - Vector<3>(0, 0, 1.5)).norm(), 1.0, 1e-15);
    EXPECT_EQ(axis1.normal, axis2.normal);
    EXPECT_EQ(axis1.closest_point, axis2.closest_point);
  }

  TEST(WallGeometryCylinder, OutsideContact)
  {
    const Cylinder         post{Vector<3>(0, 0, 0), Vector<3>(0, 0, 1), 1.0, 2.0, false};
    const WallProximity<3> p = dem::walls::cylinder_proximity(post, Vector<3>(1.5, 0, 1));
    EXPECT_TRUE(p.found);
    EXPECT_DOUBLE_EQ(p.distance, 0.5);
    EXPECT_EQ(p.normal, Vector<3>(1, 0, 0));

    const WallProximity<3> on = dem::walls::cylinder_proximity(post, Vector<3>(0, 1, 0.5));
    EXPECT_TRUE(on.found);
    EXPECT_EQ(on.distance, 0.0);
    EXPECT_EQ(on.normal, Vector<3>(0, 1, 0));

    // Below the base: the rim.
    const WallProximity<3> rim = dem::walls::cylinder_proximity(post, Vector<3>(0, 1.3, -0.4));
    EXPECT_TRUE(rim.found);
    EXPECT_EQ(rim.closest_point, Vector<3>(0, 1, 0));
    EXPECT_NEAR(rim.distance, 0.5, 1e-15);
  }

  TEST(WallGeometryCylinder, WrongSideIsNotFound)
  {
    const Cylinder drum{Vector<3>(0, 0, 0), Vector<3>(0, 0, 1), 1.0, 2.0, true};
    const Cylinder post{Vector<3>(0, 0, 0), Vector<3>(0, 0, 1), 1.0, 2.0, false};
    // Escaped from the drum (also past its end).
    EXPECT_FALSE(dem::walls::cylinder_proximity(drum, Vector<3>(1.2, 0, 1)).found);
    EXPECT_FALSE(dem::walls::cylinder_proximity(drum, Vector<3>(0, -1.01, 3)).found);
    // Inside the post, and on its axis.
    EXPECT_FALSE(dem::walls::cylinder_proximity(post, Vector<3>(0.5, 0, 1)).found);
    EXPECT_FALSE(dem::walls::cylinder_proximity(post, Vector<3>(0, 0, 1)).found);
    // The right sides are found.
    EXPECT_TRUE(dem::walls::cylinder_proximity(drum, Vector<3>(0.5, 0, 1)).found);
    EXPECT_TRUE(dem::walls::cylinder_proximity(post, Vector<3>(1.2, 0, 1)).found);
  }

  TEST(WallGeometryCylinder, PerpendicularIsUnitAndOrthogonal)
  {
    std::mt19937 rng(17);
    for (int k = 0; k < 100; ++k)
      {
        const Vector<3> axis = random_unit(rng);
        const Vector<3> p    = dem::walls::detail::perpendicular(axis);
        EXPECT_NEAR(p.norm(), 1.0, 1e-15);
        EXPECT_NEAR(p.dot(axis), 0.0, 1e-15);
      }
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(dem::walls::detail::perpendicular(Vector<3>::Unit(i)).dot(Vector<3>::Unit(i)), 0.0, 0.0);
  }
} // namespace
