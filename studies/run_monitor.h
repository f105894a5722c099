// End conditions of a run and the progress line on long runs.
#pragma once

#include <studies/common/progress.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ostream>
#include <string>

namespace studies
{
  /// When a run ends: whichever limit is reached first (0: not used).
  struct RunLimits
  {
    double      end_time     = 0; ///< [s] of simulated time
    std::size_t max_steps    = 0;
    double      target_ratio = 0; ///< mean unbalanced-force ratio
  };

  /**
   * Checks the end conditions and prints a progress line every `interval`
   * seconds of wall clock: what the run does, step, simulated time, steps per
   * second, unbalanced ratio, the share of the stage's end condition done and
   * the time left; each line goes to the progress file too
   * (report_progress()).
   */
  class RunMonitor
  {
  public:
    RunMonitor(const RunLimits &limits, const double interval)
        : limits_(limits), interval_(interval), start_(clock::now()), last_(start_)
    {
    }

    /// True once a limit is reached; reason() then says which.
    bool done(const double time, const std::size_t steps, const double ratio)
    {
      if (limits_.end_time > 0 && time >= limits_.end_time * (1 - 1e-12))
        reason_ = "reached the end time";
      else if (limits_.max_steps > 0 && steps >= limits_.max_steps)
        reason_ = "reached the maximum number of steps";
      else if (limits_.target_ratio > 0 && steps > 0 && ratio < limits_.target_ratio)
        reason_ = "reached the target unbalanced ratio";
      return !reason_.empty();
    }

    const std::string &reason() const { return reason_; }

    /// Seconds of wall clock since the start.
    double elapsed() const { return seconds(clock::now() - start_); }

    /// A new stage starts, `share` of it done: its share and time left count from now.
    void begin_stage(const double share = 0)
    {
      stage_clock_.start(share);
      ratio_ = Convergence();
    }

    /// True when a progress line would be printed now (cheap to ask every step).
    bool due(const std::size_t steps) const
    {
      return interval_ > 0 && (steps & 63) == 0 && seconds(clock::now() - last_) >= interval_;
    }

    /// Print the progress line if `interval` seconds have passed since the
    /// last. `share`: of the stage's end condition done (negative: unknown),
    /// taken with the run's limits, whichever is nearer.
    void progress(std::ostream &out, const double time, const std::size_t steps, const double ratio,
                  const std::string &stage = "", double share = -1)
    {
      if (!due(steps))
        return;
      const auto now = clock::now();
      // Speed since the last line (a study may restart its step count per stage).
      const double rate = steps > last_steps_ ? (steps - last_steps_) / std::max(seconds(now - last_), 1e-9)
                                              : steps / std::max(seconds(now - start_), 1e-9);
      last_             = now;
      last_steps_       = steps;
      if (limits_.end_time > 0)
        share = std::max(share, time / limits_.end_time);
      if (limits_.max_steps > 0)
        share = std::max(share, static_cast<double>(steps) / limits_.max_steps);
      if (limits_.target_ratio > 0)
        share = std::max(share, ratio_.share(ratio, limits_.target_ratio));
      const std::string done = stage_clock_.report(
          {stage.empty() ? "run" : stage, share, -1, steps, time, ratio, rate});
      char line[256];
      std::snprintf(line, sizeof line, "step %zu | t = %.4e s | %.3g steps/s | unbalanced ratio %.3e", steps,
                    time, rate, ratio);
      out << (stage.empty() ? "" : stage + " | ") << line << (done.empty() ? "" : " | " + done) << std::endl;
    }

  private:
    using clock = std::chrono::steady_clock;
    static double seconds(const clock::duration d) { return std::chrono::duration<double>(d).count(); }

    RunLimits         limits_;
    double            interval_;
    clock::time_point start_, last_;
    std::size_t       last_steps_ = 0;
    std::string       reason_;
    StageClock        stage_clock_;
    Convergence       ratio_;
  };
} // namespace studies
