// Rigid clumps as a structure of arrays.
#pragma once

#include <dem/clumps/rigid_rotation.h>
#include <dem/core/dimension.h>

#include <cstdint>
#include <limits>
#include <vector>

namespace dem
{
  /// ParticleStore::clump of a particle that belongs to no clump.
  constexpr std::uint32_t no_clump = std::numeric_limits<std::uint32_t>::max();

  /**
   * Rigid clumps: each is one rigid body whose surface is a set of pebbles,
   * particles of the ParticleStore (the contact search, the contact laws and
   * the walls see them as ordinary discs or spheres). A clump's state lives
   * here; the pebbles' positions, velocities and spins follow from it
   * (Simulation places them each step). Clumps keep their index for the life
   * of the simulation (they are neither reordered nor removed).
   *
   * Time levels as for particles (central difference): position and
   * orientation at the step, velocity, spin, angular momentum and
   * half_orientation at the mid-step after it.
   */
  template <int dim>
  class ClumpStore
  {
  public:
    using Rotations   = RigidRotation<dim>;
    using Orientation = typename Rotations::Orientation;

    /// Centroid [m] and its velocity [m/s].
    std::vector<Vector<dim>> position, velocity;
    /// Body-to-world orientation at the step, and at the next mid-step.
    std::vector<Orientation> orientation, half_orientation;
    /// World angular velocity [rad/s] and angular momentum [kg m^2/s] at the
    /// mid-step (the momentum is what the rotation update carries).
    std::vector<Rotation<dim>> spin, angular_momentum;
    /// Force [N] and moment about the centroid [N m] of the step: the pebbles'
    /// contact forces and the body forces (gravity on the clump's mass).
    std::vector<Vector<dim>>   force;
    std::vector<Rotation<dim>> moment;
    std::vector<double>        mass, inverse_mass;
    /// Principal moments of inertia in the body frame [kg m^2].
    std::vector<Rotation<dim>> principal_inertia;
    /// Fixity bits as ParticleStore::fixity; in 3D the rotations are held all
    /// together or not at all (a held rotation keeps its world spin).
    std::vector<std::uint8_t> fixity;
    /// Stable identifier.
    std::vector<std::uint64_t> id;

    /// The pebbles of clump c are pebble_*[pebble_start[c] .. pebble_start[c+1]):
    /// the pebble centre in the body frame [m], the particle's id, and its
    /// local index in the ParticleStore (kept up to date by the Simulation
    /// across reordering). Sums over a clump's pebbles run in this order.
    std::vector<std::uint32_t> pebble_start = {0};
    std::vector<Vector<dim>>   pebble_offset;
    std::vector<std::uint64_t> pebble_id;
    std::vector<std::uint32_t> pebble_index;

    std::size_t size() const { return mass.size(); }
    bool        empty() const { return mass.empty(); }
    std::size_t n_pebbles() const { return pebble_id.size(); }

    /// Append a clump at rest with the given mass, principal inertia and
    /// pebbles (body-frame centres, particle ids and local indices).
    std::size_t add(const Vector<dim> &x, const Orientation &q, const double m, const Rotation<dim> &inertia,
                    const std::uint64_t clump_id, const std::vector<Vector<dim>> &offsets,
                    const std::vector<std::uint64_t> &ids, const std::vector<std::uint32_t> &indices)
    {
      position.push_back(x);
      velocity.push_back(Vector<dim>::Zero());
      orientation.push_back(q);
      half_orientation.push_back(q);
      spin.push_back(Rotation<dim>::Zero());
      angular_momentum.push_back(Rotation<dim>::Zero());
      force.push_back(Vector<dim>::Zero());
      moment.push_back(Rotation<dim>::Zero());
      mass.push_back(m);
      inverse_mass.push_back(1.0 / m);
      principal_inertia.push_back(inertia);
      fixity.push_back(0);
      id.push_back(clump_id);
      pebble_offset.insert(pebble_offset.end(), offsets.begin(), offsets.end());
      pebble_id.insert(pebble_id.end(), ids.begin(), ids.end());
      pebble_index.insert(pebble_index.end(), indices.begin(), indices.end());
      pebble_start.push_back(static_cast<std::uint32_t>(pebble_id.size()));
      return size() - 1;
    }

    /// Set the world angular velocity of clump c (and the momentum with it).
    void set_spin(const std::size_t c, const Rotation<dim> &w)
    {
      spin[c]             = w;
      angular_momentum[c] = Rotations::momentum(principal_inertia[c], half_orientation[c], w);
    }

    /// The body-to-world matrix of clump c at the step.
    typename Rotations::Matrix rotation_matrix(const std::size_t c) const
    {
      return Rotations::matrix(orientation[c]);
    }

    /// Kinetic energy of clump c at the mid-step [J]: (m v.v + w.L) / 2.
    double kinetic_energy(const std::size_t c) const
    {
      return 0.5 * (mass[c] * velocity[c].squaredNorm() + spin[c].dot(angular_momentum[c]));
    }

    /// Keep the clumps c with keep[c] (in their order), their state and
    /// pebble lists; the others go. Returns each clump's new index (no_clump
    /// for those that went). The pebble indices are left for the caller to
    /// set again (the pebbles' particles move too).
    std::vector<std::uint32_t> keep_only(const std::vector<char> &keep)
    {
      std::vector<std::uint32_t> old_to_new(size(), no_clump);
      std::uint32_t              n = 0, pebbles = 0;
      for (std::size_t c = 0; c < size(); ++c)
        if (keep[c])
          {
            old_to_new[c] = n;
            auto move     = [&](auto &v) { v[n] = v[c]; };
            move(position);
            move(velocity);
            move(orientation);
            move(half_orientation);
            move(spin);
            move(angular_momentum);
            move(force);
            move(moment);
            move(mass);
            move(inverse_mass);
            move(principal_inertia);
            move(fixity);
            move(id);
            const std::uint32_t first = pebble_start[c], last = pebble_start[c + 1];
            for (std::uint32_t k = first; k < last; ++k, ++pebbles)
              {
                pebble_offset[pebbles] = pebble_offset[k];
                pebble_id[pebbles]     = pebble_id[k];
                pebble_index[pebbles]  = pebble_index[k];
              }
            pebble_start[n + 1] = pebbles;
            ++n;
          }
      auto cut = [&](auto &v, const std::size_t size) { v.resize(size); };
      cut(position, n);
      cut(velocity, n);
      cut(orientation, n);
      cut(half_orientation, n);
      cut(spin, n);
      cut(angular_momentum, n);
      cut(force, n);
      cut(moment, n);
      cut(mass, n);
      cut(inverse_mass, n);
      cut(principal_inertia, n);
      cut(fixity, n);
      cut(id, n);
      cut(pebble_start, n + 1);
      cut(pebble_offset, pebbles);
      cut(pebble_id, pebbles);
      cut(pebble_index, pebbles);
      return old_to_new;
    }

    std::size_t memory_bytes() const
    {
      return position.capacity() * sizeof(Vector<dim>) * 3 +
             orientation.capacity() * sizeof(Orientation) * 2 + spin.capacity() * sizeof(Rotation<dim>) * 4 +
             mass.capacity() * 16 + fixity.capacity() + id.capacity() * 8 + pebble_start.capacity() * 4 +
             pebble_offset.capacity() * sizeof(Vector<dim>) + pebble_id.capacity() * 8 +
             pebble_index.capacity() * 4;
    }
  };
} // namespace dem
