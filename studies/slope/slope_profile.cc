#include <studies/slope/slope_profile.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace studies::slope
{
  namespace
  {
    [[noreturn]] void fail(const std::string &what) { throw std::invalid_argument("slope profile: " + what); }
  } // namespace

  SlopeProfile::SlopeProfile(std::vector<Point2> surface, const double base)
      : surface_(std::move(surface)), base_(base)
  {
    if (surface_.size() < 2)
      fail("the ground surface needs at least two points");
    for (std::size_t i = 0; i < surface_.size(); ++i)
      {
        if (!std::isfinite(surface_[i][0]) || !std::isfinite(surface_[i][1]))
          fail("point " + std::to_string(i + 1) + " of the ground surface is not finite");
        if (i > 0 && !(surface_[i][0] > surface_[i - 1][0]))
          fail("the x of the ground surface must increase (point " + std::to_string(i + 1) + ")");
        if (!(surface_[i][1] >= base_))
          {
            std::ostringstream s;
            s << "the base (y = " << base_ << ") must not lie above the ground surface (point " << i + 1
              << " at y = " << surface_[i][1] << ")";
            fail(s.str());
          }
      }
    if (!(top() > base_))
      fail("the ground surface must rise above the base somewhere");
  }

  SlopeProfile SlopeProfile::simple(const double height, const double angle, const double crest,
                                    const double toe, const double foundation)
  {
    if (!(height > 0))
      fail("the height must be above 0");
    if (!(angle > 0 && angle <= 90))
      fail("the slope angle must lie in (0, 90] degrees");
    if (!(crest > 0))
      fail("the crest length must be above 0");
    if (!(foundation >= 0) || !(toe >= 0))
      fail("the foundation depth and the toe length must not be below 0");
    if (toe > 0 && foundation == 0)
      fail("a toe length needs a foundation depth above 0");
    // A vertical face as a face of a thousandth of the height's run, so
    // that x still increases.
    const double        run = angle == 90 ? 1e-3 * height : height / std::tan(angle * M_PI / 180);
    std::vector<Point2> surface;
    if (toe > 0)
      surface.push_back({-toe, 0});
    surface.push_back({0, 0});
    surface.push_back({run, height});
    surface.push_back({run + crest, height});
    return SlopeProfile(std::move(surface), -foundation);
  }

  double SlopeProfile::top() const
  {
    double y = surface_.front()[1];
    for (const auto &p : surface_)
      y = std::max(y, p[1]);
    return y;
  }

  double SlopeProfile::bottom() const
  {
    double y = surface_.front()[1];
    for (const auto &p : surface_)
      y = std::min(y, p[1]);
    return y;
  }

  double SlopeProfile::surface_at(const double x) const
  {
    if (x <= left())
      return surface_.front()[1];
    if (x >= right())
      return surface_.back()[1];
    const auto   next = std::upper_bound(surface_.begin(), surface_.end(), x,
                                         [](const double v, const Point2 &p) { return v < p[0]; });
    const auto  &b    = *next;
    const auto  &a    = *(next - 1);
    const double t    = (x - a[0]) / (b[0] - a[0]);
    return a[1] + t * (b[1] - a[1]);
  }

  bool SlopeProfile::contains(const Point2 &p) const
  {
    return p[0] >= left() && p[0] <= right() && p[1] >= base_ && p[1] <= surface_at(p[0]);
  }

  std::vector<Point2> SlopeProfile::polygon() const
  {
    std::vector<Point2> polygon{{left(), base_}, {right(), base_}};
    for (auto p = surface_.rbegin(); p != surface_.rend(); ++p)
      polygon.push_back(*p);
    return polygon;
  }

  double SlopeProfile::area() const
  {
    const auto p = polygon();
    double     a = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const auto &u = p[i], &v = p[(i + 1) % p.size()];
        a += u[0] * v[1] - v[0] * u[1];
      }
    return 0.5 * a;
  }

  void check_layers(const std::vector<SoilLayer> &layers)
  {
    if (layers.empty())
      throw std::invalid_argument("soil layers: at least one is needed");
    for (std::size_t i = 0; i < layers.size(); ++i)
      {
        const auto       &l    = layers[i];
        const std::string name = "soil layer " + std::to_string(i + 1) + ": ";
        if (i > 0 && !(l.top < layers[i - 1].top))
          throw std::invalid_argument(name + "its top must lie below the top of the layer above");
        if (!(l.unit_weight > 0))
          throw std::invalid_argument(name + "the unit weight must be above 0");
        if (!(l.cohesion >= 0))
          throw std::invalid_argument(name + "the cohesion must not be below 0");
        if (!(l.friction_angle >= 0 && l.friction_angle < 90))
          throw std::invalid_argument(name + "the friction angle must lie in [0, 90) degrees");
      }
  }

  const SoilLayer &layer_at(const std::vector<SoilLayer> &layers, const double y)
  {
    for (std::size_t i = 1; i < layers.size(); ++i)
      if (y > layers[i].top)
        return layers[i - 1];
    return layers.back();
  }
} // namespace studies::slope
