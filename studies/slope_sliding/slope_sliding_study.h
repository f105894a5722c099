// The slope-sliding study by DEM: a slope of discs built by deposit and cut,
// its factor of safety by strength reduction, held against Bishop's method
// for the same slope.
#pragma once

#include <studies/study_setup.h>

namespace studies
{
  void declare_slope_sliding_study(Deck &deck, const StudySetup &setup);
  /// The plane study (discs); the slice of spheres is to come.
  int run_slope_sliding_study_2d(Deck &deck, const StudySetup &setup);
} // namespace studies
