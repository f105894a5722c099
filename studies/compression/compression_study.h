// Biaxial (2D) and triaxial (3D, cubical specimen) compression tests under a
// constant confining pressure, the calibration tests of DEM micro-parameters.
#pragma once

#include <studies/deck/deck.h>

#include <string>
#include <vector>

namespace studies
{
  /// The deck section of the study: "biaxial" in 2D, "triaxial" in 3D.
  std::string compression_section(int dim);

  /// Declare the entries of a compression study in `dim` dimensions, with the
  /// deck's material and measurement-region names.
  void declare_compression_study(Deck &deck, int dim, const std::vector<std::string> &materials,
                                 const std::vector<std::string> &regions);

  /// Run it; returns the process exit code.
  template <int dim>
  int run_compression_study(Deck &deck, const std::vector<std::string> &materials,
                            const std::vector<std::string> &regions);
} // namespace studies
