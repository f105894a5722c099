// The threads' shares of the pair kernel's blocks and of the particles.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

namespace dem
{
  /// What a particle costs in the loops over particles (motion, gravity,
  /// velocity update), in units of a candidate pair of the pair kernel: about
  /// 0.7 on the 3D linear benchmark bed (bench/RESULTS.md, round 5).
  constexpr double share_row_weight = 0.7;

  /**
   * A flag per block of the pair kernel that one thread raises when the block
   * is done and another waits for. Each run of the kernel calls start(),
   * which lowers all flags at once (a flag is up if it holds the run's
   * number).
   */
  class BlockSignals
  {
  public:
    /// A new run over n blocks (called outside the parallel region).
    void start(const std::size_t n)
    {
      if (n > size_)
        {
          flags_.reset(new std::atomic<std::uint64_t>[n]);
          for (std::size_t s = 0; s < n; ++s)
            flags_[s].store(0, std::memory_order_relaxed);
          size_ = n;
        }
      ++run_;
    }

    void signal(const std::size_t s) { flags_[s].store(run_, std::memory_order_release); }

    /// Return once block s is done in this run (what it wrote then visible).
    void wait(const std::size_t s) const
    {
      for (unsigned spins = 0; flags_[s].load(std::memory_order_acquire) != run_; ++spins)
        if (spins % 1024 == 1023)
          std::this_thread::yield();
    }

  private:
    std::unique_ptr<std::atomic<std::uint64_t>[]> flags_;
    std::size_t                                   size_ = 0;
    std::uint64_t                                 run_  = 0;
  };

  /**
   * Which blocks of the share [begin, end) of the pair kernel's n_blocks
   * blocks wait for the other shares (ContactList): its first block if it is
   * odd (block begin - 1 of the share before adds to the same particles, and
   * first), and its last block if it is odd and not the model's last (the
   * next share's first block adds to the same particles, and first).
   */
  inline std::pair<bool, bool> waiting_blocks(const std::size_t begin, const std::size_t end,
                                              const std::size_t n_blocks)
  {
    const bool first = end > begin && begin % 2 == 1;
    const bool last  = end > begin + 1 && end % 2 == 0 && end < n_blocks;
    return {first, last};
  }

  /**
   * Cut the kernel's blocks into `threads` contiguous shares: share t is
   * blocks bound[t]..bound[t+1]-1 (bound has threads + 1 entries, bound[0] = 0,
   * bound[threads] = pairs.size(); shares may be empty). Thread t runs its
   * share's blocks in the kernel (the waiting_blocks() last, once the
   * neighbouring share's block they follow is done) and the particles of its
   * share's rows in the loops over particles, so each thread works on the
   * particles whose data its own core wrote last.
   *
   * The shares minimise the time of a step, taken as
   *   max_t P_t + share_row_weight * max_t R_t,
   * with P_t the candidate pairs of share t's blocks and R_t its rows: cut at
   * even fractions of the total, then each cut moved to its best place with
   * the others fixed, in sweeps until none moves.
   *
   * With `speed` (one entry per thread, null: all 1) thread t's P_t and R_t
   * count as P_t / speed[t] and R_t / speed[t]: a thread measured slower
   * gets less.
   *
   * The shares decide only which thread computes what: the result of a step
   * does not depend on them.
   */
  inline std::vector<std::uint32_t> balance_shares(const std::vector<std::size_t> &pairs,
                                                   const std::vector<std::size_t> &rows,
                                                   const unsigned int           threads,
                                                   const std::vector<double>   *speed = nullptr)
  {
    const std::size_t n_blocks = pairs.size();
    const unsigned    T        = std::max(1u, threads);
    const auto        rate     = [&](const unsigned t) {
      return speed && speed->size() == T && (*speed)[t] > 0 ? (*speed)[t] : 1.0;
    };
    double rate_sum = 0;
    for (unsigned t = 0; t < T; ++t)
      rate_sum += rate(t);
    // Prefix sums: pair[s] and row[s] over blocks 0..s-1.
    std::vector<double> pair(n_blocks + 1, 0), row(n_blocks + 1, 0);
    for (std::size_t s = 0; s < n_blocks; ++s)
      {
        pair[s + 1] = pair[s] + double(pairs[s]);
        row[s + 1]  = row[s] + double(rows[s]);
      }
    const auto total = [&](const std::size_t s) { return pair[s] + share_row_weight * row[s]; };
    std::vector<std::uint32_t> bound(T + 1, 0);
    bound[T] = static_cast<std::uint32_t>(n_blocks);
    double rate_before = 0; // of the threads before t
    for (unsigned t = 1; t < T; ++t)
      {
        rate_before += rate(t - 1);
        const double goal = total(n_blocks) * rate_before / rate_sum;
        std::size_t  s    = bound[t - 1];
        while (s < n_blocks && total(s) < goal)
          ++s;
        bound[t] = static_cast<std::uint32_t>(s);
      }
    const auto cost = [&]() {
      double p = 0, r = 0;
      for (unsigned t = 0; t < T; ++t)
        {
          p = std::max(p, (pair[bound[t + 1]] - pair[bound[t]]) / rate(t));
          r = std::max(r, (row[bound[t + 1]] - row[bound[t]]) / rate(t));
        }
      return p + share_row_weight * r;
    };
    double best = cost();
    for (bool moved = true; moved;)
      {
        moved = false;
        for (unsigned t = 1; t < T; ++t)
          {
            const std::uint32_t here = bound[t];
            std::uint32_t       pick = here;
            for (std::uint32_t s = bound[t - 1]; s <= bound[t + 1]; ++s)
              {
                bound[t]       = s;
                const double c = cost();
                if (c < best)
                  {
                    best = c;
                    pick = s;
                  }
              }
            bound[t] = pick;
            moved    = moved || pick != here;
          }
      }
    return bound;
  }
} // namespace dem
