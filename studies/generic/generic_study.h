// The generic study: particles from a file or generated at random, walls from
// the deck, run for a time or to equilibrium, with history, snapshots and
// trajectories.
#pragma once

#include <studies/deck/deck.h>

#include <string>
#include <vector>

namespace studies
{
  /// Names of the named subsections a deck uses (learnt in the first pass).
  struct DeckNames
  {
    std::vector<std::string> materials{"example"};
    std::vector<std::string> walls{"example"};
    std::vector<std::string> regions{"example"};
    std::vector<std::string> stages{"example"};
  };

  /// Declare every entry of the generic study for a model of `dim` dimensions.
  void declare_generic_study(Deck &deck, int dim, const DeckNames &names);

  /// Build and run the model of a parsed deck; returns the process exit code.
  template <int dim>
  int run_generic_study(Deck &deck, const DeckNames &names);
} // namespace studies
