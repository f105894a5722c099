// The cyclic-loading study: one consolidated biaxial (2D) or triaxial (3D)
// specimen cycled under strain control at a list of strain amplitudes, one
// run per amplitude in parallel processes; the modulus-reduction and
// damping curves against the amplitude with their Hardin-Drnevich fits.
#pragma once

#include <studies/study_setup.h>

namespace studies
{
  /// The compression study's entries and the 'cyclic loading' section.
  void declare_cyclic_study(Deck &deck, const StudySetup &setup);

  /// Run it; returns the process exit code (the largest of the runs').
  template <int dim>
  int run_cyclic_study(Deck &deck, const StudySetup &setup);
} // namespace studies
