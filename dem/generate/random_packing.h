// Particles placed at random in a box without overlap.
#pragma once

#include <dem/core/dimension.h>
#include <dem/generate/random_stream.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem
{
  /// A distribution of particle radii (by number of particles).
  struct RadiusDistribution
  {
    enum class Kind
    {
      uniform,  ///< uniform in [minimum, maximum]
      gaussian, ///< normal(mean, standard_deviation), truncated to [minimum, maximum]
      gradation ///< a gradation curve: mass fraction passing each sieve diameter
    };
    Kind   kind               = Kind::uniform;
    double minimum            = 1e-3;
    double maximum            = 1e-3;
    double mean               = 1e-3;
    double standard_deviation = 0.0;
    /// Gradation curve: increasing sieve diameters [m] and the mass fraction of
    /// the particles finer than each (non-decreasing from 0 to 1). Within a bin
    /// the radii are uniform by number; the number of particles per bin follows
    /// from its mass fraction and the mean mass of its particles, which depends on
    /// `dimension` (discs: mass ~ r^2, spheres: r^3).
    std::vector<double> sieve_diameters, passing_fractions;
    int                 dimension = 3;

    /// Throws std::invalid_argument if the parameters do not make a distribution.
    void check() const;

    /// Draw one radius.
    double sample(RandomStream &random) const;

    /// Parse "uniform", "gaussian" or "gradation"; throws std::invalid_argument.
    static Kind kind_from_string(const std::string &name);
  };

  /// A generation that would make more particles than this machine can hold.
  class ParticleBudgetError : public std::length_error
  {
  public:
    using std::length_error::length_error;
  };

  /// Throw ParticleBudgetError, with the count and the memory, if `count`
  /// particles cannot be held: more than 2^31, or more than the machine's
  /// memory at 2 kB per particle (a run with its contacts takes 0.8-1.3 kB).
  void check_particle_budget(double count);

  /// A particle to create: centre and radius.
  template <int dim>
  struct PlacedParticle
  {
    Vector<dim> centre;
    double      radius;
  };

  /**
   * Place n particles with radii from `radii` at random inside the box
   * [lower, upper] (each particle wholly inside), none overlapping another
   * (random sequential addition, largest particles first, a cell grid for the
   * overlap test). Deterministic for a given seed. Throws ParticleBudgetError
   * before allocating if n cannot be held (check_particle_budget()), std::runtime_error
   * naming the count placed when the box is too full to place the rest within
   * `max_attempts` tries per particle. With `inside`, only positions for which
   * inside(centre, radius) holds are taken (e.g. a cylinder within the box).
   */
  template <int dim>
  std::vector<PlacedParticle<dim>>
  place_without_overlap(std::size_t n, const RadiusDistribution &radii, const Vector<dim> &lower,
                        const Vector<dim> &upper, std::uint64_t seed, std::size_t max_attempts = 2000,
                        const std::function<bool(const Vector<dim> &, double)> &inside = {});

  /**
   * PFC's `ball distribute`: radii drawn from `radii` until the particles'
   * volume (area in 2D) reaches (1 - porosity) of the region's, centres
   * uniform at random with each particle wholly inside the box [lower, upper]
   * (and, with `inside`, where inside(centre, radius) holds; give the
   * region's volume then), overlaps allowed up to `max_overlap` of the smaller
   * radius (PFC allows any: 2; a limit keeps nearly coincident particles from
   * pushing others through the walls while they relax). Relax the overlaps
   * before any other cycling (relax_overlaps()). Deterministic for a given
   * seed; throws std::runtime_error if a particle finds no place, and
   * ParticleBudgetError before drawing if the expected count cannot be held.
   */
  template <int dim>
  std::vector<PlacedParticle<dim>>
  distribute_with_overlap(double porosity, const RadiusDistribution &radii, const Vector<dim> &lower,
                          const Vector<dim> &upper, std::uint64_t seed, double max_overlap = 0.5,
                          const std::function<bool(const Vector<dim> &, double)> &inside        = {},
                          double                                                  region_volume = 0);
} // namespace dem
