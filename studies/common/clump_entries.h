// Deck entries of rigid clumps (PFC clump templates and clump replicate).
#pragma once

#include <dem/clumps/clump_template.h>
#include <studies/deck/deck.h>

#include <cstdint>
#include <optional>
#include <string>

namespace studies
{
  /// The clumps as the deck gives them.
  template <int dim>
  struct ClumpEntries
  {
    /// none | replace balls
    std::string placement = "none";
    /// The template (when placement is not none).
    std::optional<dem::ClumpTemplate<dim>> shape;
    /// Seed of the clumps' random orientations.
    std::uint64_t seed = 1;

    bool enabled() const { return placement != "none"; }
  };

  /// Declare `subsection clumps` (docs/clumps.md).
  void declare_clump_section(Deck &deck, int dim);

  /// The clump template of entry `key` of the current section ("x, y[, z],
  /// radius" per pebble, separated by ';'), its mass properties at
  /// `resolution` rows per axis (0: the default); bad pebbles are deck
  /// errors naming the key.
  template <int dim>
  dem::ClumpTemplate<dim> read_clump_template(const Deck &deck, const std::string &key,
                                              unsigned int resolution = 0);

  /// Read `subsection clumps`; bad values are deck errors naming the key.
  template <int dim>
  ClumpEntries<dim> read_clump_section(Deck &deck);
} // namespace studies
