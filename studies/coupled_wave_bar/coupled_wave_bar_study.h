// The coupled wave bar study (COUPLING.md, T-C3): a plane P pulse through far
// field - DEM zone - far field, swept over the band's width and alpha_min.
#pragma once

#include <studies/deck/deck.h>

namespace studies::coupled
{
  void declare_wave_bar_study(Deck &deck);
  int  run_wave_bar_study(Deck &deck);
} // namespace studies::coupled
