// Breakage of a model while it is loaded: broken bonds, Hardin's Br and
// Einav's B against the gradation at the start (docs/breakage.md).
#pragma once

#include <dem/measure/gradation.h>
#include <dem/simulation.h>

#include <functional>
#include <stdexcept>
#include <vector>

namespace dem
{
  /// The gradation by mass of the free particles (discs or spheres; clumps
  /// and their pebbles are left out): sizes are diameters, weights masses, so
  /// fragments (denser than their parents) count with their mass.
  template <int dim>
  GradationCurve particle_gradation(const Simulation<dim> &sim)
  {
    const auto         &p = sim.particles;
    std::vector<double> sizes, masses;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!p.in_clump(i))
        {
          sizes.push_back(2.0 * p.radius[i]);
          masses.push_back(p.mass[i]);
        }
    if (sizes.empty())
      throw std::invalid_argument("particle_gradation: the model has no free particle");
    return GradationCurve(std::move(sizes), std::move(masses));
  }

  /// Broken bonds over all bonds in the list (0 without bonds). Bonds dropped
  /// with a replaced particle are no longer in the list and do not count.
  template <int dim>
  double broken_bond_fraction(const Simulation<dim> &sim)
  {
    const auto &b = sim.bonds();
    return b.empty() ? 0.0 : double(b.size() - b.n_intact()) / double(b.size());
  }

  /// Breakage measures at one moment.
  struct BreakageState
  {
    double broken_bond_fraction = 0;
    /// Hardin's relative breakage Br against the initial gradation.
    double relative_breakage = 0;
    /// Einav's breakage index B against the initial gradation.
    double breakage_index = 0;
  };

  /**
   * Keeps the gradation of a model at its construction and measures breakage
   * against it later: one row of a history (broken-bond fraction, Br, B).
   * The gradation is that of the free particles by default, or any other
   * (the fragments of agglomerates: dem/measure/agglomerate_fragments.h).
   */
  template <int dim>
  class BreakageMonitor
  {
  public:
    /// The gradation of a model now.
    using Gradation = std::function<GradationCurve(const Simulation<dim> &)>;

    /// `lower_size`: Hardin's lower size [m]; `minimum_size`: d_m of Einav's
    /// ultimate gradation [m], below the largest particle; `fractal_dimension`
    /// of that gradation. Throws std::invalid_argument for bad sizes.
    BreakageMonitor(const Simulation<dim> &sim, const double minimum_size, const double lower_size = 0.074e-3,
                    const double fractal_dimension = 2.5)
        : BreakageMonitor(particle_gradation(sim), &particle_gradation<dim>, minimum_size, lower_size,
                          fractal_dimension)
    {
    }

    /// Against the gradation `initial`, measuring the gradation `gradation`
    /// gives (the same kind of curve as `initial`); the sizes as above.
    BreakageMonitor(GradationCurve initial, Gradation gradation, const double minimum_size,
                    const double lower_size = 0.074e-3, const double fractal_dimension = 2.5)
        : initial_(std::move(initial)), gradation_(std::move(gradation)), minimum_size_(minimum_size),
          lower_size_(lower_size), fractal_dimension_(fractal_dimension)
    {
      // Checks the sizes once, here, rather than at the first measurement.
      hardin_relative_breakage(initial_, initial_, lower_size_);
      einav_breakage_index(initial_, initial_, minimum_size_, fractal_dimension_);
    }

    BreakageState measure(const Simulation<dim> &sim) const
    {
      const GradationCurve now = gradation_(sim);
      BreakageState        s;
      s.broken_bond_fraction = broken_bond_fraction(sim);
      s.relative_breakage    = hardin_relative_breakage(initial_, now, lower_size_);
      s.breakage_index       = einav_breakage_index(initial_, now, minimum_size_, fractal_dimension_);
      return s;
    }

    const GradationCurve &initial_gradation() const { return initial_; }

    /// The gradation of `sim` now, as measured.
    GradationCurve gradation(const Simulation<dim> &sim) const { return gradation_(sim); }

  private:
    GradationCurve initial_;
    Gradation      gradation_;
    double         minimum_size_, lower_size_, fractal_dimension_;
  };
} // namespace dem
