#include <studies/slope/limit_equilibrium.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

namespace studies::slope
{
  namespace
  {
    /// One slice of the sliding mass: the region between a linear piece of
    /// the ground surface and the arc over [x0, x1].
    struct Slice
    {
      double area = 0, centroid = 0; ///< [m^2], x of the centroid [m]
      double base_length = 0;        ///< of its arc [m]
      double base_offset = 0;        ///< x of the base's middle less the centre's x [m]
      double base_y = 0, top_y = 0;  ///< the arc and the surface at its middle [m]
    };

    double lower_arc(const SlipCircle &c, const double x)
    {
      const double u = x - c.x;
      return c.y - std::sqrt(std::max(0.0, c.radius * c.radius - u * u));
    }

    /// Integral of sqrt(R^2 - u^2) du.
    double root_integral(const double u, const double r)
    {
      const double s = std::clamp(u / r, -1.0, 1.0);
      return 0.5 * (u * std::sqrt(std::max(0.0, r * r - u * u)) + r * r * std::asin(s));
    }

    /// Integral of u sqrt(R^2 - u^2) du.
    double moment_integral(const double u, const double r)
    {
      const double w = std::max(0.0, r * r - u * u);
      return -w * std::sqrt(w) / 3;
    }

    Slice make_slice(const SlopeProfile &profile, const SlipCircle &c, const double x0, const double x1)
    {
      Slice        s;
      const double b = x1 - x0, xm = 0.5 * (x0 + x1), r = c.radius;
      const double u0 = x0 - c.x, u1 = x1 - c.x, um = xm - c.x;
      // The surface is linear over the slice: s(x) = s_m + q (x - x_m).
      const double top = profile.surface_at(xm);
      const double q   = (profile.surface_at(x1) - profile.surface_at(x0)) / b;
      // The arc is g(x) = y_c - sqrt(R^2 - u^2).
      const double root = root_integral(u1, r) - root_integral(u0, r);
      s.area            = b * (top - c.y) + root;
      // The first moment about x_m: of the surface q b^3 / 12, of -g the
      // integral of (u - u_m) sqrt(R^2 - u^2).
      const double moment = q * b * b * b / 12 + (moment_integral(u1, r) - moment_integral(u0, r)) -
                            um * root;
      s.centroid    = xm + (s.area > 0 ? moment / s.area : 0);
      s.base_length = r *
                      (std::asin(std::clamp(u1 / r, -1.0, 1.0)) - std::asin(std::clamp(u0 / r, -1.0, 1.0)));
      s.base_offset = um;
      s.base_y      = lower_arc(c, xm);
      s.top_y       = top;
      return s;
    }

    /// x where the circle's lower half crosses the ground surface.
    std::vector<double> crossings(const SlopeProfile &profile, const SlipCircle &c)
    {
      std::vector<double> x;
      const auto         &p = profile.surface();
      for (std::size_t k = 0; k + 1 < p.size(); ++k)
        {
          const double dx = p[k + 1][0] - p[k][0], dy = p[k + 1][1] - p[k][1];
          const double ax = p[k][0] - c.x, ay = p[k][1] - c.y;
          const double a = dx * dx + dy * dy, b = 2 * (dx * ax + dy * ay);
          const double cc   = ax * ax + ay * ay - c.radius * c.radius;
          const double disc = b * b - 4 * a * cc;
          if (disc < 0)
            continue;
          const double sq = std::sqrt(disc);
          for (const double t : {(-b - sq) / (2 * a), (-b + sq) / (2 * a)})
            if (t >= 0 && t <= 1 && p[k][1] + t * dy <= c.y)
              x.push_back(p[k][0] + t * dx);
        }
      return x;
    }

    CircleResult invalid(const std::string &reason)
    {
      CircleResult r;
      r.reason = reason;
      return r;
    }
  } // namespace

