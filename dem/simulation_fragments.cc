// Crushed grains of a Simulation replaced by fragments (docs/breakage.md).
#include <dem/crushing/fragment_pattern.h>
#include <dem/simulation.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace dem
{
  template <int dim>
  std::vector<std::uint32_t> Simulation<dim>::kept_particles(const std::vector<std::size_t> &removed_indices,
                                                             const std::string              &caller,
                                                             std::vector<std::uint32_t>     &old_to_new,
                                                             const std::vector<char> &gone_clumps) const
  {
    const std::size_t n = particles.size();
    old_to_new.assign(n, 0);
    for (const auto p : removed_indices)
      {
        if (p >= n || old_to_new[p] == removed_particle)
          throw std::invalid_argument(caller + ": an index is out of range or given twice");
        if (particles.in_clump(p) &&
            !(particles.clump[p] < gone_clumps.size() && gone_clumps[particles.clump[p]]))
          throw std::invalid_argument(caller + ": particle id " + std::to_string(particles.id[p]) +
                                      " is a pebble of a clump");
        old_to_new[p] = removed_particle;
      }
    std::vector<std::uint32_t> kept;
    kept.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      if (old_to_new[i] != removed_particle)
        {
          old_to_new[i] = static_cast<std::uint32_t>(kept.size());
          kept.push_back(static_cast<std::uint32_t>(i));
        }
    return kept;
  }

  template <int dim>
  void Simulation<dim>::carry_kept_history(const std::vector<std::uint32_t> &old_to_new)
  {
    // The shear history of the contacts between kept particles and of their
    // wall contacts, in the new indices (kept particles keep their order).
    if (!initialized_)
      return;
    carried_pair_history_.clear();
    for (std::size_t k = 0; k < contacts_.size(); ++k)
      {
        const std::uint32_t i = old_to_new[contacts_.pairs.row_of[k]];
        const std::uint32_t j = old_to_new[contacts_.pairs.column[k]];
        if (!contacts_.touching[k] || i == removed_particle || j == removed_particle)
          continue;
        carried_pair_history_.push_back(
            {contact_key(std::min(i, j), std::max(i, j)), contacts_.shear_force[k],
             contacts_.with_rolling ? contacts_.rolling_moment[k] : Rotation<dim>::Zero()});
      }
    carried_wall_history_.clear();
    for (std::size_t k = 0; k < wall_contacts_.size(); ++k)
      {
        const std::uint32_t i = old_to_new[wall_contacts_.particle[k]];
        if (!wall_contacts_.touching[k] || i == removed_particle)
          continue;
        carried_wall_history_.push_back(
            {contact_key(i, wall_contacts_.wall[k]), wall_contacts_.shear_force[k],
             wall_contacts_.with_rolling ? wall_contacts_.rolling_moment[k] : Rotation<dim>::Zero()});
      }
    const auto by_key = [](const auto &a, const auto &b) { return a.key < b.key; };
    std::sort(carried_pair_history_.begin(), carried_pair_history_.end(), by_key);
    std::sort(carried_wall_history_.begin(), carried_wall_history_.end(), by_key);
  }

  template <int dim>
  void Simulation<dim>::particle_set_changed()
  {
    if (initialized_)
      {
        // The set of particles changed: find bonds and pebbles by id, carry
        // the kept contacts' history, and choose the time step again.
        contacts_.invalidate();
        rebuild();
        // rebuild() chooses the step again only once the run has started.
        if (settings_.time_step <= 0)
          choose_time_step();
      }
    else
      {
        carried_pair_history_.clear();
        carried_wall_history_.clear();
      }
  }

  template <int dim>
  double Simulation<dim>::remove_particles(const std::vector<std::size_t> &indices)
  {
    return take_out(indices, {}, "remove_particles");
  }

  template <int dim>
  double Simulation<dim>::remove_bodies(const std::vector<std::size_t> &clump_indices,
                                        const std::vector<std::size_t> &free_indices)
  {
    return take_out(free_indices, clump_indices, "remove_bodies");
  }

  template <int dim>
  double Simulation<dim>::take_out(const std::vector<std::size_t> &free_indices,
                                   const std::vector<std::size_t> &clump_indices, const std::string &caller)
  {
    std::vector<char> gone(clumps.size(), 0);
    for (const auto c : clump_indices)
      {
        if (c >= clumps.size() || gone[c])
          throw std::invalid_argument(caller + ": a clump index is out of range or given twice");
        gone[c] = 1;
      }
    // The free particles, then the gone clumps' pebbles (their masses in that order).
    std::vector<std::size_t> removed = free_indices;
    double                   mass    = 0;
    for (const auto i : free_indices)
      if (i < particles.size())
        mass += particles.mass[i];
    for (const auto c : clump_indices)
      {
        mass += clumps.mass[c];
        for (std::uint32_t k = clumps.pebble_start[c]; k < clumps.pebble_start[c + 1]; ++k)
          removed.push_back(clumps.pebble_index[k]);
      }
    std::vector<std::uint32_t> old_to_new;
    const auto                 kept = kept_particles(removed, caller, old_to_new, gone);
    if (removed.empty())
      return 0;
    if (kept.empty() && initialized_)
      throw std::invalid_argument(caller + ": every particle would go (a model needs one)");
    carry_kept_history(old_to_new);
    particles.permute(kept);
    if (!clump_indices.empty())
      {
        std::vector<char> keep(gone.size());
        for (std::size_t c = 0; c < gone.size(); ++c)
          keep[c] = !gone[c];
        const auto clump_old_to_new = clumps.keep_only(keep);
        for (auto &c : particles.clump)
          if (c != no_clump)
            c = clump_old_to_new[c];
      }
    if (!clumps.empty())
      link_pebbles(); // pebbles moved in the arrays
    particle_set_changed();
    return mass;
  }

  template <int dim>
  std::size_t Simulation<dim>::replace_by_fragments(const std::vector<std::size_t> &parents,
                                                    const unsigned int              n_fragments,
                                                    const std::vector<Vector<dim>> &axes)
  {
    if (!axes.empty() && axes.size() != parents.size())
      throw std::invalid_argument("replace_by_fragments: one axis per parent, or none");
    if (particles.shared && !parents.empty())
      throw std::invalid_argument(
          "replace_by_fragments: grains of a coupled model (with shares) cannot be crushed");
    fragment_pattern<dim>(n_fragments, Vector<dim>::UnitX()); // checks the count
    std::vector<std::uint32_t> old_to_new;
    const auto                 kept = kept_particles(parents, "replace_by_fragments", old_to_new);
    if (parents.empty())
      return 0;

    // Parents in order of their ids, each with its axis.
    std::vector<std::size_t> order(parents.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      order[k] = k;
    std::sort(order.begin(), order.end(), [&](const std::size_t a, const std::size_t b) {
      return particles.id[parents[a]] < particles.id[parents[b]];
    });
    carry_kept_history(old_to_new);

    std::uint64_t next_id = 0;
    for (const auto id : particles.id)
      next_id = std::max(next_id, id);
    ++next_id;
    ParticleStore<dim> parent_store = particles;
    particles.permute(kept);
    if (!clumps.empty())
      link_pebbles(); // pebbles moved in the arrays

    std::size_t made = 0;
    for (const auto k : order)
      {
        const std::size_t p       = parents[k];
        const auto        pattern = fragment_pattern<dim>(n_fragments,
                                                   axes.empty() ? Vector<dim>::UnitX() : axes[k]);
        const double      R = parent_store.radius[p], m = parent_store.mass[p];
        const double      r        = pattern.radius * R;
        double            assigned = 0;
        for (unsigned int f = 0; f < n_fragments; ++f)
          {
            // The last fragment takes what is left, so that the masses sum to
            // the parent's mass in this order exactly (Sterbenz: m - assigned
            // is exact for assigned in [m/2, m]).
            const double mf = f + 1 < n_fragments ? m / n_fragments : m - assigned;
            assigned += mf;
            const Vector<dim> d          = R * pattern.offsets[f];
            const std::size_t q          = particles.add(Vector<dim>(parent_store.position[p] + d), r, 1.0,
                                                         parent_store.material[p], next_id++);
            particles.mass[q]            = mf;
            particles.inverse_mass[q]    = 1.0 / mf;
            particles.inertia[q]         = Dimension<dim>::inertia(mf, r);
            particles.inverse_inertia[q] = 1.0 / particles.inertia[q];
            // Rigid-body velocity of the parent at the fragment's centre.
            particles.velocity[q] = parent_store.velocity[p] + Dimension<dim>::cross(parent_store.spin[p], d);
            particles.spin[q]     = parent_store.spin[p];
            particles.groups[q]   = parent_store.groups[p];
            particles.fixity[q]   = parent_store.fixity[p];
            ++made;
          }
      }

    particle_set_changed();
    return made;
  }

  template double      Simulation<2>::remove_particles(const std::vector<std::size_t> &);
  template double      Simulation<3>::remove_particles(const std::vector<std::size_t> &);
  template double      Simulation<2>::remove_bodies(const std::vector<std::size_t> &,
                                                    const std::vector<std::size_t> &);
  template double      Simulation<3>::remove_bodies(const std::vector<std::size_t> &,
                                                    const std::vector<std::size_t> &);
  template std::size_t Simulation<2>::replace_by_fragments(const std::vector<std::size_t> &, unsigned int,
                                                           const std::vector<Vector<2>> &);
  template std::size_t Simulation<3>::replace_by_fragments(const std::vector<std::size_t> &, unsigned int,
                                                           const std::vector<Vector<3>> &);
} // namespace dem
