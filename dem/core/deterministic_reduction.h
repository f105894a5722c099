// Sums over many items that give the same bits whatever the number of threads.
#pragma once

#include <cstddef>
#include <vector>

namespace dem
{
  /// Items per block of a deterministic reduction.
  constexpr std::size_t reduction_block = 2048;

  /// Loops over fewer items than this run on one thread: starting threads would
  /// cost more than the loop. The result is the same either way.
  constexpr std::size_t parallel_threshold = 4096;

  /**
   * Sum `block_sum(begin, end)` over fixed blocks of [0, n), threads working on
   * blocks in parallel, then add the block results in block order. The blocks do
   * not depend on the thread count, so neither does the result (no
   * floating-point atomics, no thread-count-dependent partial sums).
   */
  template <typename T, typename BlockSum>
  T deterministic_sum(const std::size_t n, BlockSum &&block_sum)
  {
    const std::size_t n_blocks = (n + reduction_block - 1) / reduction_block;
    // Kept between calls: this runs several times per time step, which must not
    // allocate. (block_sum must not itself call deterministic_sum for the same T.)
    thread_local std::vector<T> scratch;
    std::vector<T>             &partial = scratch; // the calling thread's, shared by the team
    partial.assign(n_blocks, T{});
#pragma omp parallel for schedule(static) if (n_blocks > 1)
    for (std::size_t b = 0; b < n_blocks; ++b)
      {
        const std::size_t begin = b * reduction_block;
        const std::size_t end   = begin + reduction_block < n ? begin + reduction_block : n;
        partial[b]              = block_sum(begin, end);
      }
    T total{};
    for (const auto &p : partial)
      total += p;
    return total;
  }
} // namespace dem
