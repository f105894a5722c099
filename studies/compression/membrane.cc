#include <dem/core/polygon.h>
#include <studies/compression/membrane.h>

#include <algorithm>
#include <stdexcept>

namespace studies::compression
{
  namespace
  {
    double platen_level(const dem::Simulation<2> &sim, const std::size_t w)
    {
      return std::get<dem::WallShape<2>::Segment>(sim.walls[w].shape).a[1];
    }

    /// The group bit that marks membrane discs (for the bond selection).
    constexpr unsigned int membrane_group = 7;
  } // namespace

  Membrane Membrane::build(dem::Simulation<2> &sim, const double x_left, const double x_right,
                           const double y_bottom, const double y_top, const double radius,
                           const std::uint16_t material, const double link_stiffness, const double pressure,
                           const std::size_t bottom_platen, const std::size_t top_platen)
  {
    const double height = y_top - y_bottom;
    if (!(radius > 0) || !(height > 4 * radius))
      throw std::invalid_argument("the membrane discs must be well below a quarter of the specimen's height");
    Membrane   m;
    const auto n_discs = static_cast<std::size_t>(std::ceil(height / (2 * radius)));
    m.radius           = height / (2.0 * static_cast<double>(n_discs)); // a whole number of touching discs
    m.pressure         = pressure;
    m.material         = material;
    m.bottom           = bottom_platen;
    m.top              = top_platen;
    std::uint64_t id   = 0;
    for (const auto i : sim.particles.id)
      id = std::max(id, i);
    const double density = sim.materials.at(material).density;
    for (const bool right_side : {false, true})
      {
        const double x = right_side ? x_right + m.radius : x_left - m.radius;
        for (std::size_t k = 0; k < n_discs; ++k)
          {
            const double y = y_bottom + m.radius * static_cast<double>(2 * k + 1);
            const auto   i = sim.particles.add(dem::Vector<2>(x, y), m.radius, density, material, ++id);
            sim.particles.groups[i] |= 1u << membrane_group;
            if (k == 0 || k + 1 == n_discs)
              sim.particles.fixity[i] |= dem::fixity::translation(1);
            (right_side ? m.right : m.left).push_back(id);
          }
      }
    sim.request_rebuild();
    // Neighbours (they touch; the next but one are a diameter apart) joined by
    // unbreakable ties, contact bonds that resist separation and shear but
    // not compression: the chain holds the grains in as a latex membrane
    // does, and shortens with the specimen (its discs overlap) carrying
    // hardly any axial load, as a membrane wrinkles; it bends freely at the
    // joints.
    dem::ContactBondParameters bond;
    bond.normal_strength.mean  = std::numeric_limits<double>::max();
    bond.shear_strength.mean   = std::numeric_limits<double>::max();
    bond.normal_stiffness      = link_stiffness;
    bond.shear_stiffness       = link_stiffness;
    bond.compression_stiffness = 0;
    auto selection             = dem::BondSelection<2>::in_group(membrane_group);
    selection.gap_ratio        = 1e-6;
    const std::size_t n_bonds  = sim.install_contact_bonds(bond, selection);
    if (n_bonds != 2 * (n_discs - 1))
      throw std::logic_error("the membrane chains got " + std::to_string(n_bonds) + " bonds instead of " +
                             std::to_string(2 * (n_discs - 1)));
    return m;
  }

  Membrane Membrane::recover(const dem::Simulation<2> &sim, const std::uint16_t material,
                             const double pressure, const std::size_t bottom_platen,
                             const std::size_t top_platen)
  {
    Membrane                                      m;
    std::vector<std::pair<std::uint64_t, double>> discs;
    double                                        centre = 0;
    std::size_t                                   count  = 0;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      if (sim.particles.material[i] == material)
        {
          discs.emplace_back(sim.particles.id[i], sim.particles.position[i][0]);
          m.radius = sim.particles.radius[i];
        }
      else
        {
          centre += sim.particles.position[i][0];
          ++count;
        }
    centre /= static_cast<double>(std::max<std::size_t>(count, 1));
    std::sort(discs.begin(), discs.end());
    for (const auto &[id, x] : discs)
      (x < centre ? m.left : m.right).push_back(id);
    m.pressure = pressure;
    m.material = material;
    m.bottom   = bottom_platen;
    m.top      = top_platen;
    return m;
  }

  std::vector<dem::Vector<2>> Membrane::positions_by_id(const dem::Simulation<2> &sim) const
  {
    std::uint64_t largest = 0;
    for (const auto id : sim.particles.id)
      largest = std::max(largest, id);
    std::vector<dem::Vector<2>> x(largest + 1, dem::Vector<2>::Zero());
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      x[sim.particles.id[i]] = sim.particles.position[i];
    return x;
  }

