// Bonds between particles (PFC parallel and contact bonds): one array per
// field, kept apart from the contact list, so that a bond keeps acting when its
// two particles move apart beyond the neighbour list (a bond in tension).
#pragma once

#include <dem/core/dimension.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace dem
{
  /// What a bond is (DESIGN.md section 3).
  enum class BondKind : std::uint8_t
  {
    parallel = 0, ///< PFC `linearpbond`: a finite cement disc beside the linear contact
    contact  = 1  ///< PFC `linearcbond`: a point glue that replaces the linear contact while intact
  };

  /// How a bond broke.
  enum class BreakageMode : std::uint8_t
  {
    none    = 0, ///< intact
    tension = 1,
    shear   = 2
  };

  /// Values of BondList::state.
  namespace bond_state
  {
    constexpr std::uint8_t broken = 0;
    constexpr std::uint8_t intact = 1;
    /// Broke during the last force evaluation; the Simulation records the
    /// event and sets `broken`.
    constexpr std::uint8_t breaking = 2;
  } // namespace bond_state

  /**
   * All bonds of a model, intact and broken, indexed by a bond index that
   * stays the same for the whole run (a broken bond keeps its slot and its
   * state at failure), unless bonds are dropped because one of their
   * particles was removed (relink()).
   *
   * The two ends are kept twice: `particle_i`/`particle_j` are the local
   * particle indices the kernels use, and `id_i`/`id_j` the particles' stable
   * ids. The local indices are rewritten whenever the particle arrays are
   * permuted (remap()) or their set changes (relink(), by id), so they are
   * valid between two rebuilds like every other local index.
   *
   * Sign conventions: the force and moment state is that on particle i
   * (particle j gets the opposite); the normal n points from i to j; the
   * normal force is positive in tension.
   */
  template <int dim>
  struct BondList
  {
    /// Ends: local indices and stable ids.
    std::vector<std::uint32_t> particle_i, particle_j;
    std::vector<std::uint64_t> id_i, id_j;
    std::vector<BondKind>      kind;
    /// bond_state::intact, broken or breaking.
    std::vector<std::uint8_t> state;
    /// How it broke (none while intact).
    std::vector<BreakageMode> mode;

    /// Constants set at installation.
    /// Parallel bonds: R = pb_rmul min(R_i, R_j) [m]; contact bonds: 0.
    std::vector<double> radius;
    /// Parallel bonds: pb_kn, pb_ks [Pa/m]; contact bonds: k_n, k_s [N/m].
    std::vector<double> normal_stiffness, shear_stiffness;
    /// Contact bonds: the normal spring's stiffness in compression, past the
    /// overlap at installation [N/m] (k_n unless given; 0: a tie that only
    /// resists separation); parallel bonds: unused.
    std::vector<double> compression_stiffness;
    /// Parallel bonds: pb_ten [Pa]; contact bonds: the normal (tensile) strength [N].
    std::vector<double> tensile_strength;
    /// Parallel bonds: pb_coh [Pa]; contact bonds: the shear strength [N].
    std::vector<double> shear_strength;
    /// Parallel bonds: tan(pb_fa) [-]; contact bonds: 0.
    std::vector<double> friction_tangent;
    /// Parallel bonds: pb_mcf [-]; contact bonds: 0.
    std::vector<double> moment_factor;
    /// Contact bonds: min(overlap at installation, 0) [m]: a bond made across
    /// a gap is unloaded at that gap. Parallel bonds: 0.
    std::vector<double> reference_overlap;

    /// State, carried incrementally from step to step.
    /// Normal force, tension positive [N] (contact bonds: k_n (u_ref - u_n)).
    std::vector<double> normal_force;
    /// Shear force on i, in the current tangent plane [N].
    std::vector<Vector<dim>> shear_force;
    /// Parallel bonds: bending moment on i (3D: in the tangent plane) [N m].
    std::vector<Rotation<dim>> bending_moment;
    /// Parallel bonds in 3D: twisting moment on i about n [N m] (0 in 2D).
    std::vector<double> twisting_moment;

    /// This step: force on i, moments on i and j (zero for broken bonds).
    std::vector<Vector<dim>>   force;
    std::vector<Rotation<dim>> moment_i, moment_j;

    /// Per particle gather list: the bonds of particle p are the entries
    /// particle_entries[particle_start[p]..particle_start[p+1]), each 2 b + s
    /// for bond b, s = 0 if p is its particle i, 1 if its particle j, in
    /// increasing bond order. Built by index_particles().
    std::vector<std::uint32_t> particle_start, particle_entries;

    std::size_t size() const { return kind.size(); }
    bool        empty() const { return kind.empty(); }

    /// Number of intact bonds.
    std::size_t n_intact() const
    {
      return static_cast<std::size_t>(std::count(state.begin(), state.end(), bond_state::intact));
    }

    /// Append one intact, unloaded bond; returns its index.
    std::size_t add(const BondKind k, const std::uint32_t i, const std::uint32_t j, const std::uint64_t i_id,
                    const std::uint64_t j_id)
    {
      particle_i.push_back(i);
      particle_j.push_back(j);
      id_i.push_back(i_id);
      id_j.push_back(j_id);
      kind.push_back(k);
      state.push_back(bond_state::intact);
      mode.push_back(BreakageMode::none);
      for (auto *v : {&radius, &normal_stiffness, &shear_stiffness, &compression_stiffness, &tensile_strength,
                      &shear_strength, &friction_tangent, &moment_factor, &reference_overlap, &normal_force,
                      &twisting_moment})
        v->push_back(0.0);
      shear_force.push_back(Vector<dim>::Zero());
      bending_moment.push_back(Rotation<dim>::Zero());
      force.push_back(Vector<dim>::Zero());
      moment_i.push_back(Rotation<dim>::Zero());
      moment_j.push_back(Rotation<dim>::Zero());
      return size() - 1;
    }

    /// The particle arrays were permuted: old local index p is now old_to_new[p].
    void remap(const std::vector<std::uint32_t> &old_to_new)
    {
      for (std::size_t b = 0; b < size(); ++b)
        {
          particle_i[b] = old_to_new[particle_i[b]];
          particle_j[b] = old_to_new[particle_j[b]];
        }
    }

    /**
     * The set of particles changed (particles added or removed by hand): find
     * each bond's ends again by id in `ids` (the particles' id array). Bonds of
     * which a particle is gone are removed. Returns the number removed.
     */
    std::size_t relink(const std::vector<std::uint64_t> &ids)
    {
      std::vector<std::pair<std::uint64_t, std::uint32_t>> by_id(ids.size());
      for (std::size_t p = 0; p < ids.size(); ++p)
        by_id[p] = {ids[p], static_cast<std::uint32_t>(p)};
      std::sort(by_id.begin(), by_id.end());
      auto find = [&](const std::uint64_t id, std::uint32_t &index) {
        const auto it = std::lower_bound(by_id.begin(), by_id.end(), std::make_pair(id, std::uint32_t(0)));
        if (it == by_id.end() || it->first != id)
          return false;
        index = it->second;
        return true;
      };
      std::vector<std::uint8_t> keep(size(), 1);
      std::size_t               removed = 0;
      for (std::size_t b = 0; b < size(); ++b)
        if (!find(id_i[b], particle_i[b]) || !find(id_j[b], particle_j[b]))
          {
            keep[b] = 0;
            ++removed;
          }
      if (removed)
        retain(keep);
      return removed;
    }

    /// Build the per-particle gather list for `n_particles` particles.
    void index_particles(const std::size_t n_particles)
    {
      particle_start.assign(n_particles + 1, 0);
      for (std::size_t b = 0; b < size(); ++b)
        {
          ++particle_start[particle_i[b] + 1];
          ++particle_start[particle_j[b] + 1];
        }
      for (std::size_t p = 1; p <= n_particles; ++p)
        particle_start[p] += particle_start[p - 1];
      particle_entries.resize(2 * size());
      std::vector<std::uint32_t> fill(particle_start.begin(), particle_start.end() - 1);
      for (std::size_t b = 0; b < size(); ++b)
        {
          particle_entries[fill[particle_i[b]]++] = static_cast<std::uint32_t>(2 * b);
          particle_entries[fill[particle_j[b]]++] = static_cast<std::uint32_t>(2 * b + 1);
        }
    }

    std::size_t memory_bytes() const
    {
      return size() * (4 * 2 + 8 * 2 + 3 + 8 * 10 + sizeof(Vector<dim>) * 2 + sizeof(Rotation<dim>) * 3) +
             (particle_start.capacity() + particle_entries.capacity()) * 4;
    }

  private:
    /// Keep the bonds b with keep[b] != 0, in order.
    void retain(const std::vector<std::uint8_t> &keep)
    {
      auto apply = [&](auto &v) {
        std::size_t out = 0;
        for (std::size_t b = 0; b < keep.size(); ++b)
          if (keep[b])
            v[out++] = v[b];
        v.resize(out);
      };
      apply(particle_i);
      apply(particle_j);
      apply(id_i);
      apply(id_j);
      apply(kind);
      apply(state);
      apply(mode);
      apply(radius);
      apply(normal_stiffness);
      apply(shear_stiffness);
      apply(compression_stiffness);
      apply(tensile_strength);
      apply(shear_strength);
      apply(friction_tangent);
      apply(moment_factor);
      apply(reference_overlap);
      apply(normal_force);
      apply(shear_force);
      apply(bending_moment);
      apply(twisting_moment);
      apply(force);
      apply(moment_i);
      apply(moment_j);
    }
  };
} // namespace dem
