// Contacts between particles and between particles and walls: arrays aligned
// with the neighbour list, with the shear history carried across rebuilds.
#pragma once

#include <dem/core/buffers.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/core/dimension.h>
#include <dem/core/thread_shares.h>
#include <dem/search/neighbour_search.h>

#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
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
   * The history of the touching contacts between particles, by rows like a
   * PairIndex: the contacts of particle i with partners of larger index are
   * row_start[i]..row_start[i+1]-1, their columns ascending. Made from the
   * old pair list before the neighbour list is rebuilt in place, and merged
   * row by row into the new one (ContactList::adopt()).
   */
  template <int dim>
  struct HistoryRows
  {
    std::vector<std::uint32_t> row_start;
    std::vector<std::uint32_t> column;
    std::vector<Vector<dim>>   shear_force;
    /// Empty for laws without rolling resistance.
    std::vector<Rotation<dim>> rolling_moment;

    std::size_t rows() const { return row_start.empty() ? 0 : row_start.size() - 1; }

    /// The rows of a list of histories sorted by key, for n particles.
    void assign_sorted(const std::vector<CarriedHistory<dim>> &sorted, const std::size_t n,
                       const bool with_rolling)
    {
      row_start.assign(n + 1, 0);
      column.resize(sorted.size());
      shear_force.resize(sorted.size());
      rolling_moment.resize(with_rolling ? sorted.size() : 0);
      for (std::size_t o = 0; o < sorted.size(); ++o)
        {
          const auto i = static_cast<std::size_t>(sorted[o].key >> 32);
          if (i >= n || (o > 0 && sorted[o].key <= sorted[o - 1].key))
            throw std::logic_error("HistoryRows: the carried history is not sorted by key or "
                                   "names a particle beyond the model");
          ++row_start[i + 1];
          column[o]      = static_cast<std::uint32_t>(sorted[o].key & 0xffffffffu);
          shear_force[o] = sorted[o].shear_force;
          if (with_rolling)
            rolling_moment[o] = sorted[o].rolling_moment;
        }
      for (std::size_t i = 0; i < n; ++i)
        row_start[i + 1] += row_start[i];
    }
  };

  /**
   * Give each new contact (keys sorted ascending) the history of the old contact
   * with the same key, by a merge of two sorted lists; new contacts without one
   * start from zero. `old` must be sorted by key. `rolling_moment` is filled
   * too unless it is null (laws without rolling resistance keep none).
   */
  template <int dim>
  void merge_history(const std::vector<CarriedHistory<dim>> &old, const std::vector<std::uint64_t> &new_keys,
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
   * keeps that order by running each odd block after both even blocks beside
   * it, whichever threads run them (run_blocks()).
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
      const std::size_t n      = pairs.row_start.empty() ? 0 : pairs.row_start.size() - 1;
      const std::size_t target = std::max(size() / max_blocks, min_block_pairs);
      block_start.assign(1, 0);
      std::size_t begin = 0, reach = 0;
      while (begin < n)
        {
          std::size_t end = begin, next_reach = 0;
          while (end < n && (end < reach || pairs.row_start[end] - pairs.row_start[begin] < target))
            {
              if (pairs.row_start[end + 1] > pairs.row_start[end])
                next_reach = std::max<std::size_t>(next_reach,
                                                   pairs.column[pairs.row_start[end + 1] - 1] + 1);
              ++end;
            }
          block_start.push_back(static_cast<std::uint32_t>(end));
          reach = next_reach;
          begin = end;
        }
      shares_ = Shares{};
      std::fill(thread_seconds_.begin(), thread_seconds_.end(), 0.0);
      std::fill(thread_work_.begin(), thread_work_.end(), 0.0);
      timed_runs_ = 0;
    }

    /// The shares of a team of `threads` (computed on the first call after
    /// the blocks changed; not to be called inside a parallel region).
    const Shares &thread_shares(const unsigned int threads) const
    {
      if (shares_.threads != threads || shares_.block.empty())
        {
          if (threads > 1 && speed_.size() != threads) // (one thread needs no speeds)
            {
              speed_.assign(threads, 1.0);
              thread_seconds_.assign(threads, 0.0);
              thread_work_.assign(threads, 0.0);
              timed_runs_ = 0;
            }
          balance(threads);
        }
      return shares_;
    }

    /// The work of block s in the units of balance_shares(): its candidate
    /// pairs and share_row_weight per row.
    double block_work(const std::size_t s) const
    {
      return double(pairs.row_start[block_start[s + 1]] - pairs.row_start[block_start[s]]) +
             share_row_weight * double(block_start[s + 1] - block_start[s]);
    }

    /// Add that thread t ran blocks of the given work (block_work()) in the
    /// given seconds in the pair kernel (waiting not counted).
    void add_thread_work(const unsigned int t, const double seconds, const double work) const
    {
      if (shares_.threads > 1 && t < thread_seconds_.size())
        {
          thread_seconds_[t] += seconds;
          thread_work_[t] += work;
        }
    }

    /// Runs of the pair kernel between two measurements of the threads' speeds.
    static constexpr unsigned int retune_runs = 64;

    /// After a run of the pair kernel (outside the parallel region): every
    /// retune_runs runs, each thread's speed is measured as the work of the
    /// blocks it ran per second (add_thread_work()), and the shares are
    /// balanced again on those speeds, so that a thread that runs slower
    /// (its core shared with other work) gets less. Only which thread
    /// computes what changes, never the result.
    void retune_shares() const
    {
      const unsigned int T = shares_.threads;
      if (T < 2 || thread_seconds_.size() != T || shares_.block.size() != T + 1 ||
          ++timed_runs_ < retune_runs)
        return;
      timed_runs_ = 0;
      std::vector<double> rate(T);
      double              mean     = 0;
      bool                measured = true;
      for (unsigned int t = 0; t < T; ++t)
        {
          measured = measured && thread_seconds_[t] > 0 && thread_work_[t] > 0;
          rate[t]  = measured ? thread_work_[t] / thread_seconds_[t] : 0.0;
          mean += rate[t] / T;
        }
      std::fill(thread_seconds_.begin(), thread_seconds_.end(), 0.0);
      std::fill(thread_work_.begin(), thread_work_.end(), 0.0);
      if (!measured)
        return;
      for (unsigned int t = 0; t < T; ++t) // half way to the measured speeds
        speed_[t] = 0.5 * speed_[t] + 0.5 * rate[t] / mean;
      balance(T);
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

    /// The touching contacts' history by rows (`out`), with the particle
    /// indices mapped by `old_to_new` (empty: unchanged). Rows run in
    /// parallel; the result does not depend on the number of threads.
    void touching_rows(const std::vector<std::uint32_t> &old_to_new, HistoryRows<dim> &out) const
    {
      const std::size_t n_rows  = pairs.row_start.empty() ? 0 : pairs.row_start.size() - 1;
      const bool        rolling = with_rolling;
      out.row_start.resize(n_rows + 1);
      out.row_start[0] = 0;
      if (old_to_new.empty())
        {
          // The old rows are the new ones: copy the touching contacts of
          // each row (counted first, then filled at the counts' offsets).
#pragma omp parallel for schedule(static) if (size() > parallel_threshold)
          for (std::size_t i = 0; i < n_rows; ++i)
            {
              std::uint32_t c = 0;
              for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k)
                c += touching[k];
              out.row_start[i + 1] = c;
            }
          for (std::size_t i = 0; i < n_rows; ++i)
            out.row_start[i + 1] += out.row_start[i];
          resize_rows(out, rolling);
#pragma omp parallel for schedule(static) if (size() > parallel_threshold)
          for (std::size_t i = 0; i < n_rows; ++i)
            {
              std::uint32_t o = out.row_start[i];
              for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k)
                if (touching[k])
                  {
                    out.column[o]      = pairs.column[k];
                    out.shear_force[o] = shear_force[k];
                    if (rolling)
                      out.rolling_moment[o] = rolling_moment[k];
                    ++o;
                  }
            }
          return;
        }
      // Renumbered: each contact goes to the row of its smaller new index,
      // its history's sign flipped if the two ends swap places (the history
      // is the force and moment on the first particle); then each row is put
      // in column order.
      std::fill(out.row_start.begin(), out.row_start.end(), 0);
      for (std::size_t k = 0; k < size(); ++k)
        if (touching[k])
          ++out.row_start[std::min(old_to_new[pairs.row_of[k]], old_to_new[pairs.column[k]]) + 1];
      for (std::size_t i = 0; i < n_rows; ++i)
        out.row_start[i + 1] += out.row_start[i];
      resize_rows(out, rolling);
      {
        std::vector<std::uint32_t> fill(out.row_start.begin(), out.row_start.end() - 1);
        for (std::size_t k = 0; k < size(); ++k)
          if (touching[k])
            {
              const std::uint32_t i = old_to_new[pairs.row_of[k]], j = old_to_new[pairs.column[k]];
              const double        sign = i < j ? 1.0 : -1.0;
              const std::uint32_t o    = fill[std::min(i, j)]++;
              out.column[o]            = std::max(i, j);
              out.shear_force[o]       = sign * shear_force[k];
              if (rolling)
                out.rolling_moment[o] = sign * rolling_moment[k];
            }
      }
