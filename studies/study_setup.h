// What every study's declare and run functions are given: the uniform
// signature that lets one table (studies/study_registry.h) list them all.
#pragma once

#include <studies/deck/deck.h>

#include <string>
#include <vector>

namespace studies
{
  /// Names of the named subsections a deck uses (learnt in the first pass).
  struct DeckNames
  {
    std::vector<std::string> materials{"example"};
    std::vector<std::string> walls{"example"};
    std::vector<std::string> regions{"example"};
    std::vector<std::string> stages{"example"};
  };

  /// A study's choice from the deck's first pass: its name (the deck's
  /// `study`), its dimension and the names of its named subsections. The
  /// defaults (one example of each name) serve the parameter reference.
  struct StudySetup
  {
    std::string study     = "generic";
    int         dimension = 2;
    DeckNames   names;
  };

  /// Declares a study's entries (second pass of the deck).
  using DeclareStudy = void (*)(Deck &deck, const StudySetup &setup);

  /// Runs a study from its parsed deck; returns the process exit code
  /// (0 done, 2 diverged, 3 failed).
  using RunStudy = int (*)(Deck &deck, const StudySetup &setup);
} // namespace studies
