// The direct shear test of a granular specimen (PFC textbook, chapter 2).
#pragma once

#include <studies/study_setup.h>

namespace studies
{
  /// Declare the entries of a direct shear study in the setup's dimension,
  /// with the deck's material and measurement-region names.
  void declare_direct_shear_study(Deck &deck, const StudySetup &setup);

  /// Run it; returns the process exit code.
  template <int dim>
  int run_direct_shear_study(Deck &deck, const StudySetup &setup);
} // namespace studies
