#include <studies/dam/dam_section.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace studies::dam
{
  namespace
  {
    constexpr double degrees = 180 / M_PI;
  }

  void DamSection::check(const double steepest) const
  {
    auto positive = [](const double v, const char *what) {
      if (!(v > 0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("dam section: the ") + what + " must be above 0");
    };
    positive(height, "height");
    positive(crest_width, "crest width");
    auto face = [&](const double s, const char *what) {
      if (!(s >= steepest) || !std::isfinite(s))
        throw std::invalid_argument(std::string("dam section: the ") + what + " must be at least " +
                                    std::to_string(steepest) +
                                    " horizontal per vertical (a face of at most " +
                                    std::to_string(std::atan(1 / steepest) * degrees) + " degrees)");
    };
    face(upstream_slope, "upstream slope");
    face(downstream_slope, "downstream slope");
    if (!(foundation_length >= 0) || !std::isfinite(foundation_length))
      throw std::invalid_argument("dam section: the foundation length must not be negative");
  }

  double DamSection::upstream_angle() const { return std::atan(1 / upstream_slope) * degrees; }
  double DamSection::downstream_angle() const { return std::atan(1 / downstream_slope) * degrees; }

  slope::SlopeProfile DamSection::profile() const
  {
    check();
    std::vector<Point2> surface;
    if (foundation_length > 0)
      surface.push_back({left(), 0});
    surface.push_back({upstream_toe(), 0});
    surface.push_back({-0.5 * crest_width, height});
    surface.push_back({0.5 * crest_width, height});
    surface.push_back({downstream_toe(), 0});
    if (foundation_length > 0)
      surface.push_back({right(), 0});
    return slope::SlopeProfile(std::move(surface), 0);
  }

  double DamSection::shear_beam_period(const double shear_wave_velocity) const
  {
    return 2 * M_PI * height / (2.404825557695773 * shear_wave_velocity);
  }
} // namespace studies::dam
