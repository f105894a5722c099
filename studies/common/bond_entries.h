// Deck entries of the bonds a study installs (PFC linearpbond / linearcbond).
#pragma once

#include <dem/bonds/bond_parameters.h>
#include <studies/deck/deck.h>

#include <cstdint>
#include <string>

namespace studies
{
  /// The bonds as the deck gives them.
  struct BondEntries
  {
    std::string                 model = "parallel"; ///< parallel | contact
    dem::ParallelBondParameters parallel;
    dem::ContactBondParameters  contact;
    /// Pairs closer than this share of the smaller radius are bonded [-].
    double gap_ratio = 0;
  };

  /// The parallel-bond entries (pb_emod or pb_kn / pb_ks, pb_kratio, pb_ten,
  /// pb_coh with their deviations, pb_fa, pb_rmul, pb_mcf) in the current
  /// section: descriptions start with `who` ("" or e.g. "Agglomerates: "),
  /// the strengths default to `strength` [Pa]; `pfc34` mentions the PFC 3/4
  /// strengths given through the same entries.
  void declare_parallel_bond_entries(Deck &deck, const std::string &who, const std::string &strength,
                                     bool pfc34);
  /// Read them (pb_fa as given; the seed is left to the caller).
  dem::ParallelBondParameters read_parallel_bond_entries(Deck &deck);

  /// Declare the bond entries in the current section (PFC 5+ parameter
  /// names in the descriptions; the PFC 3/4 strengths as an alternative).
  void declare_bond_entries(Deck &deck);

  /// Read them (in the same section); bad values are deck errors naming the key.
  BondEntries read_bond_entries(Deck &deck, std::uint64_t seed);
} // namespace studies
