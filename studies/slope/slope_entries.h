// The deck entries of a slope's geometry, shared by the slope studies (FE and
// DEM): height, slope angle, crest and toe lengths, foundation depth.
#pragma once

#include <studies/common/model_sections.h>
#include <studies/deck/deck.h>
#include <studies/slope/dem_slope.h>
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

  /// Declare the entries read_dem_slope_settings() reads beside the specimen
  /// and distribution entries: 'fill height' (default `fill`, over
  /// `height_of`, "the ground's height" say), 'equilibrium ratio' (that ends
  /// `ends`) and 'settling steps'.
  void declare_dem_slope_settings(Deck &deck, const std::string &fill, const std::string &height_of,
                                  const std::string &ends);

  /// How a ground of discs is built (build_dem_slope()) from the deck: the
  /// discs of `radii`, the seed of `spec`, the distribution of `dist`, and the
  /// current section's 'fill height', 'equilibrium ratio' and 'settling
  /// steps'; gravity g [m/s^2].
  DemSlopeSettings read_dem_slope_settings(const Deck &deck, const SpecimenEntries &spec,
                                           const dem::RadiusDistribution &radii,
                                           const DistributionEntries &dist, double g);
} // namespace studies::slope
