// The direct shear test of a granular specimen (PFC textbook, chapter 2).
#pragma once

#include <studies/deck/deck.h>

#include <string>
#include <vector>

namespace studies
{
  /// Declare the entries of a direct shear study in `dim` dimensions, with
  /// the deck's material and measurement-region names.
  void declare_direct_shear_study(Deck &deck, int dim, const std::vector<std::string> &materials,
                                  const std::vector<std::string> &regions);

  /// Run it; returns the process exit code.
  template <int dim>
  int run_direct_shear_study(Deck &deck, const std::vector<std::string> &materials,
                             const std::vector<std::string> &regions);
} // namespace studies
