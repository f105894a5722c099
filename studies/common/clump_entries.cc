#include <studies/common/clump_entries.h>
#include <studies/common/model_sections.h>

#include <stdexcept>

namespace studies
{
  void declare_clump_section(Deck &deck, const int dim)
  {
    deck.enter("clumps");
    deck.declare("placement", "none", Selection("none|replace balls"), "",
                 "none: no clumps; replace balls: every particle of the particles section is "
                 "replaced by a rigid clump of the template below, scaled to the particle's "
                 "volume (volume-equivalent diameter, PFC clump replicate with diameter), with its "
                 "centre, density, material and velocity and a random orientation. With source = "
                 "generate the particles are placed apart by the clumps' bounding radius, so the "
                 "clumps do not overlap. docs/clumps.md.");
    deck.declare("pebbles", "", points_pattern(dim + 1, 0, 10000), "m (any scale)",
                 std::string("The template's pebbles in its own frame, '") +
                     (dim == 2 ? "x, y, radius" : "x, y, z, radius") +
                     "' separated by ';' (PFC clump template); only their shape counts, the "
                     "template is scaled to each particle. Mass, centroid and inertia are those of "
                     "the union of the pebbles (overlaps counted once).");
    deck.declare("mass resolution", "0", Integer(0), "-",
                 "Rows per axis of the integration of the union's mass properties; 0: the "
                 "default (20000 in 2D, 500 in 3D: relative error below 1e-6 and 1e-4).");
    deck.declare("seed", "1", Integer(0), "-", "Random seed of the clumps' orientations.");
    deck.leave();
  }

  template <int dim>
  dem::ClumpTemplate<dim> read_clump_template(const Deck &deck, const std::string &key,
                                              const unsigned int resolution)
  {
    const auto points = deck.get_points<dim + 1>(key);
    if (points.empty())
      deck.fail(key, "at least one pebble");
    std::vector<dem::Pebble<dim>> pebbles;
    for (const auto &p : points)
      {
        if (!(p[dim] > 0))
          deck.fail(key, "positive pebble radii (the last number of each pebble)");
        pebbles.push_back({dem::Vector<dim>(p.template head<dim>()), p[dim]});
      }
    return dem::ClumpTemplate<dim>(pebbles, resolution ? resolution : dem::default_mass_resolution<dim>,
                                   "deck");
  }

  template <int dim>
  ClumpEntries<dim> read_clump_section(Deck &deck)
  {
    ClumpEntries<dim> c;
    deck.enter("clumps");
    c.placement = deck.get("placement");
    c.seed      = static_cast<std::uint64_t>(deck.get_integer("seed"));
    if (c.enabled())
      {
        const auto resolution = static_cast<unsigned int>(deck.get_integer("mass resolution"));
        if (resolution != 0 && resolution < 8)
          deck.fail("mass resolution", "0 (the default) or at least 8 rows");
        c.shape = read_clump_template<dim>(deck, "pebbles", resolution);
      }
    deck.leave();
    return c;
  }

  template dem::ClumpTemplate<2> read_clump_template<2>(const Deck &, const std::string &, unsigned int);
  template dem::ClumpTemplate<3> read_clump_template<3>(const Deck &, const std::string &, unsigned int);
  template ClumpEntries<2>       read_clump_section<2>(Deck &);
  template ClumpEntries<3>       read_clump_section<3>(Deck &);
} // namespace studies