  CircleResult bishop_factor(const SlopeProfile &profile, const std::vector<SoilLayer> &layers,
                             const SlipCircle &circle, const BishopSettings &settings)
  {
    const double scale = std::max(profile.right() - profile.left(), profile.top() - profile.base());
    const double eps   = 1e-9 * scale;
    if (!(circle.radius > 0) || !std::isfinite(circle.x) || !std::isfinite(circle.y))
      return invalid("the radius must be above 0 and the centre finite");
    // The stretches of the lower arc's span where it runs below the surface.
    const double lo = std::max(profile.left(), circle.x - circle.radius);
    const double hi = std::min(profile.right(), circle.x + circle.radius);
    if (!(hi > lo))
      return invalid("the circle does not reach over the model");
    std::vector<double> points = crossings(profile, circle);
    points.push_back(lo);
    points.push_back(hi);
    std::sort(points.begin(), points.end());
    points.erase(std::remove_if(points.begin(), points.end(), [&](double x) { return x < lo || x > hi; }),
                 points.end());
    std::vector<std::array<double, 2>> stretches;
    for (std::size_t k = 0; k + 1 < points.size(); ++k)
      {
        const double a = points[k], b = points[k + 1];
        if (b - a <= eps)
          continue;
        const double m = 0.5 * (a + b);
        if (!(lower_arc(circle, m) < profile.surface_at(m)))
          continue;
        if (!stretches.empty() && a - stretches.back()[1] <= eps)
          stretches.back()[1] = b; // a touch, not a crossing
        else
          stretches.push_back({a, b});
      }
    if (stretches.empty())
      return invalid("the circle does not cut the ground");
    if (stretches.size() > 1)
      return invalid("the circle cuts the ground surface in more than one stretch");
    const double xa = stretches[0][0], xb = stretches[0][1];
    for (const double x : {xa, xb})
      {
        // An end at a side of the model that stands above the base is a
        // cut through that side, not an exit.
        const bool side = (x == profile.left() || x == profile.right()) &&
                          profile.surface_at(x) > profile.base() + eps;
        if (side || std::abs(lower_arc(circle, x) - profile.surface_at(x)) > 1e-6 * scale)
          return invalid(side ? "the circle leaves the model through its side"
                              : "the circle's centre lies below the ground surface");
      }
    if (xa < circle.x && circle.x < xb && circle.y - circle.radius < profile.base() - eps)
      return invalid("the circle goes below the base");

    // The slices: the stretch split at the surface's vertices, each piece
    // into slices of about the same width.
    std::vector<double> cuts{xa};
    for (const auto &p : profile.surface())
      if (p[0] > xa + eps && p[0] < xb - eps)
        cuts.push_back(p[0]);
    cuts.push_back(xb);
    std::vector<Slice> slices;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k)
      {
        const double length = cuts[k + 1] - cuts[k];
        const auto   n      = std::max<std::size_t>(1, static_cast<std::size_t>(
                                                    std::lround(settings.n_slices * length / (xb - xa))));
        for (std::size_t i = 0; i < n; ++i)
          slices.push_back(
              make_slice(profile, circle, cuts[k] + length * i / n, cuts[k] + length * (i + 1) / n));
      }

