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

  /// Declare the bond entries in the current section (PFC 5+ parameter
  /// names in the descriptions; the PFC 3/4 strengths as an alternative).
  void declare_bond_entries(Deck &deck);

  /// Read them (in the same section); bad values are deck errors naming the key.
  BondEntries read_bond_entries(Deck &deck, std::uint64_t seed);
} // namespace studies
