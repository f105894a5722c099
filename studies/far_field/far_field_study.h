// Continuum (all-FE) studies on the far field: a circular tunnel under
// in-situ stress, the factor of safety of a slope, and the seismic response
// of a soil column.
#pragma once

#include <studies/deck/deck.h>

#include <string>

namespace studies
{
  /// True for the studies run on the far field alone.
  bool is_far_field_study(const std::string &study);

  /// Declare the entries of `study` ("tunnel", "slope" or "site response").
  void declare_far_field_study(Deck &deck, const std::string &study);

  /// Run it (on every MPI rank of the run; rank 0 writes the files); returns
  /// the process exit code.
  int run_far_field_study(Deck &deck, const std::string &study);
} // namespace studies
