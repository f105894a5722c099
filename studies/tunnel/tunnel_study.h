// The tunnel-excavation study by DEM (plane strain): a ground of discs built
// under gravity, a circular tunnel dug out and the removed discs' support
// released in stages, with the settlement trough, the ground loss, the
// loosened zone and the arch over the crown, the stress round the opening.
#pragma once

#include <studies/study_setup.h>

namespace studies
{
  void declare_tunnel_excavation_study(Deck &deck, const StudySetup &setup);
  /// The plane study (discs); the face of spheres is to come.
  int run_tunnel_excavation_study_2d(Deck &deck, const StudySetup &setup);
} // namespace studies
