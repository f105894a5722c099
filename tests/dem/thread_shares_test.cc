// The threads' shares of the pair kernel's blocks (dem/core/thread_shares.h).
#include <dem/core/contact_list.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/core/thread_shares.h>

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

using namespace dem;

namespace
{
  /// The step time the shares minimise, computed directly from its definition.
  double step_cost(const std::vector<std::size_t> &pairs, const std::vector<std::size_t> &rows,
                   const std::vector<std::uint32_t> &bound)
  {
    double p = 0, r = 0;
    for (std::size_t t = 0; t + 1 < bound.size(); ++t)
      {
        double pair = 0, row = 0;
        for (std::size_t s = bound[t]; s < bound[t + 1]; ++s)
          {
            pair += double(pairs[s]);
            row += double(rows[s]);
          }
        p = std::max(p, pair);
        r = std::max(r, row);
      }
    return p + share_row_weight * r;
  }

  void expect_cover(const std::vector<std::uint32_t> &bound, const unsigned threads,
                    const std::size_t n_blocks)
  {
    ASSERT_EQ(bound.size(), threads + 1u);
    EXPECT_EQ(bound.front(), 0u);
    EXPECT_EQ(bound.back(), n_blocks);
    EXPECT_TRUE(std::is_sorted(bound.begin(), bound.end()));
  }
} // namespace

// Equal blocks: each thread gets the same number of blocks.
TEST(ThreadShares, EqualBlocksSplitEvenly)
{
  const std::vector<std::size_t> pairs(8, 1000), rows(8, 200);
  EXPECT_EQ(balance_shares(pairs, rows, 1), (std::vector<std::uint32_t>{0, 8}));
  EXPECT_EQ(balance_shares(pairs, rows, 2), (std::vector<std::uint32_t>{0, 4, 8}));
  EXPECT_EQ(balance_shares(pairs, rows, 4), (std::vector<std::uint32_t>{0, 2, 4, 6, 8}));
}

// Threads of different measured speeds: a thread three times as fast gets
// three times the blocks; speeds of the wrong size count as even.
TEST(ThreadShares, FasterThreadsGetMoreBlocks)
{
  const std::vector<std::size_t> pairs(8, 1000), rows(8, 200);
  const std::vector<double>      speed{1.0, 3.0}, three{1.0, 1.0, 1.0};
  EXPECT_EQ(balance_shares(pairs, rows, 2, &speed), (std::vector<std::uint32_t>{0, 2, 8}));
  const std::vector<double> reverse{3.0, 1.0};
  EXPECT_EQ(balance_shares(pairs, rows, 2, &reverse), (std::vector<std::uint32_t>{0, 6, 8}));
  EXPECT_EQ(balance_shares(pairs, rows, 2, &three), (std::vector<std::uint32_t>{0, 4, 8}));
}

// A ContactList measures the threads' speeds from the kernel's seconds and
// work per thread: a thread that takes twice as long for the same work gets less after
// retune_runs runs of the kernel, and the shares still cover all blocks.
TEST(ThreadShares, ContactListGivesLessToASlowerThread)
{
  // A chain of 8000 particles: pairs (i, i + 1), several blocks.
  const std::size_t n = 8000;
  PairIndex         index;
  index.row_start.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i)
    index.row_start[i] = static_cast<std::uint32_t>(std::min(i, n - 1));
  for (std::uint32_t i = 0; i + 1 < n; ++i)
    {
      index.row_of.push_back(i);
      index.column.push_back(i + 1);
    }
  ContactList<3> c;
  c.adopt(std::move(index), {}, n);
  ASSERT_GE(c.n_blocks(), 4u);
  const auto even = c.thread_shares(2);
  expect_cover(even.block, 2, c.n_blocks());
  const auto work = [&](const ContactList<3>::Shares &s, const unsigned t) {
    const std::size_t a = c.block_start[s.block[t]], e = c.block_start[s.block[t + 1]];
    return double(c.pairs.row_start[e] - c.pairs.row_start[a]) + share_row_weight * double(e - a);
  };
  // Seconds in proportion to the work, thread 0 at half the speed.
  for (unsigned run = 0; run + 1 < ContactList<3>::retune_runs; ++run)
    {
      c.add_thread_work(0, 2e-9 * work(even, 0), work(even, 0));
      c.add_thread_work(1, 1e-9 * work(even, 1), work(even, 1));
      c.retune_shares();
      EXPECT_EQ(c.thread_shares(2).block, even.block) << "retuned after " << run + 1 << " runs";
    }
  c.add_thread_work(0, 2e-9 * work(even, 0), work(even, 0));
  c.add_thread_work(1, 1e-9 * work(even, 1), work(even, 1));
  c.retune_shares();
  const auto tuned = c.thread_shares(2);
  expect_cover(tuned.block, 2, c.n_blocks());
  EXPECT_LT(tuned.block[1], even.block[1]);
  EXPECT_LT(work(tuned, 0), 0.9 * work(tuned, 1));
  EXPECT_EQ(tuned.row[1], c.block_start[tuned.block[1]]);
}