  void Membrane::apply_pressure(dem::Simulation<2> &sim) const
  {
    // Local index by id, in a buffer kept across steps (no allocation per step).
    std::uint64_t largest = 0;
    for (const auto id : sim.particles.id)
      largest = std::max(largest, id);
    auto &index = index_of_id_;
    index.resize(largest + 1);
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      index[sim.particles.id[i]] = i;
    const double y_bottom = platen_level(sim, bottom), y_top = platen_level(sim, top);
    for (const bool right_side : {false, true})
      {
        const auto  &chain = right_side ? right : left;
        const auto   n     = chain.size();
        const double turn  = right_side ? -1.0 : 1.0; // J t = turn (t_y, -t_x) points inwards
        auto         at    = [&](const std::size_t k) { return sim.particles.position[index[chain[k]]]; };
        for (std::size_t k = 0; k < n; ++k)
          {
            const dem::Vector<2> x     = at(k);
            const dem::Vector<2> below = k > 0 ? at(k - 1) : dem::Vector<2>(x[0], 2 * y_bottom - x[1]);
            const dem::Vector<2> above = k + 1 < n ? at(k + 1) : dem::Vector<2>(x[0], 2 * y_top - x[1]);
            const dem::Vector<2> t     = 0.5 * (above - below);
            sim.particles.force[index[chain[k]]] += pressure * turn * dem::Vector<2>(t[1], -t[0]);
          }
      }
  }

  void Membrane::follow_platens(dem::Simulation<2> &sim) const
  {
    const double middle = 0.5 * (platen_level(sim, bottom) + platen_level(sim, top));
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      if (sim.particles.material[i] == material && (sim.particles.fixity[i] & dem::fixity::translation(1)))
        sim.particles.velocity[i][1] =
            sim.walls[sim.particles.position[i][1] > middle ? top : bottom].velocity[1];
  }

  double Membrane::inner_edge(const dem::Simulation<2> &sim, const bool right_side) const
  {
    const auto  x     = positions_by_id(sim);
    const auto &chain = right_side ? right : left;
    double      sum   = 0;
    for (const auto id : chain)
      sum += x[id][0];
    return sum / static_cast<double>(chain.size()) + (right_side ? -radius : radius);
  }

  namespace
  {
    /// The left chain bottom to top, the right chain top to bottom, closed
    /// along the platens; each point moved `inset` towards the specimen.
    std::vector<dem::Vector<2>> outline(const Membrane &m, const std::vector<dem::Vector<2>> &x,
                                        const double y_bottom, const double y_top, const double inset)
    {
      std::vector<dem::Vector<2>> polygon;
      polygon.emplace_back(x[m.left.front()][0] + inset, y_bottom);
      for (const auto id : m.left)
        polygon.emplace_back(x[id][0] + inset, x[id][1]);
      polygon.emplace_back(x[m.left.back()][0] + inset, y_top);
      polygon.emplace_back(x[m.right.back()][0] - inset, y_top);
      for (auto it = m.right.rbegin(); it != m.right.rend(); ++it)
        polygon.emplace_back(x[*it][0] - inset, x[*it][1]);
      polygon.emplace_back(x[m.right.front()][0] - inset, y_bottom);
      return polygon;
    }
  } // namespace

  std::size_t Membrane::escaped(const dem::Simulation<2> &sim) const
  {
    const auto  x       = positions_by_id(sim);
    const auto  polygon = outline(*this, x, platen_level(sim, bottom), platen_level(sim, top), 0.0);
    std::size_t out     = 0;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      {
        if (contains(sim, i))
          continue;
        out += !dem::inside_polygon(polygon, sim.particles.position[i]);
      }
    return out;
  }

  double Membrane::area(const dem::Simulation<2> &sim) const
  {
    // The polygon of the chains' inner edges and the platens.
    const auto polygon = outline(*this, positions_by_id(sim), platen_level(sim, bottom),
                                 platen_level(sim, top), radius);
    double     twice   = 0;
    for (std::size_t k = 0; k < polygon.size(); ++k)
      {
        const auto &a = polygon[k], &b = polygon[(k + 1) % polygon.size()];
        twice += a[0] * b[1] - b[0] * a[1];
      }
    return 0.5 * std::abs(twice);
  }

  double Membrane::axial_load(const dem::Simulation<2> &sim) const
  {
    // The end discs move with the platens (their axial force is not applied
    // to them): the force of the chain on them is what it passes to the platens.
    const double middle = 0.5 * (platen_level(sim, bottom) + platen_level(sim, top));
    double       load   = 0;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      if (contains(sim, i) && (sim.particles.fixity[i] & dem::fixity::translation(1)))
        load += sim.particles.position[i][1] > middle ? sim.particles.force[i][1]
                                                      : -sim.particles.force[i][1];
    return 0.5 * load;
  }

  double Membrane::lateral_load(const dem::Simulation<2> &sim) const
  {
    const auto  &c      = sim.contacts();
    const auto  &force  = c.pair_forces();
    double       load   = 0;
    const double middle = 0.5 * (inner_edge(sim, false) + inner_edge(sim, true));
    for (std::size_t k = 0; k < c.touching.size(); ++k)
      if (c.touching[k])
        {
          const auto i = c.pairs.row_of[k], j = c.pairs.column[k];
          const bool mi = contains(sim, i), mj = contains(sim, j);
          if (mi == mj)
            continue;
          // The force on the membrane disc, and which side it is on.
          const dem::Vector<2> f    = mi ? force[k] : dem::Vector<2>(-force[k]);
          const auto           disc = mi ? i : j;
          load += sim.particles.position[disc][0] < middle ? -f[0] : f[0];
        }
    return 0.5 * load;
  }
} // namespace studies::compression
