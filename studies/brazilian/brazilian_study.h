// The Brazilian (splitting) test of a bonded disc: tensile strength from the
// diametral load at failure, crack pattern.
#pragma once

#include <studies/deck/deck.h>

#include <string>
#include <vector>

namespace studies
{
  /// Declare the entries of the Brazilian study (section "brazilian"), 2D.
  void declare_brazilian_study(Deck &deck, int dim, const std::vector<std::string> &materials);

  /// Run it; returns the process exit code.
  template <int dim>
  int run_brazilian_study(Deck &deck, const std::vector<std::string> &materials);
} // namespace studies