// An odd count of equal blocks: the best of two shares has one block more
// than the other.
TEST(ThreadShares, OddBlockCountCostsHalfABlock)
{
  const std::vector<std::size_t> pairs(9, 1000), rows(9, 0);
  const auto                     bound = balance_shares(pairs, rows, 2);
  expect_cover(bound, 2, 9);
  EXPECT_DOUBLE_EQ(step_cost(pairs, rows, bound), 5000.0);
}

// Two threads: the shares are as good as the best of all cuts, on random
// blocks where the pairs and the rows favour different cuts.
TEST(ThreadShares, TwoThreadsFindTheBestCut)
{
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial)
    {
      const std::size_t        n = 1 + rng() % 40;
      std::vector<std::size_t> pairs(n), rows(n);
      for (std::size_t s = 0; s < n; ++s)
        {
          pairs[s] = (s % 2 ? 500 : 3000) + rng() % 2000;
          rows[s]  = 100 + rng() % 2500;
        }
      const auto bound = balance_shares(pairs, rows, 2);
      expect_cover(bound, 2, n);
      double best = std::numeric_limits<double>::infinity();
      for (std::uint32_t k = 0; k <= n; ++k)
        best = std::min(best, step_cost(pairs, rows, {0, k, static_cast<std::uint32_t>(n)}));
      EXPECT_DOUBLE_EQ(step_cost(pairs, rows, bound), best) << "trial " << trial;
    }
}

namespace
{
  /// Runs run_blocks() on `team` threads over the shares `bound` of n blocks,
  /// each block taking `delay(thread, s)` microseconds of spinning; returns,
  /// per block, the number of runs, the thread that ran it and the stamps
  /// (of one counter shared by all threads) of its start and end.
  struct BlockRuns
  {
    std::vector<int>           runs, thread;
    std::vector<std::uint64_t> begin, end;
    int                        team = 0;
  };

  template <class Delay>
  BlockRuns run_all(BlockSchedule &schedule, const std::vector<std::uint32_t> &bound, const std::size_t n,
                    const int team, Delay &&delay)
  {
    std::vector<std::atomic<int>> runs(n);
    BlockRuns                     out;
    out.thread.assign(n, -1);
    out.begin.assign(n, 0);
    out.end.assign(n, 0);
    std::atomic<std::uint64_t> clock{0};
    schedule.start(n);
#pragma omp parallel num_threads(team)
    {
      const int t = omp_get_thread_num();
#pragma omp single
      out.team = omp_get_num_threads();
      run_blocks(schedule, bound, n, t, omp_get_num_threads(), [&](const std::size_t s) {
        out.begin[s] = clock.fetch_add(1) + 1;
        runs[s].fetch_add(1);
        out.thread[s]    = t;
        const double end = omp_get_wtime() + 1e-6 * delay(t, s);
        while (omp_get_wtime() < end)
          {
          }
        out.end[s] = clock.fetch_add(1) + 1;
      });
    }
    for (std::size_t s = 0; s < n; ++s)
      out.runs.push_back(runs[s].load());
    return out;
  }
} // namespace