#pragma omp parallel for schedule(dynamic, 256) if (size() > parallel_threshold)
      for (std::size_t i = 0; i < n_rows; ++i)
        {
          const std::uint32_t first = out.row_start[i], last = out.row_start[i + 1];
          if (last - first <= 16) // a few contacts: by insertion
            for (std::uint32_t o = first + 1; o < last; ++o)
              for (std::uint32_t q = o; q > first && out.column[q - 1] > out.column[q]; --q)
                {
                  std::swap(out.column[q - 1], out.column[q]);
                  std::swap(out.shear_force[q - 1], out.shear_force[q]);
                  if (rolling)
                    std::swap(out.rolling_moment[q - 1], out.rolling_moment[q]);
                }
          else // many (a large particle): through a sorted index
            {
              std::vector<std::uint32_t> order(last - first);
              for (std::uint32_t o = 0; o < order.size(); ++o)
                order[o] = first + o;
              std::sort(order.begin(), order.end(), [&](const std::uint32_t a, const std::uint32_t b) {
                return out.column[a] < out.column[b];
              });
              const std::vector<std::uint32_t> column(out.column.begin() + first, out.column.begin() + last);
              const std::vector<Vector<dim>>   shear(out.shear_force.begin() + first,
                                                     out.shear_force.begin() + last);
              std::vector<Rotation<dim>>       moment;
              if (rolling)
                moment.assign(out.rolling_moment.begin() + first, out.rolling_moment.begin() + last);
              for (std::uint32_t o = 0; o < order.size(); ++o)
                {
                  out.column[first + o]      = column[order[o] - first];
                  out.shear_force[first + o] = shear[order[o] - first];
                  if (rolling)
                    out.rolling_moment[first + o] = moment[order[o] - first];
                }
            }
        }
    }

    /// Adopt a new pair index (for `n_particles` particles), carrying `history`.
    void adopt(PairIndex &&new_pairs, const HistoryRows<dim> &history, const std::size_t n_particles)
    {
      pairs = std::move(new_pairs);
      adopt(history, n_particles);
    }

    /// The pair index was rebuilt in place (for `n_particles` particles):
    /// give each pair the history of the same pair in `history` (empty, or
    /// one row per particle), zero for a new one, row by row in parallel;
    /// clear the bond flags and the force record, and cut the blocks.
    void adopt(const HistoryRows<dim> &history, const std::size_t n_particles)
    {
      const std::size_t n_rows  = pairs.row_start.empty() ? 0 : pairs.row_start.size() - 1;
      const bool        carried = !history.row_start.empty();
      if (carried && history.rows() != n_rows)
        throw std::logic_error("ContactList::adopt: the history has " + std::to_string(history.rows()) +
                               " rows, the pair index " + std::to_string(n_rows));
      const std::size_t m = size();
      resize_for_overwrite(shear_force, m);
      resize_for_overwrite(touching, m);
      resize_for_overwrite(rolling_moment, with_rolling ? m : 0);
      resize_for_overwrite(bonded, m);
      resize_for_overwrite(force, record_forces ? m : 0);
      const bool rolling = with_rolling, record = record_forces;
#pragma omp parallel for schedule(static) if (m > parallel_threshold)
      for (std::size_t i = 0; i < n_rows; ++i)
        {
          std::uint32_t       o     = carried ? history.row_start[i] : 0;
          const std::uint32_t o_end = carried ? history.row_start[i + 1] : 0;
          for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k)
            {
              const std::uint32_t j = pairs.column[k];
              while (o < o_end && history.column[o] < j)
                ++o;
              if (o < o_end && history.column[o] == j)
                {
                  shear_force[k] = history.shear_force[o];
                  if (rolling)
                    rolling_moment[k] = history.rolling_moment[o];
                  touching[k] = 1;
                  ++o;
                }
              else
                {
                  shear_force[k].setZero();
                  if (rolling)
                    rolling_moment[k].setZero();
                  touching[k] = 0;
                }
              bonded[k] = 0;
              if (record)
                force[k].setZero();
            }
        }
      make_blocks();
      n_indexed = n_particles;
    }

    std::size_t memory_bytes() const
    {
      return pairs.row_start.capacity() * 4 + pairs.row_of.capacity() * 4 + pairs.column.capacity() * 4 +
             shear_force.capacity() * sizeof(Vector<dim>) +
             rolling_moment.capacity() * sizeof(Rotation<dim>) + touching.capacity() + bonded.capacity() +
             force.capacity() * sizeof(Vector<dim>) + block_start.capacity() * 4 +
             shares_.block.capacity() * 4 + shares_.row.capacity() * sizeof(std::size_t);
    }

  private:
    mutable Shares shares_;
    /// The threads' measured speeds (relative, 1 at first), the kernel's
    /// seconds and work per thread since they were last measured, and the
    /// runs since.
    mutable std::vector<double> speed_, thread_seconds_, thread_work_;
    mutable unsigned int        timed_runs_ = 0;

    /// The shares of a team of `threads` on the threads' speeds.
    void balance(const unsigned int threads) const
    {
      const std::size_t        n_b = n_blocks();
      std::vector<std::size_t> block_pairs(n_b), block_rows(n_b);
      for (std::size_t s = 0; s < n_b; ++s)
        {
          block_pairs[s] = pairs.row_start[block_start[s + 1]] - pairs.row_start[block_start[s]];
          block_rows[s]  = block_start[s + 1] - block_start[s];
        }
      shares_.threads = threads;
      shares_.block   = balance_shares(block_pairs, block_rows, threads, &speed_);
      shares_.row.resize(shares_.block.size());
      for (std::size_t t = 0; t < shares_.block.size(); ++t)
        shares_.row[t] = n_b > 0 ? block_start[shares_.block[t]] : 0;
    }

    static void resize_rows(HistoryRows<dim> &out, const bool rolling)
    {
      const std::size_t total = out.row_start.back();
      out.column.resize(total);
      out.shear_force.resize(total);
      out.rolling_moment.resize(rolling ? total : 0);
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

    std::vector<CarriedHistory<dim>> touching_history(const std::vector<std::uint32_t> &old_to_new) const
    {
      std::vector<CarriedHistory<dim>> out;
      for (std::size_t k = 0; k < size(); ++k)
        if (touching[k])
          out.push_back({contact_key(old_to_new.empty() ? particle[k] : old_to_new[particle[k]], wall[k]),
                         shear_force[k], with_rolling ? rolling_moment[k] : Rotation<dim>::Zero()});
      if (!old_to_new.empty())
        std::sort(out.begin(), out.end(), [](const auto &a, const auto &b) { return a.key < b.key; });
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
             (shear_force.capacity() + force.capacity() + contact_point.capacity()) * sizeof(Vector<dim>) +
             rolling_moment.capacity() * sizeof(Rotation<dim>) +
             normal_stiffness.capacity() * sizeof(double) + block_start.capacity() * 4;
    }
  };
} // namespace dem
