// The deck entries of a slope's geometry, shared by the slope studies (FE and
// DEM): height, slope angle, crest and toe lengths, foundation depth.
#pragma once

#include <studies/deck/deck.h>
#include <studies/slope/slope_profile.h>

#include <string>

namespace studies::slope
{
  /// Declare the geometry's entries in the current section, with the given
  /// defaults of the crest length, the toe length and the foundation depth [m].
  void declare_slope_geometry(Deck &deck, const std::string &crest, const std::string &toe,
                              const std::string &foundation);

  /// The profile of those entries; a toe length without a foundation fails
  /// naming `toe length`.
  SlopeProfile read_slope_geometry(const Deck &deck);
} // namespace studies::slope
