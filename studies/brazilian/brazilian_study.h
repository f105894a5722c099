// Tests of bonded specimens: the Brazilian (splitting) test of a disc (2D) or
// of a cylinder loaded across a diameter (3D), tensile strength from the
// diametral load at failure, and the uniaxial compression of a rectangle (2D)
// or a cylinder (3D), UCS and Young's modulus; crack patterns.
#pragma once

#include <studies/study_setup.h>

namespace studies
{
  /// Declare the entries of the setup's study, "brazilian" or "uniaxial
  /// compression" (its section has the same name), in its dimension.
  void declare_brazilian_study(Deck &deck, const StudySetup &setup);

  /// Run it; returns the process exit code.
  template <int dim>
  int run_brazilian_study(Deck &deck, const StudySetup &setup);
} // namespace studies
