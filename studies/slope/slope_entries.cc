#include <studies/slope/slope_entries.h>

#include <limits>

namespace studies::slope
{
  void declare_slope_geometry(Deck &deck, const std::string &crest, const std::string &toe,
                              const std::string &foundation)
  {
    using dealii::Patterns::Double;
    const double inf = std::numeric_limits<double>::max();
    deck.declare("height", "10", Double(1e-9, inf), "m", "Height H of the slope, toe to crest.");
    deck.declare("slope angle", "26.565", Double(1, 90), "deg", "Inclination of the face.");
    deck.declare("crest length", crest, Double(1e-9, inf), "m", "Level ground behind the crest.");
    deck.declare("toe length", toe, Double(0, inf), "m",
                 "Level ground in front of the toe (needs a foundation).");
    deck.declare("foundation depth", foundation, Double(0, inf), "m",
                 "Depth of the ground under the toe down to a rough, fixed base (0: the base at the toe).");
  }

  SlopeProfile read_slope_geometry(const Deck &deck)
  {
    const double toe = deck.get_double("toe length"), foundation = deck.get_double("foundation depth");
    if (toe > 0 && foundation == 0)
      deck.fail("toe length", "0 where the foundation depth is 0 (level ground in front of the toe needs a "
                              "foundation under it)");
    return SlopeProfile::simple(deck.get_double("height"), deck.get_double("slope angle"),
                                deck.get_double("crest length"), toe, foundation);
  }

  void declare_dem_slope_settings(Deck &deck, const std::string &fill, const std::string &height_of,
                                  const std::string &ends)
  {
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    deck.declare("fill height", fill, Double(1, 10), "-",
                 "Height of the distributed packing over " + height_of +
                     ": the settled deposit must still cover the ground surface before the cut.");
    deck.declare("equilibrium ratio", "1e-4", Double(1e-12, 1), "-",
                 "Unbalanced-force ratio that ends " + ends + ".");
    deck.declare("settling steps", "500000", Integer(1), "-", "Cap on the steps of each settling.");
  }

  DemSlopeSettings read_dem_slope_settings(const Deck &deck, const SpecimenEntries &spec,
                                           const dem::RadiusDistribution &radii,
                                           const DistributionEntries &dist, const double g)
  {
    DemSlopeSettings build;
    build.radii                = radii;
    build.radii.dimension      = 2;
    build.seed                 = spec.seed;
    build.porosity             = dist.porosity;
    build.overlap_limit        = dist.overlap_limit;
    build.relaxation_tolerance = dist.relaxation_tolerance;
    build.relaxation_steps     = dist.relaxation_steps;
    build.fill_height          = deck.get_double("fill height");
    build.gravity              = g;
    build.equilibrium_ratio    = deck.get_double("equilibrium ratio");
    build.max_settle_steps     = static_cast<std::size_t>(deck.get_integer("settling steps"));
    return build;
  }
} // namespace studies::slope
