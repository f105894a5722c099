// The thread choice: one thread unless all are faster by the margin, timed
// while the model runs and timed again every interval.
#include <dem/core/thread_choice.h>

#include <gtest/gtest.h>

using dem::ThreadChooser;

namespace
{
  /// Steps that take `all` seconds with all threads and `one` with one, on a
  /// clock the test moves.
  struct Steps
  {
    double        now = 0;
    ThreadChooser chooser;
    int           max;

    Steps(const int max_threads, const ThreadChooser::Settings s)
        : chooser(max_threads, s, [this] { return now; }), max(max_threads)
    {
    }

    /// Run `n` steps; the threads of the last.
    int run(const int n, const double all, const double one)
    {
      int threads = 0;
      for (int k = 0; k < n; ++k)
        {
          threads = chooser.before_step();
          EXPECT_TRUE(threads == 1 || threads == max) << threads;
          now += threads == max ? all : one;
        }
      return threads;
    }
  };

  ThreadChooser::Settings settings()
  {
    ThreadChooser::Settings s;
    s.interval  = 10;
    s.window    = 1;
    s.min_steps = 5;
    s.margin    = 0.05;
    return s;
  }
} // namespace

TEST(ThreadChoice, KeepsAllThreadsWhereTheyPayAndOneWhereTheyDoNot)
{
  Steps pays(2, settings()); // 1.5 times faster on two threads
  EXPECT_EQ(pays.run(400, 0.01, 0.015), 2);
  EXPECT_EQ(pays.chooser.choices(), 1);
  EXPECT_NEAR(pays.chooser.rate_all(), 100, 1.5);
  EXPECT_NEAR(pays.chooser.rate_one(), 66.7, 1.5);

  Steps slower(2, settings()); // the threads' barriers cost more than they share
  EXPECT_EQ(slower.run(400, 0.012, 0.01), 1);
  EXPECT_EQ(slower.chooser.chosen(), 1);

  Steps within_margin(4, settings()); // 2 % faster is not worth three more cores
  EXPECT_EQ(within_margin.run(400, 0.0098, 0.01), 1);
  Steps beyond_margin(4, settings());
  EXPECT_EQ(beyond_margin.run(400, 0.009, 0.01), 4);

  Steps single(1, settings());
  EXPECT_EQ(single.run(100, 0.01, 0.01), 1);
  EXPECT_EQ(single.chooser.choices(), 0);
}

TEST(ThreadChoice, TimesTheStepsAgainEveryIntervalAndFollowsTheLoad)
{
  Steps s(2, settings());
  EXPECT_EQ(s.run(400, 0.01, 0.015), 2); // idle: two threads pay
  EXPECT_EQ(s.chooser.choices(), 1);
  // Another job takes a core: the two threads wait for each other.
  EXPECT_EQ(s.run(2000, 0.03, 0.015), 1);
  EXPECT_GE(s.chooser.choices(), 2); // timed again once the interval is over: one thread now
  EXPECT_NEAR(s.chooser.rate_all(), 33.3, 1.5);
  // Timing again costs little: one window a setting every interval (10 s),
  // at least 5 steps and 1 s each.
  const int    before = s.chooser.choices();
  const double start  = s.now;
  s.run(4000, 0.03, 0.015);
  const int windows = s.chooser.choices() - before;
  EXPECT_GE(windows, static_cast<int>((s.now - start) / 12.2));
  EXPECT_LE(windows, static_cast<int>((s.now - start) / 10) + 1);
}
