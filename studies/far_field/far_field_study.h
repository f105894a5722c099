// Continuum (all-FE) studies on the far field: a circular tunnel under
// in-situ stress, a shallow tunnel dug in stages, the factor of safety of a
// slope, the seismic response of a soil column and of an embankment.
#pragma once

#include <studies/deck/deck.h>
#include <studies/study_setup.h>

namespace studies
{
  namespace far_field
  {
    // Each study's entries and driver, inside the study's own subsection.
    void declare_tunnel(Deck &deck);
    int  run_tunnel(Deck &deck);
    void declare_shallow_tunnel(Deck &deck);
    int  run_shallow_tunnel(Deck &deck);
    void declare_slope(Deck &deck);
    int  run_slope(Deck &deck);
    void declare_site_response(Deck &deck);
    int  run_site_response(Deck &deck);
    void declare_embankment(Deck &deck);
    int  run_embankment(Deck &deck);
  } // namespace far_field

  /// `declare` inside the subsection named after the study (registry form).
  template <void (*declare)(Deck &)>
  void declare_far_field_study(Deck &deck, const StudySetup &setup)
  {
    deck.enter(setup.study);
    declare(deck);
    deck.leave();
  }

  /// `run` inside the study's subsection, with MPI started, on every rank of
  /// the run (rank 0 writes the files); returns the process exit code.
  int run_far_field_study(Deck &deck, const StudySetup &setup, int (*run)(Deck &));

  /// The registry form of run_far_field_study.
  template <int (*run)(Deck &)>
  int run_far_field_study(Deck &deck, const StudySetup &setup)
  {
    return run_far_field_study(deck, setup, run);
  }
} // namespace studies
