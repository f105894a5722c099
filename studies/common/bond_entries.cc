#include <studies/common/bond_entries.h>
#include <studies/common/model_sections.h>

#include <limits>
#include <stdexcept>

namespace studies
{
  void declare_parallel_bond_entries(Deck &deck, const std::string &who, const std::string &strength,
                                     const bool pfc34)
  {
    auto text = [&who](const std::string &what) {
      // "pb_kn." -> "pb_kn." or "Agglomerates: pb_kn."
      return who + what;
    };
    deck.declare("bond effective modulus", "0", Double(0, max_double), "Pa",
                 text("pb_emod: with a value > 0, pb_kn = pb_emod / (R_1 + R_2) per bond and pb_ks = "
                      "pb_kn / 'bond stiffness ratio' (PFC's deformability method) instead of the two "
                      "stiffnesses below."));
    deck.declare("bond stiffness ratio", "1", Double(1e-12, max_double), "-",
                 text("pb_kratio = pb_kn / pb_ks."));
    deck.declare("bond normal stiffness", "0", Double(0, max_double), "Pa/m", text("pb_kn."));
    deck.declare("bond shear stiffness", "0", Double(0, max_double), "Pa/m", text("pb_ks."));
    deck.declare("bond tensile strength", strength, Double(0, max_double), "Pa",
                 text(std::string("pb_ten (mean; parallel bonds)") +
                      (pfc34 ? ", or pb_nstren with 'bond strengths = normal and shear'." : ".")));
    deck.declare("bond tensile strength deviation", "0", Double(0, max_double), "Pa",
                 text("Standard deviation of the tensile strength (normal distribution, drawn per bond "
                      "from the deck's seed)."));
    deck.declare("bond cohesion", strength, Double(0, max_double), "Pa",
                 text(std::string("pb_coh (mean)") +
                      (pfc34 ? ", or pb_sstren with 'bond strengths = normal and shear'." : ".")));
    deck.declare("bond cohesion deviation", "0", Double(0, max_double), "Pa",
                 text("Standard deviation of the cohesion."));
    deck.declare("bond friction angle", "0", Double(0, 89.999), "deg",
                 text("pb_fa: the shear strength is pb_coh - sigma tan(pb_fa), sigma the bond's normal "
                      "stress (tension positive)."));
    deck.declare("bond radius multiplier", "1", Double(1e-6, max_double), "-",
                 text("pb_rmul: the bond radius is pb_rmul min(R_1, R_2)."));
    deck.declare("bond moment contribution", "1", Double(0, 1), "-",
                 text("pb_mcf: share of the bending (and twisting) moment in the bond's stresses."));
  }

  dem::ParallelBondParameters read_parallel_bond_entries(Deck &deck)
  {
    dem::ParallelBondParameters p;
    p.effective_modulus   = deck.get_double("bond effective modulus");
    p.stiffness_ratio     = deck.get_double("bond stiffness ratio");
    p.normal_stiffness    = deck.get_double("bond normal stiffness");
    p.shear_stiffness     = deck.get_double("bond shear stiffness");
    p.tensile_strength    = {deck.get_double("bond tensile strength"),
                             deck.get_double("bond tensile strength deviation")};
    p.cohesion            = {deck.get_double("bond cohesion"), deck.get_double("bond cohesion deviation")};
    p.friction_angle      = deck.get_double("bond friction angle");
    p.radius_multiplier   = deck.get_double("bond radius multiplier");
    p.moment_contribution = deck.get_double("bond moment contribution");
    return p;
  }

  void declare_bond_entries(Deck &deck)
  {
    deck.declare("bond model", "parallel", Selection("parallel|contact"), "",
                 "parallel: PFC's linear parallel bond (linearpbond), a cement disc that carries "
                 "force and moment in parallel with the linear contact; contact: PFC's contact bond "
                 "(linearcbond), the linear springs carry tension and do not slip while bonded. "
                 "docs/bonds.md.");
    deck.declare("bond gap ratio", "0.1", Double(0, max_double), "-",
                 "Pairs whose gap is at most this share of the smaller radius are bonded.");
    declare_parallel_bond_entries(deck, "", "1e6", true);
    deck.declare("bond strengths", "tension and cohesion", Selection("tension and cohesion|normal and shear"),
                 "",
                 "tension and cohesion: PFC 5+ (pb_ten, pb_coh, pb_fa); normal and shear: the "
                 "PFC 3/4 strengths pb_nstren, pb_sstren given as 'bond tensile strength' and "
                 "'bond cohesion' (pb_fa = 0).");
    deck.declare("contact bond normal strength", "1", Double(0, max_double), "N",
                 "cb_tenf (mean) of contact bonds.");
    deck.declare("contact bond shear strength", "1", Double(0, max_double), "N",
                 "cb_shearf (mean) of contact bonds.");
    deck.declare("contact bond strength deviation", "0", Double(0, max_double), "-",
                 "Standard deviation of both contact bond strengths, as a share of their means.");
  }

  BondEntries read_bond_entries(Deck &deck, const std::uint64_t seed)
  {
    BondEntries b;
    b.model     = deck.get("bond model");
    b.gap_ratio = deck.get_double("bond gap ratio");
    b.parallel  = read_parallel_bond_entries(deck);
    auto &p     = b.parallel;
    if (deck.get("bond strengths") == "normal and shear")
      p.friction_angle = 0;
    p.seed = seed;
    if (b.model == "parallel" && !(p.effective_modulus > 0) &&
        !(p.normal_stiffness > 0 && p.shear_stiffness > 0))
      deck.fail("bond effective modulus",
                "a positive modulus, or positive 'bond normal stiffness' and 'bond shear "
                "stiffness'");
    const double share        = deck.get_double("contact bond strength deviation");
    const double nf           = deck.get_double("contact bond normal strength"),
                 sf           = deck.get_double("contact bond shear strength");
    b.contact.normal_strength = {nf, share * nf};
    b.contact.shear_strength  = {sf, share * sf};
    b.contact.seed            = seed;
    return b;
  }
} // namespace studies
