// The generic study: particles from a file or generated at random, walls from
// the deck, run for a time or to equilibrium, with history, snapshots and
// trajectories.
#pragma once

#include <studies/study_setup.h>

namespace studies
{
  /// Declare every entry of the generic study for a model of `dim` dimensions.
  void declare_generic_study(Deck &deck, const StudySetup &setup);

  /// Build and run the model of a parsed deck; returns the process exit code.
  template <int dim>
  int run_generic_study(Deck &deck, const StudySetup &setup);
} // namespace studies
