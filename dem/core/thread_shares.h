// The threads' shares of the pair kernel's blocks and of the particles.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dem
{
  /// What a particle costs in the loops over particles (motion, gravity,
  /// velocity update), in units of a candidate pair of the pair kernel: about
  /// 0.7 on the 3D linear benchmark bed (bench/RESULTS.md, round 5).
  constexpr double share_row_weight = 0.7;

  /**
   * Cut the kernel's blocks into `threads` contiguous shares: share t is
   * blocks bound[t]..bound[t+1]-1 (bound has threads + 1 entries, bound[0] = 0,
   * bound[threads] = pairs.size(); shares may be empty). Thread t runs the even
   * blocks of its share in the kernel's first phase, the odd ones in the
   * second, and the particles of its share's rows in the loops over
   * particles, so each thread works on the particles whose data its own core
   * wrote last.
   *
   * The shares minimise the time of a step, taken as
   *   max_t E_t + max_t O_t + share_row_weight * max_t R_t,
   * with E_t and O_t the candidate pairs of share t's even and odd blocks
   * (the two phases of the kernel each wait for their slowest thread) and R_t
   * its rows: cut at even fractions of the total, then each cut moved to its
   * best place with the others fixed, in sweeps until none moves.
   *
   * The shares decide only which thread computes what: the result of a step
   * does not depend on them.
   */
  inline std::vector<std::uint32_t> balance_shares(const std::vector<std::size_t> &pairs,
                                                   const std::vector<std::size_t> &rows,
                                                   const unsigned int           threads)
  {
    const std::size_t n_blocks = pairs.size();
    const unsigned    T        = std::max(1u, threads);
    // Prefix sums: even[s], odd[s], row[s], total[s] over blocks 0..s-1.
    std::vector<double> even(n_blocks + 1, 0), odd(n_blocks + 1, 0), row(n_blocks + 1, 0);
    for (std::size_t s = 0; s < n_blocks; ++s)
      {
        even[s + 1] = even[s] + (s % 2 == 0 ? double(pairs[s]) : 0.0);
        odd[s + 1]  = odd[s] + (s % 2 == 1 ? double(pairs[s]) : 0.0);
        row[s + 1]  = row[s] + double(rows[s]);
      }
    const auto total = [&](const std::size_t s) {
      return even[s] + odd[s] + share_row_weight * row[s];
    };
    std::vector<std::uint32_t> bound(T + 1, 0);
    bound[T] = static_cast<std::uint32_t>(n_blocks);
    for (unsigned t = 1; t < T; ++t)
      {
        const double goal = total(n_blocks) * t / T;
        std::size_t  s    = bound[t - 1];
        while (s < n_blocks && total(s) < goal)
          ++s;
        bound[t] = static_cast<std::uint32_t>(s);
      }
    const auto cost = [&]() {
      double e = 0, o = 0, r = 0;
      for (unsigned t = 0; t < T; ++t)
        {
          e = std::max(e, even[bound[t + 1]] - even[bound[t]]);
          o = std::max(o, odd[bound[t + 1]] - odd[bound[t]]);
          r = std::max(r, row[bound[t + 1]] - row[bound[t]]);
        }
      return e + o + share_row_weight * r;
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
