// Crushable grains as agglomerates: each grain replaced by a cluster of small
// pebbles inside it, bonded by parallel bonds to the pebbles of the same grain
// only, so that the grain breaks when its bonds break (Robertson & Bolton 2001;
// Cheng, Nakata & Bolton 2003; docs/breakage.md).
#pragma once

#include <dem/bonds/bond_parameters.h>
#include <dem/core/particle_store.h>

#include <cstdint>
#include <limits>
#include <vector>

namespace dem
{
  template <int dim>
  class Simulation;

  /// How a grain is filled with pebbles.
  struct AgglomerateParameters
  {
    /// k: the pebble radius is r = R / k for a grain of radius R (k pebbles
    /// span the grain's diameter along a lattice row); at least 2.
    double pebbles_per_diameter = 5;
    /// delta in [0, 0.5): each pebble's radius is r (1 - delta u), u uniform
    /// in [0, 1) (slightly uneven pebbles, as in Cheng et al. 2003).
    double radius_variation = 0;
    /// Seed of the lattice orientations and the radius draws.
    std::uint64_t seed = 1;

    /// Throws std::invalid_argument for values out of range.
    void check() const;
  };

  /// The pebbles' agglomerates: the grain each pebble was made from, by the
  /// pebble's id, and the agglomerates' grains (ids, radii, masses).
  struct AgglomerateMap
  {
    static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
    /// agglomerate_of[pebble id]: the agglomerate's index, `none` for ids that
    /// are not pebbles.
    std::vector<std::uint32_t> agglomerate_of;
    /// Per agglomerate: the id, radius and mass of the grain it replaced.
    std::vector<std::uint64_t> grain_id;
    std::vector<double>        grain_radius, grain_mass;
    /// The nominal pebble radius r = R / k of each agglomerate.
    std::vector<double> pebble_radius;

    std::size_t n_agglomerates() const { return grain_id.size(); }

    /// The agglomerate of the particle with id `particle_id` (or `none`).
    std::uint32_t of(const std::uint64_t particle_id) const
    {
      return particle_id < agglomerate_of.size() ? agglomerate_of[particle_id] : none;
    }
  };

  /**
   * Replace every free particle of `grains` (taken in order of their ids; a
   * pebble of a clump is refused) by an agglomerate: the points of a close-packed
   * lattice of spacing 2r (2D hexagonal, 3D face-centred cubic) centred on the
   * grain and turned by a random angle per grain, that lie within R - r of the
   * centre, each a pebble of radius r (1 - delta u). The pebbles touch their
   * lattice neighbours (up to the radius variation) and lie inside the grain.
   *
   * Mass: the pebbles of a grain share one density, the grain's mass over
   * their total volume, so the agglomerate's mass is the grain's (to round-off).
   * Each pebble takes the grain's material, groups, fixity and its rigid-body
   * velocity at the pebble's centre; the pebbles' ids are 1, 2, ... in order.
   * Particles that are not free are refused (std::invalid_argument).
   */
  template <int dim>
  ParticleStore<dim> build_agglomerates(const ParticleStore<dim>    &grains,
                                        const AgglomerateParameters &parameters, AgglomerateMap &map);

  /**
   * Install parallel bonds between the touching pebbles of each agglomerate and
   * never between two agglomerates: pairs of one agglomerate whose gap is at
   * most the radius variation allows (2 delta / (1 - delta) of the smaller
   * radius, plus 1e-9 of it) are bonded with `bond` (strengths drawn per bond
   * from its seed, docs/bonds.md). Returns the number of bonds installed.
   */
  template <int dim>
  std::size_t install_agglomerate_bonds(Simulation<dim> &sim, const AgglomerateMap &map,
                                        const ParallelBondParameters &bond, double radius_variation);
} // namespace dem
