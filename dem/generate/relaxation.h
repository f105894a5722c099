// Relaxing the overlaps of a distributed specimen (PFC `ball distribute`
// followed by cycling with velocities reset, PFC `calm`).
#pragma once

#include <dem/simulation.h>

#include <cstddef>
#include <functional>

namespace dem
{
  /// The largest overlap of two particles, or of a particle and a wall, over
  /// the smaller radius (0 when nothing overlaps). Uses the neighbour lists of
  /// the last rebuild. With `skip_held`, overlaps that no motion can change
  /// are left out: of two held particles (every degree of freedom fixed), of
  /// a held particle and a wall.
  template <int dim>
  double largest_overlap_ratio(const Simulation<dim> &sim, bool skip_held = false);

  /// The overlaps of the touching particle pairs over their smaller radius.
  struct OverlapRatios
  {
    double      mean = 0, largest = 0; ///< 0 when no pair touches
    std::size_t contacts = 0;          ///< the touching pairs
  };

  /// The overlap ratios of the particle pairs that touch (walls left out),
  /// summed in the order of the neighbour lists of the last rebuild.
  template <int dim>
  OverlapRatios particle_overlap_ratios(const Simulation<dim> &sim);

  /**
   * Push overlapping particles apart as PFC users do after `ball distribute`
   * (`cycle ... calm 10`): frictionless cycles with local damping of at least
   * 0.7, every velocity set to zero every 10 steps, and the divergence check
   * on overlaps off, until the largest overlap ratio is at most `tolerance`
   * (checked at each reset; held particles' overlaps among themselves, which
   * cannot relax, left out: a new layer relaxed on a deposit held in place)
   * or `max_steps` have run. Leaves the particles at
   * rest, and the materials and settings as they were; returns the steps taken.
   * `progress`, if given, is told the steps so far and the largest overlap
   * ratio at each check.
   */
  template <int dim>
  std::size_t relax_overlaps(Simulation<dim> &sim, double tolerance, std::size_t max_steps,
                             const std::function<void(std::size_t, double)> &progress = {});
} // namespace dem