// Every block runs once, and each odd block after both its even neighbours
// have ended (the order that fixes each particle's sums): on 1 to 4 threads,
// every share cut of up to 9 blocks and random ones of up to 40, the blocks
// taking random times, so that threads take blocks of other shares.
TEST(ThreadShares, RunBlocksRunsEachBlockOnceAfterItsEvenNeighbours)
{
  std::mt19937_64 rng(5);
  BlockSchedule   schedule;
  const auto      check = [&](const std::vector<std::uint32_t> &bound, const std::size_t n, const int team) {
    std::vector<int> cost(n);
    for (auto &c : cost)
      c = static_cast<int>(rng() % 40);
    const BlockRuns r = run_all(schedule, bound, n, team, [&](int, std::size_t s) { return cost[s]; });
    for (std::size_t s = 0; s < n; ++s)
      {
        ASSERT_EQ(r.runs[s], 1) << "block " << s << " of " << n << ", team " << team;
        if (s % 2 == 1)
          {
            EXPECT_GT(r.begin[s], r.end[s - 1]) << "block " << s << " of " << n;
            if (s + 1 < n)
              {
                EXPECT_GT(r.begin[s], r.end[s + 1]) << "block " << s << " of " << n;
              }
          }
      }
  };
  for (const int team : {1, 2, 3, 4})
    {
      for (std::uint32_t n = 1; n <= 9; ++n)
        for (std::uint32_t k = 0; k <= n; ++k)
          {
            check({0, k, n}, n, team);
            check({0, k / 2, k, n}, n, team);
          }
      for (int trial = 0; trial < 20; ++trial)
        {
          const std::uint32_t        n = 10 + rng() % 31;
          std::vector<std::uint32_t> bound{0, static_cast<std::uint32_t>(rng() % (n + 1)),
                                           static_cast<std::uint32_t>(rng() % (n + 1)),
                                           static_cast<std::uint32_t>(rng() % (n + 1)), n};
          std::sort(bound.begin(), bound.end());
          check(bound, n, team);
        }
    }
}

// A thread slowed down (its blocks take 20 ms, the other's 30 us) gets help:
// the other thread, done with its share, runs most of the slow thread's share
// (at least 3 of its 8 blocks even if it starts 80 ms late).
TEST(ThreadShares, RunBlocksLetsAThreadTakeTheEndOfASlowerShare)
{
  BlockSchedule     schedule;
  const std::size_t n = 16;
  const BlockRuns   r = run_all(schedule, {0, 8, 16}, n, 2,
                                [](const int t, std::size_t) { return t == 0 ? 20000 : 30; });
  if (r.team < 2)
    GTEST_SKIP() << "one thread only";
  int by_1 = 0;
  for (std::size_t s = 0; s < n; ++s)
    {
      EXPECT_EQ(r.runs[s], 1);
      by_1 += r.thread[s] == 1;
    }
  EXPECT_GE(by_1, 11);
}

// More threads: the shares cover the blocks and, with many blocks alike, come
// within two blocks' cost of the perfect balance (each of the two maxima
// exceeds its mean by about one block at most).
TEST(ThreadShares, ManyThreadsCoverAndBalance)
{
  std::mt19937_64 rng(11);
  for (const unsigned threads : {3u, 4u, 7u, 16u})
    for (int trial = 0; trial < 20; ++trial)
      {
        const std::size_t        n = 64;
        std::vector<std::size_t> pairs(n), rows(n);
        double                   sum = 0, largest = 0;
        for (std::size_t s = 0; s < n; ++s)
          {
            pairs[s] = 8000 + rng() % 4000;
            rows[s]  = 2000 + rng() % 400;
            sum += pairs[s] + share_row_weight * rows[s];
            largest = std::max(largest, pairs[s] + share_row_weight * rows[s]);
          }
        const auto bound = balance_shares(pairs, rows, threads);
        expect_cover(bound, threads, n);
        EXPECT_LE(step_cost(pairs, rows, bound), sum / threads + 2 * largest)
            << threads << " threads, trial " << trial;
      }
  // More threads than blocks: some shares are empty, all blocks are covered.
  const std::vector<std::size_t> pairs(3, 100), rows(3, 10);
  expect_cover(balance_shares(pairs, rows, 8), 8, 3);
}

// for_each_share visits every item once, in its share's range, also when the
// team has fewer threads than shares.
TEST(ThreadShares, ForEachShareVisitsEveryItemOnce)
{
  const std::size_t              n = 3 * parallel_threshold + 17;
  const std::vector<std::size_t> bound{0, 100, 100, 5000, n};
  std::vector<std::atomic<int>>  seen(n);
  for_each_share(n, &bound, [&](const std::size_t b, const std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      seen[i].fetch_add(1);
  });
  for_each_share(n, nullptr, [&](const std::size_t b, const std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      seen[i].fetch_add(1);
  });
  std::size_t twice = 0;
  for (const auto &s : seen)
    twice += s.load() == 2;
  EXPECT_EQ(twice, n);
  // The sums over shares give the bits of the sums over even shares.
  const auto sum = [&](const std::vector<std::size_t> *b) {
    return deterministic_sum<double>(n, b, [](const std::size_t begin, const std::size_t end) {
      double s = 0;
      for (std::size_t i = begin; i < end; ++i)
        s += 1.0 / (1.0 + double(i));
      return s;
    });
  };
  EXPECT_EQ(sum(&bound), sum(nullptr));
}
