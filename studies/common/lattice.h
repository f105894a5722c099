// What the coupled studies' DEM zones share: a regular lattice of discs with
// linear contacts whose elastic constants have a closed form, and the deck
// entries that give it.
#pragma once

#include <dem/simulation.h>
#include <studies/deck/deck.h>

#include <cstdint>

namespace studies::coupled
{
  /// A linear-contact material whose contacts (the two bodies' springs in
  /// series) have normal and shear stiffness `stiffness`.
  dem::Material lattice_material(double stiffness, double density, double friction);

  /// Discs of `radius` centred at lower + (i + 1/2) dx, lower + (j + 1/2) dy
  /// inside [lower, upper) (2D), of material 0, each with `fixity`.
  void add_lattice(dem::Simulation<2> &sim, const dem::Vector<2> &lower, const dem::Vector<2> &upper,
                   double radius, double density, double dx, double dy, std::uint8_t fixity);

  /// `disc radius`, `contact stiffness` (with its description), `disc density`, `element size`.
  void declare_lattice(Deck &deck, const std::string &stiffness_description);

  /// The entries of declare_lattice() into a set-up with members radius,
  /// stiffness, disc_density and cell.
  template <class Setup>
  void read_lattice(const Deck &deck, Setup &s)
  {
    s.radius       = deck.get_double("disc radius");
    s.stiffness    = deck.get_double("contact stiffness");
    s.disc_density = deck.get_double("disc density");
    s.cell         = deck.get_double("element size");
  }

  /// Whether a is a whole multiple of b (to 1e-9).
  bool whole_multiple(double a, double b);

  /// Stop with a message naming `key` unless `length` is a whole number of
  /// the set-up's elements and of its disc diameters.
  template <class Setup>
  void require_cells_and_discs(const Deck &deck, const std::string &key, const double length, const Setup &s)
  {
    if (!whole_multiple(length, s.cell) || !whole_multiple(length, 2 * s.radius))
      deck.fail(key, "a whole number of elements and of disc diameters");
  }
} // namespace studies::coupled
