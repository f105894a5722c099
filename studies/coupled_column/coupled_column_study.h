// The coupled soil column study (COUPLING.md, T-C7): a column of ground on
// rock whose middle third is a DEM zone, under a vertically incident shear
// pulse and a scaled El Centro record, beside the same column all far field
// and the closed form of a layer on an elastic half-space.
#pragma once

#include <studies/deck/deck.h>

namespace studies::coupled
{
  void declare_column_study(Deck &deck);
  int  run_column_study(Deck &deck);
} // namespace studies::coupled
