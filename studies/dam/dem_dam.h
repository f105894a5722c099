// A rockfill dam of discs: built in lifts as a dam is (each lift spread,
// settled and compacted by a plate), trimmed to its section, then shaken at
// its base by an acceleration record. Plane (2D); the geometry is the
// model-independent DamSection, the base motion dem::GroundMotion.
#pragma once

#include <dem/generate/random_packing.h>
#include <dem/simulation.h>
#include <dem/walls/ground_motion.h>
#include <studies/dam/dam_section.h>
#include <studies/slope/dem_slope.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace studies::dam
{
  /// How the dam is built.
  struct DemDamSettings
  {
    dem::RadiusDistribution radii; ///< of the discs (dimension 2)
    /// Each lift: discs distributed with overlaps at this porosity (PFC's
    /// ball distribute) over the box's width and relaxed, the discs below held.
    double      porosity = 0.16, overlap_limit = 0.5, relaxation_tolerance = 0.02;
    std::size_t relaxation_steps = 20000;
    int         lifts            = 4;
    /// The lifts together reach this share of the dam's height before the
    /// trim (the deposit must cover the section everywhere).
    double fill_height = 1.15;
    /// Pressure of the plate that compacts each settled lift (0: none) [Pa].
    double        compaction_pressure = 0;
    double        gravity             = 9.81; ///< [m/s^2], along -y
    double        lift_ratio          = 1e-4; ///< unbalanced ratio that ends the settling of a lift
    double        equilibrium_ratio   = 1e-5; ///< ends the settling of the trimmed dam
    std::size_t   max_settle_steps    = 500000;
    std::uint64_t seed                = 1;
  };

  /// One lift of the build.
  struct Lift
  {
    std::size_t n_particles = 0;
    double      top         = 0; ///< mean of the highest disc tops after settling [m]
    double      compacted   = 0; ///< the same after compaction [m]
    std::size_t steps       = 0;
  };

  /// What building the dam did.
  struct BuiltDam
  {
    std::vector<Lift> lifts;
    std::size_t       n_distributed = 0, n_trimmed = 0, n_particles = 0;
    double            mass_trimmed = 0, mass = 0; ///< [kg/m]
    std::size_t       steps        = 0;           ///< of the whole build
    double            ratio        = 0;           ///< unbalanced ratio at the end
    double            porosity     = 0;           ///< 1 - discs' area / the section's area
    double            bulk_density = 0;           ///< mass / the section's area [kg/m^3]
  };

  /**
   * Build the dam of `section` with discs of material `soil` in `sim` (its
   * materials and settings given, no particles or walls yet): fixed walls of
   * material `wall` ("dam base" along y = 0 from the section's left end to
   * its right, "dam upstream side" and "dam downstream side" at those ends,
   * and the compaction plate "dam plate", parked far above when not in use),
   * the lifts one by one (each distributed over the box above the last,
   * relaxed with the discs below held, settled under gravity, compacted by
   * the plate held at the compaction pressure by a servo and settled again),
   * the discs whose centres lie above the section trimmed, settled again.
   * The discs keep their order (the reordering is switched off), so that the
   * shaking can follow groups of them by index. Throws std::runtime_error
   * where a settling does not reach the ratio or the lifts do not cover the
   * section (raise `fill_height`).
   */
  BuiltDam build_dem_dam(dem::Simulation<2> &sim, const DamSection &section, std::uint16_t soil,
                         std::uint16_t wall, const DemDamSettings &settings,
                         const std::function<void(const std::string &)> &progress = {});

  using slope::StressPoint;

  /// The stress on the dam's axis (x = 0) on `n` measurement circles of
  /// `radius` from `radius` above the base to `radius` below the crest.
  std::vector<StressPoint> axis_stress_profile(const dem::Simulation<2> &sim, const DamSection &section,
                                               double bulk_density, double gravity, int n, double radius);

  /// A group of discs that moves as one instrument: those whose centres lie
  /// within `radius` of `centre` when it is made; the indices of sim.particles.
  struct Instrument
  {
    std::string              name;
    dem::Vector<2>           centre = dem::Vector<2>::Zero();
    std::vector<std::size_t> discs;
  };
  Instrument make_instrument(const dem::Simulation<2> &sim, const std::string &name,
                             const dem::Vector<2> &centre, double radius);
  /// The mass-weighted mean over the instrument's discs of `field`
  /// (sim.particles.position or .velocity).
  dem::Vector<2> instrument_mean(const dem::Simulation<2> &sim, const Instrument &i,
                                 const std::vector<dem::Vector<2>> &field);

  /// How the dam is shaken and what is recorded.
  struct ShakeSettings
  {
    double after           = 1;     ///< model time after the record's end (the dam comes to rest) [s]
    double local_damping   = 0;     ///< during the shaking (0: the dynamics, the dashpots dissipate)
    double sample_interval = 0.005; ///< between samples of the histories [s]
    /// Instruments on the axis at these elevations [m] (clamped to the
    /// circle's radius above the base and below the crest); the last is the crest's.
    std::vector<double> heights;
    double              radius = 0; ///< of the instruments' circles [m]
    /// A disc that moved more than this (relative to the base) is of the sliding mass [m].
    double moved_threshold = 0;
    /// The slope's porosity, for the sliding mass's volume.
    double porosity = 0.2;
  };

  /// The sampled histories and what the shaking left.
  struct ShakeResult
  {
    double              dt = 0; ///< between samples [s]
    std::vector<double> time;   ///< since the start of the shaking [s]
    /// Of the walls: where they are, and their mean velocity over the interval
    /// up to each sample (0 at the first) [m], [m/s].
    std::vector<double>     base_velocity, base_displacement;
    std::vector<double>     record_acceleration; ///< the corrected record's [m/s^2]
    std::vector<Instrument> instruments;
    /// Per instrument, its mean velocity over the interval up to each sample [m/s].
    std::vector<std::vector<double>> velocity_x;
    std::vector<std::vector<double>> displacement_x;   ///< per instrument, relative to the base [m]
    std::vector<std::vector<double>> displacement_y;   ///< per instrument [m]
    std::vector<dem::EnergyAccount>  energy;           ///< cumulative, at each sample
    std::vector<dem::Vector<2>>      start_positions;  ///< of every disc at the start
    std::vector<dem::Vector<2>>      displacement;     ///< of every disc at the end, relative to the base
    std::vector<std::size_t>         sliding;          ///< discs that moved more than the threshold
    double                           sliding_mass = 0; ///< [kg/m]
    double                           sliding_area = 0; ///< discs' area over (1 - porosity) [m^2/m]
    /// Where the sliding mass started: its discs' extent at the start [m].
    double slide_x_min = 0, slide_x_max = 0, slide_y_min = 0, slide_y_max = 0;
    /// Discs that ended beyond a toe (ravelled down the faces) and their mass.
    std::size_t n_ravelled    = 0;
    double      ravelled_mass = 0;
    double      mass_before = 0, mass_after = 0; ///< [kg/m]
    std::size_t outside_box = 0; ///< discs that ended outside the walls (0: none left the domain)
    std::size_t steps       = 0;
    double      wall_clock  = 0; ///< [s]
    /// Where a shaking stopped at a checkpoint goes on: the instruments'
    /// positions at the start, the model time of the start, the local
    /// damping before the shaking and the step to take next.
    std::vector<dem::Vector<2>> instrument_start;
    double                      t0 = 0, damping_before = 0, base_start = 0;
    std::size_t                 next_step = 1, every = 1;
  };

  /**
   * Shake the dam in `sim` (built, at rest, its energy account on): the base
   * and side walls move together along x with `motion`'s velocity (at the
   * middle of each step, so that their displacement is the record's), for
   * the record and `after` more, at the set local damping; the histories
   * sampled every sample interval (rounded to whole steps). `progress` is
   * told the time done, the time to do and the wall clock so far. `sim` is
   * left at the end, its damping as it was. Every `checkpoint_samples`
   * samples (0: never) `checkpoint` is told the result so far, the model
   * then in the state to save (Simulation::save_checkpoint()). With
   * `resume`, such a result, `sim` is the model saved with it: the shaking
   * goes on from there and ends as the uninterrupted one, bit for bit.
   */
  ShakeResult shake(dem::Simulation<2> &sim, const DamSection &section, const dem::GroundMotion &motion,
                    const ShakeSettings                               &settings,
                    const std::function<void(double, double, double)> &progress   = {},
                    const std::function<void(const ShakeResult &)>    &checkpoint = {},
                    std::size_t checkpoint_samples = 0, const ShakeResult *resume = nullptr);

  /// What a down-hole test measured: the dam's shear-wave velocity.
  struct PulseTest
  {
    double              frequency = 0;           ///< of the pulse [Hz]
    std::vector<double> heights, arrivals;       ///< of the base and each instrument [m], [s]
    double              shear_wave_velocity = 0; ///< the slope of heights over arrivals [m/s]
    double              fit_error           = 0; ///< its standard error [m/s]
    /// The first instrument the pulse did not reach (its arrival NaN, V_s NaN), or empty.
    std::string unreached;
    ShakeResult r;
  };

  /**
   * The dam's shear-wave velocity as a down-hole test measures it: the base
   * moved by one period of a sine of acceleration of `frequency` and
   * amplitude `peak` (a velocity pulse that ends at rest), the instruments'
   * velocities sampled every step, and the time each first passes a quarter
   * of the base's peak velocity (the base's own, for the base at y = 0: the
   * pulse's front) fitted by a line against the instrument's height: V_s its
   * slope. Waves in a shear
   * beam, of any section, travel up at V_s. `settings` give the instruments;
   * the test runs for the pulse and `after`. `sim` is left at the end.
   */
  PulseTest pulse_test(dem::Simulation<2> &sim, const DamSection &section, double frequency, double peak,
                       ShakeSettings settings);
} // namespace studies::dam
