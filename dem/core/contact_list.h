// Contacts between particles and between particles and walls: arrays aligned
// with the neighbour list, with the shear history carried across rebuilds.
#pragma once

#include <dem/core/dimension.h>
#include <dem/search/neighbour_search.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace dem
{
  /// History of one touching contact, keyed by its two ends, used while the
  /// neighbour list is rebuilt.
  template <int dim>
  struct CarriedHistory
  {
    std::uint64_t key;
    Vector<dim>   shear_force;
    Rotation<dim> rolling_moment;
  };

  /// Key of a contact: (first << 32) | second.
  inline std::uint64_t contact_key(const std::uint32_t first, const std::uint32_t second)
  {
    return (std::uint64_t(first) << 32) | second;
  }

  /**
   * Give each new contact (keys sorted ascending) the history of the old contact
   * with the same key, by a merge of two sorted lists; new contacts without one
   * start from zero. `old` must be sorted by key. `rolling_moment` is filled
   * too unless it is null (laws without rolling resistance keep none).
   */
  template <int dim>
  void merge_history(const std::vector<CarriedHistory<dim>> &old,
                     const std::vector<std::uint64_t> &new_keys,
                     std::vector<Vector<dim>> &shear_force, std::vector<std::uint8_t> &touching,
                     std::vector<Rotation<dim>> *rolling_moment = nullptr)
  {
    shear_force.assign(new_keys.size(), Vector<dim>::Zero());
    touching.assign(new_keys.size(), 0);
    if (rolling_moment)
      rolling_moment->assign(new_keys.size(), Rotation<dim>::Zero());
    std::size_t o = 0;
    for (std::size_t k = 0; k < new_keys.size() && o < old.size(); ++k)
      {
        while (o < old.size() && old[o].key < new_keys[k])
          ++o;
        if (o < old.size() && old[o].key == new_keys[k])
          {
            shear_force[k] = old[o].shear_force;
            touching[k]    = 1;
            if (rolling_moment)
              (*rolling_moment)[k] = old[o].rolling_moment;
            ++o;
          }
      }
  }

  /**
   * Particle-particle contacts, one per pair of the half neighbour list. The
   * force of each contact is stored per pair and gathered per particle in a
   * fixed order, so results do not depend on the number of threads.
   */
  template <int dim>
  struct ContactList
  {
    PairIndex pairs;
    /// History: shear spring force on the first particle [N].
    std::vector<Vector<dim>> shear_force;
    /// History: 1 if the pair touched at the last force evaluation.
    std::vector<std::uint8_t> touching;
    /// History of rolling laws (empty otherwise): rolling moment on the first
    /// particle [N m].
    std::vector<Rotation<dim>> rolling_moment;
    bool                       with_rolling = false;
    /// 1 if an intact contact bond joins the pair: the bond kernel then gives
    /// the pair's force and the contact law skips it (dem/bonds/). Cleared by
    /// adopt(); the Simulation marks the bonded pairs again after each rebuild.
    std::vector<std::uint8_t> bonded;
    /// This step: force on i, moment on i and on j.
    std::vector<Vector<dim>>   force;
    std::vector<Rotation<dim>> moment_i, moment_j;
    /// Transpose: the pairs in which particle p is the second particle are
    /// column_pairs[column_start[p]..column_start[p+1]).
    std::vector<std::uint32_t> column_start, column_pairs;

    std::size_t size() const { return pairs.n_pairs(); }

    /// The index of the contact of particles a and b (either order), or size()
    /// if the pair is not in the list.
    std::size_t find(std::uint32_t a, std::uint32_t b) const
    {
      if (a > b)
        std::swap(a, b);
      if (a + 1 >= pairs.row_start.size())
        return size();
      const auto first = pairs.column.begin() + pairs.row_start[a];
      const auto last  = pairs.column.begin() + pairs.row_start[a + 1];
      const auto it    = std::lower_bound(first, last, b);
      return it != last && *it == b ? static_cast<std::size_t>(it - pairs.column.begin()) : size();
    }

    /// The touching contacts' history, with indices mapped by `old_to_new`
    /// (empty: unchanged), sorted by key.
    std::vector<CarriedHistory<dim>>
    touching_history(const std::vector<std::uint32_t> &old_to_new) const
    {
      std::vector<CarriedHistory<dim>> out;
      for (std::size_t k = 0; k < size(); ++k)
        if (touching[k])
          {
            std::uint32_t i = pairs.row_of[k], j = pairs.column[k];
            Vector<dim>   f = shear_force[k];
            Rotation<dim> m = with_rolling ? rolling_moment[k] : Rotation<dim>::Zero();
            if (!old_to_new.empty())
              {
                i = old_to_new[i];
                j = old_to_new[j];
                if (i > j)
                  {
                    // The history is the force (and moment) on the first
                    // particle: it changes sign when the two swap places.
                    std::swap(i, j);
                    f = -f;
                    m = -m;
                  }
              }
            out.push_back({contact_key(i, j), f, m});
          }
      if (!old_to_new.empty())
        std::sort(out.begin(), out.end(),
                  [](const auto &a, const auto &b) { return a.key < b.key; });
      return out;
    }

    /// Adopt a new pair index (for `n_particles` particles), carrying `history`.
    void adopt(PairIndex &&new_pairs, const std::vector<CarriedHistory<dim>> &history,
               const std::size_t n_particles)
    {
      pairs = std::move(new_pairs);
      std::vector<std::uint64_t> keys(size());
      for (std::size_t k = 0; k < size(); ++k)
        keys[k] = contact_key(pairs.row_of[k], pairs.column[k]);
      merge_history(history, keys, shear_force, touching, with_rolling ? &rolling_moment : nullptr);
      bonded.assign(size(), 0);
      force.assign(size(), Vector<dim>::Zero());
      moment_i.assign(size(), Rotation<dim>::Zero());
      moment_j.assign(size(), Rotation<dim>::Zero());
      column_start.assign(n_particles + 1, 0);
      for (std::size_t k = 0; k < size(); ++k)
        ++column_start[pairs.column[k] + 1];
      for (std::size_t p = 1; p <= n_particles; ++p)
        column_start[p] += column_start[p - 1];
      column_pairs.resize(size());
      std::vector<std::uint32_t> fill(column_start.begin(), column_start.end() - 1);
      for (std::size_t k = 0; k < size(); ++k)
        column_pairs[fill[pairs.column[k]]++] = static_cast<std::uint32_t>(k);
    }

    std::size_t memory_bytes() const
    {
      return pairs.row_start.capacity() * 4 + pairs.row_of.capacity() * 4 +
             pairs.column.capacity() * 4 + shear_force.capacity() * sizeof(Vector<dim>) +
             rolling_moment.capacity() * sizeof(Rotation<dim>) +
             touching.capacity() + bonded.capacity() + force.capacity() * sizeof(Vector<dim>) +
             (moment_i.capacity() + moment_j.capacity()) * sizeof(Rotation<dim>) +
             (column_start.capacity() + column_pairs.capacity()) * 4;
    }
  };

  /// Particle-wall contacts: candidates within the skin, sorted by (particle, wall).
  template <int dim>
  struct WallContactList
  {
    std::vector<std::uint32_t> particle;
    std::vector<std::uint32_t> wall;
    std::vector<Vector<dim>>   shear_force;
    std::vector<std::uint8_t>  touching;
    /// History of rolling laws (empty otherwise): rolling moment on the particle [N m].
    std::vector<Rotation<dim>> rolling_moment;
    bool                       with_rolling = false;
    /// This step: force on the particle [N], the contact point [m] and the
    /// normal (tangent) stiffness [N/m], 0 when not touching.
    std::vector<Vector<dim>> force;
    std::vector<Vector<dim>> contact_point;
    std::vector<double>      normal_stiffness;

    std::size_t size() const { return particle.size(); }

    std::vector<CarriedHistory<dim>>
    touching_history(const std::vector<std::uint32_t> &old_to_new) const
    {
      std::vector<CarriedHistory<dim>> out;
      for (std::size_t k = 0; k < size(); ++k)
        if (touching[k])
          out.push_back({contact_key(old_to_new.empty() ? particle[k] : old_to_new[particle[k]],
                                     wall[k]),
                         shear_force[k],
                         with_rolling ? rolling_moment[k] : Rotation<dim>::Zero()});
      if (!old_to_new.empty())
        std::sort(out.begin(), out.end(),
                  [](const auto &a, const auto &b) { return a.key < b.key; });
      return out;
    }

    /// After `particle` and `wall` were refilled (sorted), carry `history`.
    void carry(const std::vector<CarriedHistory<dim>> &history)
    {
      std::vector<std::uint64_t> keys(size());
      for (std::size_t k = 0; k < size(); ++k)
        keys[k] = contact_key(particle[k], wall[k]);
      merge_history(history, keys, shear_force, touching, with_rolling ? &rolling_moment : nullptr);
      force.assign(size(), Vector<dim>::Zero());
      contact_point.assign(size(), Vector<dim>::Zero());
      normal_stiffness.assign(size(), 0.0);
    }
  };
} // namespace dem
