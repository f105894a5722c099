#include <dem/contact/linear_law.h>
#include <studies/common/lattice.h>
#include <studies/far_field/far_field_common.h>

#include <cmath>

namespace studies::coupled
{
  dem::Material lattice_material(const double stiffness, const double density, const double friction)
  {
    dem::Material m;
    m.name     = "lattice";
    m.density  = density;
    m.friction = friction;
    // The pair's stiffness is the two sides' in series.
    m.contact.set("normal stiffness", 2 * stiffness);
    m.contact.set("shear stiffness", 2 * stiffness);
    m.contact.fill_defaults(dem::LinearLaw::entries());
    return m;
  }

  void add_lattice(dem::Simulation<2> &sim, const dem::Vector<2> &lower, const dem::Vector<2> &upper,
                   const double radius, const double density, const double dx, const double dy,
                   const std::uint8_t fixity)
  {
    std::uint64_t id = sim.particles.size() + 1;
    for (double y = lower[1] + 0.5 * dy; y < upper[1]; y += dy)
      for (double x = lower[0] + 0.5 * dx; x < upper[0]; x += dx)
        {
          const std::size_t i     = sim.particles.add(dem::Vector<2>(x, y), radius, density, 0, id++);
          sim.particles.fixity[i] = fixity;
        }
  }

  void declare_lattice(Deck &deck, const std::string &stiffness_description)
  {
    using dealii::Patterns::Double;
    using far_field::max_double;
    deck.declare("disc radius", "0.01", Double(1e-9, max_double), "m", "Radius of the lattice's discs.");
    deck.declare("contact stiffness", "1e6", Double(1e-9, max_double), "N/m", stiffness_description);
    deck.declare("disc density", "2650", Double(1e-9, max_double), "kg/m^3", "Density of the discs.");
    deck.declare("element size", "0.1", Double(1e-9, max_double), "m",
                 "Size of the far field's square cells.");
  }

  bool whole_multiple(const double a, const double b) { return std::abs(a / b - std::round(a / b)) < 1e-9; }
} // namespace studies::coupled
