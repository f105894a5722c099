// What the lab-test studies share: running a stage until its end condition,
// and the least-squares line of their fits.
#pragma once

#include <dem/simulation.h>
#include <studies/run_monitor.h>

#include <cstddef>
#include <iostream>
#include <limits>
#include <utility>
#include <vector>

namespace studies
{
  /// Step `sim` until `done()` holds (checked after each step and `each()`) or
  /// `max_steps` have run, printing `stage()` in the progress line; returns
  /// true if `done` was reached.
  template <int dim, typename Done, typename Each, typename Label>
  bool run_until(dem::Simulation<dim> &sim, const std::size_t max_steps, Done done, Each each,
                 RunMonitor &monitor, Label stage)
  {
    for (std::size_t s = 0; s < max_steps; ++s)
      {
        sim.step();
        each();
        if (done())
          return true;
        if (monitor.due(sim.n_steps()))
          monitor.progress(std::cout, sim.time(), sim.n_steps(), sim.unbalanced_ratio(), stage());
      }
    return false;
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
