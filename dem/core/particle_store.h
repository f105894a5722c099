// Particles as a structure of arrays.
#pragma once

#include <dem/core/dimension.h>

#include <cstdint>
#include <vector>

namespace dem
{
  /// Bits of ParticleStore::fixity: a set bit holds that degree of freedom at its
  /// current velocity (the force on it is ignored).
  namespace fixity
  {
    constexpr std::uint8_t none = 0;
    /// Translation along axis d: bit d (d < dim).
    constexpr std::uint8_t translation(const int d) { return std::uint8_t(1u << d); }
    /// Rotation component r: bit 3 + r.
    constexpr std::uint8_t rotation(const int r) { return std::uint8_t(1u << (3 + r)); }
    constexpr std::uint8_t all = 0x3f;
  } // namespace fixity

  /**
   * Particles (discs of unit thickness in 2D, spheres in 3D) as a structure of
   * arrays indexed by a dense local index 0..size()-1.
   *
   * Code never keeps a pointer or a local index across a neighbour rebuild: the
   * arrays are permuted into cell order there. The stable name of a particle is
   * its `id`.
   */
  template <int dim>
  class ParticleStore
  {
  public:
    using VectorType   = Vector<dim>;
    using RotationType = Rotation<dim>;

    std::vector<VectorType>   position;
    std::vector<VectorType>   velocity;
    std::vector<RotationType> spin;
    /// Force and moment of the current step (contacts, walls, body forces).
    std::vector<VectorType>   force;
    std::vector<RotationType> moment;
    std::vector<double>       radius;
    std::vector<double>       mass;
    std::vector<double>       inverse_mass;
    std::vector<double>       inertia;
    std::vector<double>       inverse_inertia;
    /// Index into the simulation's material table.
    std::vector<std::uint16_t> material;
    /// Fixity bits (see namespace fixity).
    std::vector<std::uint8_t> fixity;
    /// Group membership as a bit mask: bit g set means the particle is in group g.
    std::vector<std::uint32_t> groups;
    /// Stable identifier, unique in a simulation, kept through reordering.
    std::vector<std::uint64_t> id;
    /// The index of the clump this particle is a pebble of (ClumpStore), or
    /// no_clump (0xffffffff) for a free particle.
    std::vector<std::uint32_t> clump;
    /// The particle's share of mass and contact stiffness in a coupled model:
    /// alpha of an overlap band (COUPLING.md, section 2), 1 elsewhere. Set
    /// through Simulation::set_shares(), which scales mass and inertia.
    std::vector<double> share;
    /// True when some share is not 1: the contact kernels then weight each
    /// contact by the mean share of its particles (a wall contact by the
    /// particle's).
    bool shared = false;

    /// Number of particles.
    std::size_t size() const { return radius.size(); }

    /// True if particle i is a pebble of a clump (it moves with the clump).
    bool in_clump(const std::size_t i) const { return clump[i] != 0xffffffffu; }

    /// Append one particle at rest; mass and inertia from density and radius.
    /// Returns its local index.
    std::size_t add(const VectorType &x, const double r, const double density,
                    const std::uint16_t material_index, const std::uint64_t particle_id)
    {
      const double m = density * Dimension<dim>::volume(r);
      const double i = Dimension<dim>::inertia(m, r);
      position.push_back(x);
      velocity.push_back(VectorType::Zero());
      spin.push_back(RotationType::Zero());
      force.push_back(VectorType::Zero());
      moment.push_back(RotationType::Zero());
      radius.push_back(r);
      mass.push_back(m);
      inverse_mass.push_back(1.0 / m);
      inertia.push_back(i);
      inverse_inertia.push_back(1.0 / i);
      material.push_back(material_index);
      fixity.push_back(fixity::none);
      groups.push_back(0u);
      id.push_back(particle_id);
      clump.push_back(0xffffffffu);
      share.push_back(1.0);
      return radius.size() - 1;
    }

    /// Change the radius of particle i; mass and inertia follow with `density`.
    void set_radius(const std::size_t i, const double r, const double density)
    {
      radius[i]          = r;
      mass[i]            = density * Dimension<dim>::volume(r);
      inverse_mass[i]    = 1.0 / mass[i];
      inertia[i]         = Dimension<dim>::inertia(mass[i], r);
      inverse_inertia[i] = 1.0 / inertia[i];
    }

    /// Reorder all arrays: new index k holds the particle that was at order[k].
    void permute(const std::vector<std::uint32_t> &order)
    {
      for_each_array([&](auto &v) { apply(v, order); });
    }

    /// Call f(v) for every per-particle array v.
    template <typename F>
    void for_each_array(F &&f)
    {
      f(position);
      f(velocity);
      f(spin);
      f(force);
      f(moment);
      f(radius);
      f(mass);
      f(inverse_mass);
      f(inertia);
      f(inverse_inertia);
      f(material);
      f(fixity);
      f(groups);
      f(id);
      f(clump);
      f(share);
    }

    /// Remove all particles.
    void clear()
    {
      permute({});
      shared = false;
    }

    /// Give back the arrays' spare capacity (adding particles one by one
    /// leaves up to as much again).
    void shrink_to_fit()
    {
      for_each_array([](auto &v) { v.shrink_to_fit(); });
    }

    /// Memory held by the arrays, in bytes.
    std::size_t memory_bytes() const
    {
      return position.capacity() * sizeof(VectorType) * 3 + spin.capacity() * sizeof(RotationType) * 2 +
             radius.capacity() * sizeof(double) * 5 + share.capacity() * sizeof(double) +
             material.capacity() * sizeof(std::uint16_t) + fixity.capacity() * sizeof(std::uint8_t) +
             groups.capacity() * sizeof(std::uint32_t) + id.capacity() * sizeof(std::uint64_t) +
             clump.capacity() * sizeof(std::uint32_t);
    }

  private:
    template <typename T>
    static void apply(std::vector<T> &v, const std::vector<std::uint32_t> &order)
    {
      std::vector<T> out;
      out.reserve(order.size());
      for (const auto k : order)
        out.push_back(v[k]);
      v.swap(out);
    }
  };
} // namespace dem
