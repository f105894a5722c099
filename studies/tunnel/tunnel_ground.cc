#include <studies/tunnel/tunnel_ground.h>

#include <stdexcept>
#include <string>

namespace studies::tunnel
{
  slope::SlopeProfile TunnelGround::profile() const
  {
    return slope::SlopeProfile({{-side, height()}, {side, height()}}, 0);
  }

  void TunnelGround::check() const
  {
    if (!(diameter > 0))
      throw std::invalid_argument("diameter: above 0");
    if (!(cover > 0))
      throw std::invalid_argument("cover: above 0 (a cover of " + std::to_string(cover) +
                                  " m puts the crown at or above the ground surface: the tunnel cuts it)");
    if (!(side >= diameter))
      throw std::invalid_argument("side distance: at least a diameter from the axis to each side");
    if (!(below_invert >= 0.5 * diameter))
      throw std::invalid_argument("depth below invert: at least half a diameter");
  }
} // namespace studies::tunnel
