// Contacts between particles and between particles and walls: arrays aligned
// with the neighbour list, with the shear history carried across rebuilds.
#pragma once

#include <dem/core/dimension.h>
#include <dem/core/thread_shares.h>
#include <dem/search/neighbour_search.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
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
   * Particle-particle contacts, one per pair of the half neighbour list.
   *
   * The force kernel adds each pair's force and moments straight into the two
   * particles' sums, without storing them per pair, and the sums come out the
   * same to the bit for any number of threads. For that the rows are cut into
   * blocks (block_start) that depend on the pair list only: every partner of a
   * row of block s lies in block s or s + 1, so block s writes to blocks s
   * and s + 1 only. A particle of an even block s gets the terms of block s,
   * then those of block s - 1; one of an odd block those of block s - 1, then
   * those of block s; inside a block the pairs go in list order. Each
   * particle so receives its terms in an order fixed by the list. The kernel
   * keeps that order by running the blocks 0, 2, 1, 4, 3, ... within a
   * thread's share of them, and a block that shares particles with the next
   * or the previous share once that share's block is done (waiting_blocks()).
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
    /// If true, force holds each pair's force on its first particle at the
    /// last step (what measurements of contact forces read); if false it is
    /// empty and the list keeps 24 (3D) bytes less per pair.
    bool                     record_forces = true;
    std::vector<Vector<dim>> force;
    /// Rows of the blocks of the force kernel: block s is rows
    /// block_start[s]..block_start[s+1]-1.
    std::vector<std::uint32_t> block_start;
    /// The threads' shares of the blocks and rows for a team of `threads`
    /// (balance_shares()): thread t runs blocks block[t]..block[t+1]-1 of the
    /// kernel and the particles row[t]..row[t+1]-1 of the loops over
    /// particles. Kept until the blocks change.
    struct Shares
    {
      unsigned int               threads = 0;
      std::vector<std::uint32_t> block;
      std::vector<std::size_t>   row;
    };
    /// Number of particles the pair list was built for; `unindexed` if it must
    /// be built anew (particles added or removed, or none built yet).
    static constexpr std::size_t unindexed = std::size_t(-1);
    std::size_t                  n_indexed = unindexed;

    /// Blocks of at least this many pairs (fewer blocks than max_blocks).
    static constexpr std::size_t min_block_pairs = 1024;
    static constexpr std::size_t max_blocks      = 256;

    /// True if the list was built for n particles and is still theirs.
    bool indexed_for(const std::size_t n) const { return n_indexed == n; }

    /// Forget the pair list's particle indices: the next rebuild starts afresh.
    void invalidate() { n_indexed = unindexed; }

    /// The pair forces of the last step; throws std::logic_error if they are
    /// not recorded.
    const std::vector<Vector<dim>> &pair_forces() const
    {
      if (!record_forces || force.size() != size())
        throw std::logic_error("the model does not record the pairs' contact forces "
                               "(SimulationSettings::record_pair_forces is false)");
      return force;
    }

    /// Cut the rows into the force kernel's blocks (see the class comment):
    /// a block ends once it has at least max(pairs / max_blocks,
    /// min_block_pairs) pairs and holds every partner of the block before it.
    void make_blocks()
    {
      const std::size_t n = pairs.row_start.empty() ? 0 : pairs.row_start.size() - 1;
      const std::size_t target = std::max(size() / max_blocks, min_block_pairs);
      block_start.assign(1, 0);
      std::size_t begin = 0, reach = 0;
      while (begin < n)
        {
          std::size_t end = begin, next_reach = 0;
          while (end < n && (end < reach || pairs.row_start[end] - pairs.row_start[begin] < target))
            {
              if (pairs.row_start[end + 1] > pairs.row_start[end])
                next_reach = std::max<std::size_t>(next_reach, pairs.column[pairs.row_start[end + 1] - 1] + 1);
              ++end;
            }
          block_start.push_back(static_cast<std::uint32_t>(end));
          reach = next_reach;
          begin = end;
        }
      shares_ = Shares{};
    }

    /// The shares of a team of `threads` (computed on the first call after
    /// the blocks changed; not to be called inside a parallel region).
    const Shares &thread_shares(const unsigned int threads) const
    {
      if (shares_.threads != threads || shares_.block.empty())
        {
          const std::size_t        n_b = n_blocks();
          std::vector<std::size_t> block_pairs(n_b), block_rows(n_b);
          for (std::size_t s = 0; s < n_b; ++s)
            {
              block_pairs[s] = pairs.row_start[block_start[s + 1]] - pairs.row_start[block_start[s]];
              block_rows[s]  = block_start[s + 1] - block_start[s];
            }
          shares_.threads = threads;
          shares_.block   = balance_shares(block_pairs, block_rows, threads);
          shares_.row.resize(shares_.block.size());
          for (std::size_t t = 0; t < shares_.block.size(); ++t)
            shares_.row[t] = n_b > 0 ? block_start[shares_.block[t]] : 0;
        }
      return shares_;
    }

    /// Record the pairs' forces (force sized to the list) or not (empty).
    void set_record_forces(const bool on)
    {
      record_forces = on;
      force.assign(on ? size() : 0, Vector<dim>::Zero());
    }

    /// Number of blocks of the force kernel.
    std::size_t n_blocks() const { return block_start.empty() ? 0 : block_start.size() - 1; }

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
      set_record_forces(record_forces);
      make_blocks();
      n_indexed = n_particles;
    }

    std::size_t memory_bytes() const
    {
      return pairs.row_start.capacity() * 4 + pairs.row_of.capacity() * 4 +
             pairs.column.capacity() * 4 + shear_force.capacity() * sizeof(Vector<dim>) +
             rolling_moment.capacity() * sizeof(Rotation<dim>) +
             touching.capacity() + bonded.capacity() + force.capacity() * sizeof(Vector<dim>) +
             block_start.capacity() * 4 + shares_.block.capacity() * 4 +
             shares_.row.capacity() * sizeof(std::size_t);
    }

  private:
    mutable Shares shares_;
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
    /// The contacts of the particles of the pair kernel's block s
    /// (ContactList::block_start): block_start[s]..block_start[s+1]-1.
    std::vector<std::uint32_t> block_start;

    std::size_t size() const { return particle.size(); }
    std::size_t n_blocks() const { return block_start.empty() ? 0 : block_start.size() - 1; }

    /// Cut the contacts (sorted by particle) along the pair kernel's blocks
    /// of rows `row_block_start`.
    void index_blocks(const std::vector<std::uint32_t> &row_block_start)
    {
      block_start.resize(row_block_start.size());
      for (std::size_t s = 0; s < row_block_start.size(); ++s)
        block_start[s] = static_cast<std::uint32_t>(
          std::lower_bound(particle.begin(), particle.end(), row_block_start[s]) - particle.begin());
    }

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

    std::size_t memory_bytes() const
    {
      return (particle.capacity() + wall.capacity()) * 4 + touching.capacity() +
             (shear_force.capacity() + force.capacity() + contact_point.capacity()) *
               sizeof(Vector<dim>) +
             rolling_moment.capacity() * sizeof(Rotation<dim>) +
             normal_stiffness.capacity() * sizeof(double) + block_start.capacity() * 4;
    }
  };
} // namespace dem
