// The trapdoor study of arching by DEM: layers of discs of a list of heights
// over a strip of the base that is lowered slowly; the least load on the
// strip beside Terzaghi's arching formula with phi from biaxial tests of
// the same discs.
#pragma once

#include <studies/study_setup.h>

namespace studies
{
  void declare_trapdoor_study(Deck &deck, const StudySetup &setup);
  int  run_trapdoor_study_2d(Deck &deck, const StudySetup &setup);
} // namespace studies
