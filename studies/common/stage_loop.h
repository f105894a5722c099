// What the lab-test studies share: running a stage until its end condition,
// and the least-squares line of their fits.
#pragma once

#include <dem/simulation.h>
#include <studies/run_monitor.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <functional>
#include <iostream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace studies
{
  /// Step `sim` until `done()` holds (checked after each step and `each()`) or
  /// `max_steps` have run, printing `stage()` in the progress line with
  /// `share()`, the share of `done()`'s condition reached (negative: unknown),
  /// or the share of the steps, whichever is nearer, from `start_share` (a
  /// stage resumed part done); returns true if `done` was reached.
  template <int dim, typename Done, typename Each, typename Label, typename Share>
  bool run_until(dem::Simulation<dim> &sim, const std::size_t max_steps, Done done, Each each,
                 RunMonitor &monitor, Label stage, Share share, const double start_share = 0)
  {
    monitor.begin_stage(start_share);
    for (std::size_t s = 0; s < max_steps; ++s)
      {
        sim.step();
        each();
        if (done())
          return true;
        if (monitor.due(sim.n_steps()))
          monitor.progress(std::cout, sim.time(), sim.n_steps(), sim.unbalanced_ratio(), stage(),
                           std::max(static_cast<double>(share()), static_cast<double>(s + 1) / max_steps));
      }
    return false;
  }

  /// The share done of "the unbalanced ratio below its target and the servo
  /// error below its tolerance": the lesser of the two (Convergence).
  class SettleShare
  {
  public:
    double operator()(const double ratio, const double target, const double error, const double tolerance)
    {
      return std::min(ratio_.share(ratio, target), error_.share(error, tolerance));
    }

  private:
    Convergence ratio_, error_;
  };

  /**
   * The progress line of an overlap relaxation (dem::relax_overlaps()'s
   * `progress`): every `interval` seconds of wall clock, `what`, the step of
   * at most `max_steps`, the largest overlap ratio against `tolerance`, the
   * share done and the time left; to the progress file too.
   */
  inline std::function<void(std::size_t, double)> relaxation_progress(const std::string &what,
                                                                      const double       tolerance,
                                                                      const std::size_t  max_steps,
                                                                      const double       interval)
  {
    if (!(interval > 0))
      return {};
    return [=, overlap = Convergence(), clock = StageClock(),
            last = std::chrono::steady_clock::now()](const std::size_t steps, const double ratio) mutable {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() < interval)
        return;
      last               = now;
      const double share = std::max(overlap.share(ratio, tolerance), static_cast<double>(steps) / max_steps);
      std::cout << what << ": relaxing overlaps, step " << steps << " of at most " << max_steps
                << ", largest overlap " << ratio << " of a radius (to " << tolerance << ") | "
                << clock.report({what + ": relaxing overlaps", share, -1, steps}) << std::endl;
    };
  }

  /// Least-squares line y = a + b x, as {a, b}; NaNs with fewer than two
  /// distinct x.
  inline std::pair<double, double> fit_line(const std::vector<double> &x, const std::vector<double> &y)
  {
    const double n  = static_cast<double>(x.size());
    double       sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < x.size(); ++k)
      {
        sx += x[k];
        sy += y[k];
        sxx += x[k] * x[k];
        sxy += x[k] * y[k];
      }
    const double d = n * sxx - sx * sx;
    if (x.size() < 2 || d == 0)
      return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    const double b = (n * sxy - sx * sy) / d;
    return {(sy - b * sx) / n, b};
  }
} // namespace studies
