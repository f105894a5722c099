// Reading a deck in its two passes and running the study it describes.
#pragma once

#include <studies/deck/deck.h>
#include <studies/study_registry.h>

#include <memory>
#include <string>

namespace studies
{
  /// A deck read in full and checked against its declarations.
  struct LoadedDeck
  {
    std::unique_ptr<Deck> deck;
    StudySetup            setup;
    const StudyEntry     *entry = nullptr; ///< the setup's study in the registry
  };

  /// Declare the top-level entries (study, dimension, materials, walls, sweep).
  void declare_top_level(Deck &deck);

  /// Read `file` (both passes); throws DeckError with file, section and key.
  LoadedDeck load_deck(const std::string &file);

  /// Read and run `file`; returns the process exit code (0 done, 2 diverged).
  int run_deck(const std::string &file);

  /// The reference of every deck entry of `study` (a name of the registry)
  /// in `dim` dimensions. With `prm` true, a deck of all defaults instead (a
  /// starting point).
  void print_parameter_reference(std::ostream &out, int dim, bool prm, const std::string &study = "generic");
} // namespace studies
