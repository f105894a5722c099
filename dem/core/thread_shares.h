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
   * Two flags per block of the pair kernel: claimed (by the one thread that
   * runs the block in this run) and done (raised by that thread when an even
   * block is done, waited for by the odd blocks beside it). Each run of the
   * kernel calls start(), which lowers all flags at once (a flag is up if it
   * holds the run's number).
   */
  class BlockSchedule
  {
  public:
    /// A new run over n blocks (called outside the parallel region).
    void start(const std::size_t n)
    {
      if (n > size_)
        {
          claimed_.reset(new std::atomic<std::uint64_t>[n]);
          done_.reset(new std::atomic<std::uint64_t>[n]);
          for (std::size_t s = 0; s < n; ++s)
            {
              claimed_[s].store(0, std::memory_order_relaxed);
              done_[s].store(0, std::memory_order_relaxed);
            }
          size_ = n;
        }
      ++run_;
    }

    /// True for the one thread that claims block s first in this run.
    bool claim(const std::size_t s)
    {
      return claimed_[s].load(std::memory_order_relaxed) != run_ &&
             claimed_[s].exchange(run_, std::memory_order_acq_rel) != run_;
    }

    void signal(const std::size_t s) { done_[s].store(run_, std::memory_order_release); }

    bool done(const std::size_t s) const { return done_[s].load(std::memory_order_acquire) == run_; }

    /// Return once block s is done in this run (what it wrote then visible).
    void wait(const std::size_t s) const
    {
      for (unsigned spins = 0; !done(s); ++spins)
        if (spins % 1024 == 1023)
          std::this_thread::yield();
    }

  private:
    std::unique_ptr<std::atomic<std::uint64_t>[]> claimed_, done_;
    std::size_t                                   size_ = 0;
    std::uint64_t                                 run_  = 0;
  };

  /**
   * Run the n_blocks blocks of the pair kernel, called by each thread of a
   * parallel region (`thread` of `team`) with the same `schedule` (started
   * for this run) and shares (`share`: bounds as balance_shares() gives
   * them). run(s) runs block s; every block runs once, on one thread, and an
   * odd block after both even blocks beside it, which write to its particles
   * too (ContactList): the order in which each particle gets its terms, and
   * so the result, does not depend on which thread runs what.
   *
   * A thread runs the blocks of its shares in the order 0, 2, 1, 4, 3, ...
   * (each odd block right after the even one that follows it, while their
   * particles are in cache). An even last block goes first, since the next
   * share's first block, odd, follows it. An odd block whose even neighbour
   * in another share is not done yet is put off to the end of the share.
   * Then the thread takes what is left of the other shares, from their ends
   * backwards (even block, then the odd one after it), so that a thread whose
   * core was slowed down in this step does less, whatever its share. An odd
   * block's even neighbours that nobody has claimed are run by its thread;
   * one claimed by another thread is waited for. Even blocks never wait, so
   * no thread waits for ever.
   */
  template <class RunBlock>
  void run_blocks(BlockSchedule &schedule, const std::vector<std::uint32_t> &share,
                  const std::size_t n_blocks, const int thread, const int team, RunBlock &&run)
  {
    // The odd blocks put off (each thread's own, kept: no allocation per run
    // once it has grown).
    thread_local std::vector<std::size_t> deferred;
    const int                             shares = static_cast<int>(share.size()) - 1;
    const auto ready    = [&](const std::size_t s) { return s >= n_blocks || schedule.done(s); };
    const auto try_even = [&](const std::size_t s) {
      if (!schedule.claim(s))
        return false;
      run(s);
      schedule.signal(s);
      return true;
    };
    const auto need_even = [&](const std::size_t s) {
      if (s < n_blocks && !try_even(s))
        schedule.wait(s);
    };
    const auto try_odd = [&](const std::size_t s) {
      if (schedule.claim(s))
        {
          need_even(s - 1);
          need_even(s + 1);
          run(s);
        }
    };
    const auto odd_or_defer = [&](const std::size_t s) {
      if (ready(s - 1) && ready(s + 1))
        try_odd(s);
      else
        deferred.push_back(s);
    };
    deferred.clear();
    for (int t = thread; t < shares; t += team)
      {
        const std::size_t a = share[t], e = share[t + 1];
        const bool        early = e > a && (e - 1) % 2 == 0 && e < n_blocks;
        if (early)
          try_even(e - 1);
        for (std::size_t s = a + a % 2; s < e; s += 2)
          {
            if (!(early && s == e - 1))
              try_even(s);
            if (s > a)
              odd_or_defer(s - 1);
          }
        if (e > a && (e - 1) % 2 == 1)
          odd_or_defer(e - 1);
      }
    for (const std::size_t s : deferred)
      try_odd(s);
    // What the other threads have not begun yet, each share from its end.
    for (int k = 1; k < shares; ++k)
      {
        const int         t = (thread + k) % shares;
        const std::size_t a = share[t], e = share[t + 1];
        if (e == a)
          continue;
        const std::size_t last_even = (e - 1) - (e - 1) % 2; // below a if [a, e) has none
        for (std::size_t s = last_even + 2; s >= a + 2; s -= 2)
          {
            try_even(s - 2);
            if (s - 1 < e)
              try_odd(s - 1);
          }
        if (a % 2 == 1)
          try_odd(a);
      }
  }

  /**
   * Cut the kernel's blocks into `threads` contiguous shares: share t is
   * blocks bound[t]..bound[t+1]-1 (bound has threads + 1 entries, bound[0] = 0,
   * bound[threads] = pairs.size(); shares may be empty). Thread t runs its
   * share's blocks in the kernel (run_blocks(), which lets it take the end of
   * another share when it is done first) and the particles of its share's
   * rows in the loops over particles, so each thread works on the particles
   * whose data its own core wrote last.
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
                                                   const unsigned int              threads,
                                                   const std::vector<double>      *speed = nullptr)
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
    bound[T]           = static_cast<std::uint32_t>(n_blocks);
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
