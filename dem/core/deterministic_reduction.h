// Sums over many items that give the same bits whatever the number of threads.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace dem
{
  /// Items per block of a deterministic reduction.
  constexpr std::size_t reduction_block = 2048;

  /// Loops over fewer items than this run on one thread: starting threads would
  /// cost more than the loop. The result is the same either way.
  constexpr std::size_t parallel_threshold = 4096;

  /**
   * Run `range(begin, end)` over the contiguous shares [bound[s], bound[s+1])
   * of [0, n), share s on thread s of the team (thread t takes shares t,
   * t + team size, ... if the team comes out smaller). Without bounds (null)
   * the shares are n / threads items each. Loops of fewer than
   * parallel_threshold items run on the calling thread.
   */
  template <typename Range>
  void for_each_share(const std::size_t n, const std::vector<std::size_t> *bound, Range &&range)
  {
    const int  shares      = bound ? static_cast<int>(bound->size()) - 1 : omp_get_max_threads();
    const auto share_begin = [&](const int s) {
      return bound ? (*bound)[s] : n * static_cast<std::size_t>(s) / static_cast<std::size_t>(shares);
    };
    if (n <= parallel_threshold || shares <= 1)
      {
        range(std::size_t(0), n);
        return;
      }
#pragma omp parallel num_threads(shares)
    for (int s = omp_get_thread_num(); s < shares; s += omp_get_num_threads())
      range(share_begin(s), share_begin(s + 1));
  }

  /**
   * Sum `block_sum(begin, end)` over fixed blocks of [0, n), threads working on
   * blocks in parallel, then add the block results in block order. The blocks do
   * not depend on the thread count, so neither does the result (no
   * floating-point atomics, no thread-count-dependent partial sums). The
   * threads take the blocks that begin in their shares (for_each_share).
   */
  template <typename T, typename BlockSum>
  T deterministic_sum(const std::size_t n, const std::vector<std::size_t> *bound, BlockSum &&block_sum)
  {
    const std::size_t n_blocks = (n + reduction_block - 1) / reduction_block;
    // Kept between calls: this runs several times per time step, which must not
    // allocate. (block_sum must not itself call deterministic_sum for the same T.)
    thread_local std::vector<T> scratch;
    std::vector<T>             &partial = scratch; // the calling thread's, shared by the team
    partial.assign(n_blocks, T{});
    const auto first_block = [](const std::size_t i) { return (i + reduction_block - 1) / reduction_block; };
    for_each_share(n, bound, [&](const std::size_t begin, const std::size_t end) {
      for (std::size_t b = first_block(begin); b < first_block(end); ++b)
        partial[b] = block_sum(b * reduction_block, std::min(n, (b + 1) * reduction_block));
    });
    T total{};
    for (const auto &p : partial)
      total += p;
    return total;
  }

  /// deterministic_sum() with even shares.
  template <typename T, typename BlockSum>
  T deterministic_sum(const std::size_t n, BlockSum &&block_sum)
  {
    return deterministic_sum<T>(n, nullptr, std::forward<BlockSum>(block_sum));
  }
} // namespace dem