    CircleResult result;
    result.left_end  = {xa, profile.surface_at(xa)};
    result.right_end = {xb, profile.surface_at(xb)};
    result.n_slices  = slices.size();
    // Weights (per metre) from the layers' thickness at the slices' middles,
    // strengths at the bases' middles.
    std::vector<double> weight(slices.size()), cohesion(slices.size()), tan_phi(slices.size());
    double              driving_raw = 0;
    for (std::size_t i = 0; i < slices.size(); ++i)
      {
        const Slice &s         = slices[i];
        const double thickness = s.top_y - s.base_y;
        result.depth           = std::max(result.depth, thickness);
        double gamma_h         = 0;
        for (std::size_t l = 0; l < layers.size(); ++l)
          {
            // The top layer reaches up to the surface (as layer_at() has it).
            const double top    = l == 0 ? s.top_y : std::min(layers[l].top, s.top_y);
            const double bottom = l + 1 < layers.size() ? std::max(layers[l + 1].top, s.base_y) : s.base_y;
            if (top > bottom)
              gamma_h += layers[l].unit_weight * (top - bottom);
          }
        weight[i]             = thickness > 0 ? std::max(0.0, s.area) * gamma_h / thickness : 0;
        const SoilLayer &base = layer_at(layers, s.base_y);
        cohesion[i]           = base.cohesion;
        tan_phi[i]            = std::tan(base.friction_angle * M_PI / 180);
        result.weight += weight[i];
        driving_raw += weight[i] * (s.centroid - circle.x);
      }
    if (result.depth < settings.minimum_depth)
      return invalid("the sliding mass is thinner than the set minimum depth");
    if (!(std::abs(driving_raw) > 1e-12 * result.weight * circle.radius))
      return invalid("the sliding mass has no driving moment about the centre");
    // The sense of sliding: alpha is positive where the base dips in the
    // direction of motion.
    const double sense              = driving_raw > 0 ? 1 : -1;
    const double driving            = sense * driving_raw / circle.radius;
    double       resisting_ordinary = 0;
    for (std::size_t i = 0; i < slices.size(); ++i)
      {
        const double cos_a = (circle.y - slices[i].base_y) / circle.radius;
        resisting_ordinary += cohesion[i] * slices[i].base_length + weight[i] * cos_a * tan_phi[i];
      }
    double factor = resisting_ordinary / driving;
    if (!(factor > 0))
      {
        result.valid  = true;
        result.factor = 0;
        return result;
      }
    double smallest_m = 0;
    for (result.iterations = 1; result.iterations <= settings.max_iterations; ++result.iterations)
      {
        double resisting = 0;
        smallest_m       = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < slices.size(); ++i)
          {
            const double sin_a = sense * slices[i].base_offset / circle.radius;
            const double cos_a = (circle.y - slices[i].base_y) / circle.radius;
            const double m     = cos_a + sin_a * tan_phi[i] / factor;
            smallest_m         = std::min(smallest_m, m);
            if (!(m > 0))
              return invalid("m_alpha of a slice is not above 0 (the exit of the circle is too steep)");
            resisting += (cohesion[i] * slices[i].base_length * cos_a + weight[i] * tan_phi[i]) / m;
          }
        const double next = resisting / driving;
        const bool   done = std::abs(next - factor) <= settings.tolerance * factor;
        factor            = next;
        if (done)
          break;
      }
    if (result.iterations > settings.max_iterations)
      return invalid("the iteration for F did not converge");
    if (smallest_m < settings.minimum_m_alpha)
      return invalid("m_alpha of a slice is below the set minimum");
    result.valid  = true;
    result.factor = factor;
    return result;
  }

  namespace
  {
    /// A circle as three numbers in a box, and the box.
    using Parameters = std::array<double, 3>;
    struct Family
    {
      Parameters                                    lower, upper;
      std::function<SlipCircle(const Parameters &)> circle;
    };

    /// The point at arc length s along the ground surface.
    Point2 along_surface(const SlopeProfile &profile, double s)
    {
      const auto &p = profile.surface();
      for (std::size_t k = 0; k + 1 < p.size(); ++k)
        {
          const double length = std::hypot(p[k + 1][0] - p[k][0], p[k + 1][1] - p[k][1]);
          if (s <= length || k + 2 == p.size())
            {
              const double t = std::clamp(s / length, 0.0, 1.0);
              return {p[k][0] + t * (p[k + 1][0] - p[k][0]), p[k][1] + t * (p[k + 1][1] - p[k][1])};
            }
          s -= length;
        }
      return p.back();
    }

    double surface_length(const SlopeProfile &profile)
    {
      const auto &p = profile.surface();
      double      l = 0;
      for (std::size_t k = 0; k + 1 < p.size(); ++k)
        l += std::hypot(p[k + 1][0] - p[k][0], p[k + 1][1] - p[k][1]);
      return l;
    }
  } // namespace

  CriticalCircle critical_circle(const SlopeProfile &profile, const std::vector<SoilLayer> &layers,
                                 const BishopSettings &settings)
  {
    check_layers(layers);
    const double relief = std::max(profile.top() - profile.bottom(), 1e-3 * (profile.top() - profile.base()));
    const unsigned int n          = std::max(2u, settings.grid);
    const std::size_t  max_starts = 8;
    // Two families of circles, so that both usual bounds of the critical
    // circle are bounds of a parameter: (centre x, centre y, lowest point
    // y), where touching the base is a bound; and (arc length along the
    // surface of the two ends, half the central angle over 90 degrees),
    // where passing through the toe or a model side is one. Centres may lie
    // in front of the toe: the critical toe circle of a steep slope has its
    // centre there.
    const double        length = surface_length(profile);
    std::vector<Family> families;
    families.push_back({{profile.left() - 3 * relief, profile.bottom(), profile.base()},
                        {profile.right() + 3 * relief, profile.top() + 3 * relief, profile.top()},
                        [](const Parameters &p) {
                          return SlipCircle{p[0], p[1], p[1] - p[2]};
                        }});
    families.push_back({{0, 0, 0.02}, {length, length, 1}, [&profile](const Parameters &p) {
                          const Point2 a = along_surface(profile, std::min(p[0], p[1]));
                          const Point2 b = along_surface(profile, std::max(p[0], p[1]));
                          const double l = std::hypot(b[0] - a[0], b[1] - a[1]);
                          if (!(l > 0))
                            return SlipCircle{0, 0, 0};
                          // The centre on the chord's bisector, above it.
                          const double theta = 0.5 * M_PI * p[2];
                          const double h     = 0.5 * l / std::tan(theta);
                          const double nx = -(b[1] - a[1]) / l, ny = (b[0] - a[0]) / l;
                          return SlipCircle{0.5 * (a[0] + b[0]) + h * nx, 0.5 * (a[1] + b[1]) + h * ny,
                                            0.5 * l / std::sin(theta)};
                        }});
    CriticalCircle best;
    best.result.factor = std::numeric_limits<double>::infinity();
    auto evaluate      = [&](const SlipCircle &c) {
      ++best.n_circles;
      if (!(c.radius > 0))
        return std::numeric_limits<double>::infinity();
      const CircleResult r = bishop_factor(profile, layers, c, settings);
      if (!r.valid)
        return std::numeric_limits<double>::infinity();
      if (r.factor < best.result.factor)
        {
          best.circle = c;
          best.result = r;
        }
      return r.factor;
    };
    // Pattern-search directions: the 26 of {-1, 0, 1}^3 but 0, so that a
    // minimum on a bound oblique to the axes is still reached.
    std::vector<Parameters> directions;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k)
          if (i != 0 || j != 0 || k != 0)
            directions.push_back({double(i), double(j), double(k)});
    for (const Family &family : families)
      {
        Parameters step;
        for (unsigned int d = 0; d < 3; ++d)
          step[d] = (family.upper[d] - family.lower[d]) / n;
        std::vector<std::pair<double, Parameters>> grid;
        for (unsigned int i = 0; i < n; ++i)
          for (unsigned int j = 0; j < n; ++j)
            for (unsigned int k = 0; k < n; ++k)
              {
                const Parameters p{family.lower[0] + (i + 0.5) * step[0],
                                   family.lower[1] + (j + 0.5) * step[1],
                                   family.lower[2] + (k + 0.5) * step[2]};
                const double     f = evaluate(family.circle(p));
                if (std::isfinite(f))
                  grid.emplace_back(f, p);
              }
        std::sort(grid.begin(), grid.end(), [](const auto &a, const auto &b) { return a.first < b.first; });
        // Starts: the best grid circles, each two grid steps or more from
        // the others (one per basin, as far as the grid sees them).
        std::vector<std::pair<double, Parameters>> starts;
        for (const auto &g : grid)
          {
            if (starts.size() == max_starts)
              break;
            const bool near = std::any_of(starts.begin(), starts.end(), [&](const auto &o) {
              for (unsigned int a = 0; a < 3; ++a)
                if (std::abs(o.second[a] - g.second[a]) > 2.5 * step[a])
                  return false;
              return true;
            });
            if (!near)
              starts.push_back(g);
          }
        for (const auto &start : starts)
          {
            Parameters p = start.second;
            double     f = start.first;
            Parameters h = step;
            while (std::max({h[0] / step[0], h[1] / step[1], h[2] / step[2]}) > 1e-6)
              {
                bool moved = false;
                for (const Parameters &d : directions)
                  {
                    Parameters q = p;
                    for (unsigned int a = 0; a < 3; ++a)
                      q[a] = std::clamp(p[a] + d[a] * h[a], family.lower[a], family.upper[a]);
                    const double g = evaluate(family.circle(q));
                    if (g < f)
                      {
                        p     = q;
                        f     = g;
                        moved = true;
                        break;
                      }
                  }
                if (!moved)
                  for (auto &v : h)
                    v *= 0.5;
              }
          }
      }
    if (!std::isfinite(best.result.factor))
      throw std::runtime_error("slope stability: no valid slip circle in the search grid");
    return best;
  }
} // namespace studies::slope
