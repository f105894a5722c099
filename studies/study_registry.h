// The one list of studies. Everything that names the studies reads it: the
// deck's `study` entry, the usage text, `demfem print-parameters` and
// `demfem list-studies`, the parameter reference in docs/parameters/
// (scripts/update_docs.sh) and the deck tests. Adding a study in C++ is its
// own files and one row in study_registry.cc (docs/how_to/add_a_study.md).
#pragma once

#include <studies/study_setup.h>

#include <ostream>
#include <string>
#include <vector>

namespace studies
{
  /// One study: a row of the registry.
  struct StudyEntry
  {
    std::string  name;            ///< the deck's `study` value
    std::string  summary;         ///< what it is, for the deck reference and the usage text
    std::string  output_section;  ///< the section whose `output directory` holds its results
    bool         needs_materials; ///< false for the continuum (all-FE) studies
    DeclareStudy declare;         ///< its entries (second pass of the deck)
    RunStudy     run_2d;          ///< its driver in 2D, or nullptr
    RunStudy     run_3d;          ///< its driver in 3D, or nullptr

    /// The driver in `dim` dimensions, or nullptr where the study has none.
    RunStudy run(int dim) const { return dim == 2 ? run_2d : dim == 3 ? run_3d : nullptr; }
    /// The dimensions it runs in: {2}, {3} or {2, 3}.
    std::vector<int> dimensions() const;
    /// "2D", "3D" or "2D, 3D".
    std::string dimensions_text() const;
    /// The file of its parameter reference in `dim` dimensions, in docs/parameters/
    /// ("direct shear", 3 -> "direct_shear_3d.txt").
    std::string reference_file(int dim) const;
  };

  /// Every study, the generic study first.
  const std::vector<StudyEntry> &study_registry();

  /// The study named `name`, or nullptr.
  const StudyEntry *find_study(const std::string &name);

  /// The names of the studies (of those that run in `dim` dimensions, with
  /// `dim` 2 or 3) joined by `separator`, each in `quote` marks.
  std::string study_names(const std::string &separator, const std::string &quote = "", int dim = 0);

  /// `demfem list-studies`: one line per study with its dimensions and summary.
  void print_study_list(std::ostream &out);

  /// `demfem list-studies --references`: one line per parameter reference,
  /// "study<TAB>dimension<TAB>file" (read by scripts/update_docs.sh).
  void print_reference_list(std::ostream &out);
} // namespace studies
