// Biaxial (2D) and triaxial (3D, cubical specimen) compression tests under a
// constant confining pressure, the calibration tests of DEM micro-parameters.
#pragma once

#include <studies/study_setup.h>

#include <string>

namespace studies
{
  /// The deck section of the study: "biaxial" in 2D, "triaxial" in 3D.
  std::string compression_section(int dim);

  /// The folder of the test at confining pressure `confining` [Pa] in the
  /// output directory: "confining_100kPa".
  std::string compression_case_name(double confining);

  /// Declare the entries of a compression study in the setup's dimension,
  /// with the deck's material and measurement-region names.
  void declare_compression_study(Deck &deck, const StudySetup &setup);

  /// Run it; returns the process exit code.
  template <int dim>
  int run_compression_study(Deck &deck, const StudySetup &setup);
} // namespace studies
