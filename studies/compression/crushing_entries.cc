#include <dem/crushing/fragment_pattern.h>
#include <studies/common/bond_entries.h>
#include <studies/common/model_sections.h>
#include <studies/compression/crushing_entries.h>

#include <string>

namespace studies::compression
{
  void declare_crushing_entries(Deck &deck, const int dim)
  {
    deck.enter("crushing");
    deck.declare("enabled", "false", dealii::Patterns::Bool(), "",
                 "Crushable grains (docs/breakage.md), by the 'method' below. Not with the membrane (its "
                 "discs are particles too).");
    deck.declare("method", "replacement", Selection("replacement|agglomerates"), "",
                 "replacement: while the platens load the specimen, every 'check interval' steps each "
                 "grain whose stress reaches its strength is replaced by 'fragments per grain' equal "
                 "fragments inside it, of the parent's mass (the entries from 'measure' to 'check "
                 "interval'); agglomerates: before the tests each grain is replaced by a cluster of "
                 "pebbles on a close-packed lattice inside it, of the grain's mass, joined by parallel "
                 "bonds to the pebbles of the same grain only, so a grain breaks when its bonds break "
                 "(Robertson & Bolton 2001; Cheng, Nakata & Bolton 2003; the 'pebbles' and 'bond' "
                 "entries).");
    deck.declare("measure", "max contact force", Selection("max contact force|octahedral shear"), "",
                 "The grain's stress compared with its strength: max contact force: F_max / d^2 (3D) or "
                 "F_max / d (2D, unit thickness), F_max the largest contact force on the grain (McDowell "
                 "& Bolton 1998); octahedral shear: the octahedral shear stress of the grain's average "
                 "stress (3D; McDowell & de Bono 2013), the largest in-plane shear stress in 2D.");
    deck.declare("characteristic strength", "0", Double(0, max_double), "Pa",
                 "sigma_0 of Weibull's distribution: 37 % of the grains of the reference diameter "
                 "survive this stress; must be positive when crushing is enabled.");
    deck.declare("reference diameter", "1e-3", Double(0, max_double), "m",
                 "d_0, the grain size that sigma_0 refers to.");
    deck.declare("weibull modulus", "3", Double(0, max_double), "-",
                 "m: the strength of a grain of diameter d is sigma_0 (d/d_0)^(-e/m) (-ln U)^(1/m), U "
                 "uniform per grain from its id and the seed; 0: every grain has the strength sigma_0.");
    deck.declare("size exponent", dim == 2 ? "2" : "3", Double(0, max_double), "-",
                 std::string("e, the exponent of d/d_0 in the survival probability exp(-(d/d_0)^e "
                             "(sigma/sigma_0)^m): 3 by volume (McDowell & Bolton 1998), 2 by the area of "
                             "a disc; the default here: ") +
                     (dim == 2 ? "2 (discs)." : "3 (spheres)."));
    deck.declare("minimum diameter", "0.2e-3", Double(0, max_double), "m",
                 "Comminution limit: grains of this diameter or smaller never crush; positive, and "
                 "below the largest grain (2 x 'maximum radius').");
    deck.declare("fragments per grain", "2", dealii::Patterns::Integer(2, 4), "-",
                 std::string("Equal fragments that replace a crushed grain: ") +
                     (dim == 2 ? "2 or 3 discs." : "2 or 4 spheres.") +
                     " Two split along the grain's minor principal stress direction.");
    deck.declare("check interval", "100", Integer(1), "steps",
                 "Steps between two checks of the criterion (and replacements) during the loading.");
    deck.declare("pebbles per diameter", "5", Double(0, max_double), "-",
                 "Agglomerates: k >= 2, the pebble radius is R / k for a grain of radius R (k pebbles span a "
                 "diameter; 2D: k = 3 gives 7 pebbles per grain, 5 gives 19, 7 gives 37).");
    deck.declare(
        "pebble radius variation", "0", Double(0, max_double), "-",
        "Agglomerates: delta in [0, 0.5), each pebble's radius is (R / k)(1 - delta u), u uniform in [0, 1) "
        "from the seed; the pebbles of a grain are bonded to their lattice neighbours (gaps up "
        "to 2 delta R / k).");
    declare_parallel_bond_entries(deck, "Agglomerates: ", "0", false);
    deck.declare("hardin lower size", "0.074e-3", Double(0, max_double), "m",
                 "Lower size of Hardin's breakage potential (Hardin 1985: the No. 200 sieve), below the "
                 "largest grain.");
    deck.declare("einav minimum size", "0", Double(0, max_double), "m",
                 "d_m of Einav's ultimate fractal gradation (Einav 2007), below the largest grain; 0: "
                 "the smallest fragment a grain at the comminution limit gives (its diameter times the "
                 "fragment-to-parent size ratio), with agglomerates the smallest pebble's diameter.");
    deck.declare("einav fractal dimension", "2.5", Double(0, 3), "-",
                 "Fractal dimension a of Einav's ultimate gradation, 0 < a < 3.");
    deck.declare("gradations per test", "3", Integer(1, 1000), "-",
                 "Gradation curves written per test to gradation.csv: at the start of the loading and "
                 "after every 1/n of it.");
    deck.leave();
  }

