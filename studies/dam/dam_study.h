// The rockfill-dam study by DEM: a dam of discs built in lifts, shaken at its
// base by a scaled acceleration record for a list of peak accelerations, with
// its own period from a sine sweep held against the shear-beam closed form.
#pragma once

#include <studies/study_setup.h>

namespace studies
{
  void declare_dam_study(Deck &deck, const StudySetup &setup);
  /// The plane study (discs); the slice of spheres is to come.
  int run_dam_study_2d(Deck &deck, const StudySetup &setup);
} // namespace studies