  CrushingEntries read_crushing_entries(Deck &deck, const int dim, const double minimum_radius,
                                        const double maximum_radius, const std::uint64_t seed)
  {
    CrushingEntries e;
    deck.enter("crushing");
    e.enabled = deck.get_bool("enabled");
    if (!e.enabled)
      {
        deck.leave();
        return e;
      }
    e.method              = deck.get("method") == "agglomerates" ? CrushingEntries::Method::agglomerates
                                                                 : CrushingEntries::Method::replacement;
    e.hardin_lower_size   = deck.get_double("hardin lower size");
    e.einav_minimum_size  = deck.get_double("einav minimum size");
    e.fractal_dimension   = deck.get_double("einav fractal dimension");
    e.gradations_per_test = static_cast<unsigned int>(deck.get_integer("gradations per test"));
    const double largest  = 2 * maximum_radius;
    if (e.method == CrushingEntries::Method::agglomerates)
      {
        auto &a                = e.agglomerate;
        a.pebbles_per_diameter = deck.get_double("pebbles per diameter");
        a.radius_variation     = deck.get_double("pebble radius variation");
        a.seed                 = seed;
        auto &p                = e.bond;
        p                      = read_parallel_bond_entries(deck);
        p.seed                 = seed;
        if (!(a.pebbles_per_diameter >= 2))
          deck.fail("pebbles per diameter", "at least 2 (the pebble radius is R / k)");
        if (!(a.radius_variation < 0.5))
          deck.fail("pebble radius variation", "a variation in [0, 0.5)");
        if (!(p.effective_modulus > 0) && !(p.normal_stiffness > 0 && p.shear_stiffness > 0))
          deck.fail("bond effective modulus",
                    "a positive modulus, or positive 'bond normal stiffness' and 'bond "
                    "shear stiffness'");
        if (!(p.tensile_strength.mean > 0))
          deck.fail("bond tensile strength", "a positive tensile strength with 'method = agglomerates'");
        if (!(p.cohesion.mean > 0))
          deck.fail("bond cohesion", "a positive cohesion with 'method = agglomerates'");
        // The smallest fragment: one pebble of the smallest grain.
        const double smallest_pebble = 2 * minimum_radius / a.pebbles_per_diameter * (1 - a.radius_variation);
        if (e.einav_minimum_size == 0)
          e.einav_minimum_size = smallest_pebble;
        if (!(e.einav_minimum_size < largest))
          deck.fail("einav minimum size",
                    "a size below the largest grain's diameter, 2 x 'maximum radius' = " +
                        std::to_string(largest) + " m");
        if (!(e.hardin_lower_size > 0 && e.hardin_lower_size < largest))
          deck.fail("hardin lower size", "a positive size below the largest grain's diameter, 2 x 'maximum "
                                         "radius' = " +
                                             std::to_string(largest) + " m");
        if (!(e.fractal_dimension > 0 && e.fractal_dimension < 3))
          deck.fail("einav fractal dimension", "a fractal dimension in (0, 3)");
        deck.leave();
        return e;
      }
    auto &c              = e.criterion;
    c.measure            = deck.get("measure") == "octahedral shear"
                               ? dem::CrushingCriterion::Measure::octahedral_shear
                               : dem::CrushingCriterion::Measure::max_contact_force;
    c.strength           = deck.get_double("characteristic strength");
    c.reference_diameter = deck.get_double("reference diameter");
    c.weibull_modulus    = deck.get_double("weibull modulus");
    c.size_exponent      = deck.get_double("size exponent");
    c.minimum_diameter   = deck.get_double("minimum diameter");
    c.seed               = seed;
    e.n_fragments        = static_cast<unsigned int>(deck.get_integer("fragments per grain"));
    e.check_interval     = static_cast<std::uint64_t>(deck.get_integer("check interval"));

    if (!(c.strength > 0))
      deck.fail("characteristic strength", "a positive strength when crushing is enabled");
    if (!(c.reference_diameter > 0))
      deck.fail("reference diameter", "a positive diameter");
    if (!(c.minimum_diameter > 0))
      deck.fail("minimum diameter", "a positive comminution limit (without one, fragments would crush "
                                    "again and again to ever smaller sizes)");
    if (!(c.minimum_diameter < largest))
      deck.fail("minimum diameter", "a diameter below the largest grain's, 2 x 'maximum radius' = " +
                                        std::to_string(largest) + " m (else no grain can crush)");
    const bool allowed = e.n_fragments == 2 || (dim == 2 ? e.n_fragments == 3 : e.n_fragments == 4);
    if (!allowed)
      deck.fail("fragments per grain", dim == 2 ? "2 or 3 (discs in 2D)" : "2 or 4 (spheres in 3D)");
    if (e.einav_minimum_size == 0)
      {
        // The smallest fragment: a grain just above the limit, split.
        const double ratio   = dim == 2
                                   ? dem::fragment_pattern<2>(e.n_fragments, dem::Vector<2>::UnitX()).radius
                                   : dem::fragment_pattern<3>(e.n_fragments, dem::Vector<3>::UnitX()).radius;
        e.einav_minimum_size = ratio * c.minimum_diameter;
      }
    if (!(e.einav_minimum_size < largest))
      deck.fail("einav minimum size", "a size below the largest grain's diameter, 2 x 'maximum radius' = " +
                                          std::to_string(largest) + " m");
    if (!(e.fractal_dimension > 0 && e.fractal_dimension < 3))
      deck.fail("einav fractal dimension", "a fractal dimension in (0, 3)");
    if (!(e.hardin_lower_size > 0 && e.hardin_lower_size < largest))
      deck.fail("hardin lower size", "a positive size below the largest grain's diameter, 2 x 'maximum "
                                     "radius' = " +
                                         std::to_string(largest) + " m");
    deck.leave();
    return e;
  }
} // namespace studies::compression
