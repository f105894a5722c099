// A slope of discs: built as PFC users build one (a deposit under gravity in
// a box, the particles above the ground surface cut away, equilibrium
// again), and its factor of safety by strength reduction. Plane (2D); the
// geometry is the model-independent SlopeProfile.
#pragma once

#include <dem/generate/random_packing.h>
#include <dem/simulation.h>
#include <studies/slope/slope_profile.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace studies::slope
{
  /**
   * Cycle `sim` until its unbalanced ratio is at most `ratio` (checked every
   * 100 steps), at least `min_steps` and at most `max_steps`; the steps
   * taken. `progress`, if given, is told the steps so far and the ratio
   * every check.
   */
  std::size_t cycle_to_rest(dem::Simulation<2> &sim, double ratio, std::size_t min_steps,
                            std::size_t                                     max_steps,
                            const std::function<void(std::size_t, double)> &progress = {});

  /// Cycle until the unbalanced ratio is at most `ratio` (checked every
  /// 100 steps, as cycle_to_rest()); the steps taken. Throws std::runtime_error naming `study`,
  /// `what` (and `hint`) where it is not reached in `max_steps`. `progress`,
  /// if given, is told a line on the settling every ten seconds of wall clock.
  /// The message names the deck keys 'settling steps' and `ratio_key`.
  std::size_t settle(dem::Simulation<2> &sim, double ratio, std::size_t max_steps, const std::string &what,
                     const std::string &hint = "", const std::string &study = "slope",
                     const std::function<void(const std::string &)> &progress  = {},
                     const std::string                              &ratio_key = "equilibrium ratio");

  /// The ground surface of a packing: over each stretch of `width` from
  /// `left` (the last one taking the rest up to `right`), the highest disc
  /// top (`base` where none), at the stretch's middle. One pass over the
  /// discs.
  std::vector<Point2> highest_tops(const std::vector<dem::Vector<2>> &position,
                                   const std::vector<double> &radius, double left, double right, double base,
                                   double width);

  /**
   * PFC's cut of a deposit to a ground surface: throws std::runtime_error
   * (starting with `what`, "slope: the settled deposit" say) where the
   * deposit's highest disc top over some stretch of `width` lies below the
   * surface; else deletes the discs whose centres lie above it (a clump
   * whose centroid does, with all its pebbles). A `level`
   * cuts there where it lies below the surface (a layer's top). The number
   * of discs and the mass deleted.
   */
  std::pair<std::size_t, double> cut_to_surface(dem::Simulation<2> &sim, const SlopeProfile &profile,
                                                double width, const std::string &what,
                                                double level = std::numeric_limits<double>::infinity());

  /// The particles' area (per metre of thickness; a clump's the union of its pebbles) [m^2].
  double solid_area(const dem::Simulation<2> &sim);

  /// The stress on a measurement circle (compression positive) [Pa].
  struct StressPoint
  {
    double y   = 0; ///< elevation of the circle's centre [m]
    double sxx = 0, syy = 0, sxy = 0;
    double geostatic   = 0; ///< bulk unit weight times the depth below the top [Pa]
    double n_particles = 0;
  };

  /// The stress on the vertical line x on `n` measurement circles of
  /// `radius` from `radius` above `bottom` to `radius` below `top` (the
  /// ground surface there), beside the geostatic vertical stress of the bulk
  /// density.
  std::vector<StressPoint> stress_column(const dem::Simulation<2> &sim, double x, double bottom, double top,
                                         double bulk_density, double gravity, int n, double radius);

  /// A stress profile as CSV under the comment line `comment`: y, sxx, syy,
  /// sxy, the geostatic stress in the column `overburden` [Pa], K = sxx /
  /// syy and the circle's discs.
  std::string stress_profile_rows(const std::vector<StressPoint> &profile, const std::string &comment,
                                  const std::string &overburden);

  /// A layer of the deposit over the main soil (a sand cover over a
  /// sandy-cobble ground): its own discs and material.
  struct DepositLayer
  {
    double                  thickness = 0; ///< of the layer in the built ground [m]
    dem::RadiusDistribution radii;         ///< of its discs (dimension 2)
    std::uint16_t           material = 0;
  };

  /// Discs of material `soil` distributed with overlaps over [lower, upper]
  /// (PFC's ball distribute: `radii`, `seed`, `porosity`, the overlap limit
  /// over a radius), added to `sim` with ids after its largest; those of at
  /// least `coarse_diameter` (0: none) of `coarse_material`. Not relaxed.
  /// Returns the first id given.
  std::uint64_t place_discs(dem::Simulation<2> &sim, std::uint16_t soil, const dem::Vector<2> &lower,
                            const dem::Vector<2> &upper, const dem::RadiusDistribution &radii,
                            std::uint64_t seed, double porosity, double overlap_limit,
                            double coarse_diameter = 0, std::uint16_t coarse_material = 0);

  /// How a DEM slope is built.
  struct DemSlopeSettings
  {
    dem::RadiusDistribution radii; ///< of the discs (dimension 2)
    /// Porosity of the packing distributed with overlaps in the box (PFC's
    /// ball distribute), and the limit of those overlaps over a radius.
    double porosity = 0.16, overlap_limit = 0.5;
    /// Relaxation of the distributed overlaps (dem::relax_overlaps()).
    double      relaxation_tolerance = 0.02;
    std::size_t relaxation_steps     = 20000;
    /// Height of the distributed packing over the height from the base to
    /// the surface's highest point: enough that the settled deposit still
    /// covers the ground surface everywhere.
    double fill_height = 1.1;
    double gravity     = 9.81; ///< [m/s^2], along -y
    /// Unbalanced-force ratio that ends each settling (deposit, after the cut).
    double        equilibrium_ratio = 1e-4;
    std::size_t   max_settle_steps  = 500000;
    std::uint64_t seed              = 1;
    /// Layers over the main soil, from the top down (empty: one soil). The
    /// main soil is deposited first and cut to the lowest layer's base, then
    /// each layer from the bottom up over its thickness times `fill_height`
    /// (its own seed: seed + its number, from 1), settled and cut to its top.
    std::vector<DepositLayer> layers;
    /// Discs of the main soil of at least this diameter get `coarse_material`
    /// (cobbles: a rolling resistance of their own); 0: none [m].
    double        coarse_diameter = 0;
    std::uint16_t coarse_material = 0;
    /// Whether a disc of the main soil of this radius is coarse.
    bool coarse(const double radius) const { return coarse_diameter > 0 && 2 * radius >= coarse_diameter; }
    /// The coarse discs as rigid clumps of this template instead (cobbles of
    /// an angular, elongated shape), each of its disc's area (so the
    /// gradation by mass stays), centred on it and turned at random from
    /// `coarse_seed`, after the deposit's relaxation; then relaxed again.
    std::optional<dem::ClumpTemplate<2>> coarse_shape;
    std::uint64_t                        coarse_seed = 1;
  };

  /// What building the slope did.
  struct BuiltSlope
  {
    std::size_t n_distributed = 0, n_cut = 0, n_particles = 0;
    double      mass_distributed = 0, mass_cut = 0, mass = 0; ///< [kg] (discs of unit thickness)
    std::size_t relaxation_steps = 0, deposit_steps = 0, cut_steps = 0;
    double      deposit_ratio = 0, ratio = 0; ///< unbalanced ratios at the end of each settling
    double      porosity = 0;                 ///< of the slope: 1 - discs' area / the profile's area
    /// Per layer of the settings (from the top down): the elevation of its
    /// base in the built ground, the median over stretches of eight of the
    /// main soil's largest radii of the highest disc top under it [m]; its
    /// discs.
    std::vector<double>      layer_base;
    std::vector<std::size_t> layer_particles;
    std::size_t              n_coarse = 0; ///< discs (or clumps) of the coarse material
  };

  /**
   * Build a slope of discs of material `soil` on `profile` in `sim` (its
   * materials and settings given, no particles or walls yet; it is
   * initialised here): three fixed walls of material `wall` (the base, the
   * left and the right side, named "slope base", "slope left", "slope
   * right"), a packing distributed in the box up to `fill_height` and
   * relaxed, settled under gravity to the equilibrium ratio, the discs whose
   * centres lie above the ground surface deleted, settled again. The
   * particles keep their order from then on (the reordering is switched
   * off), so that a strength-reduction trial can follow them by index.
   * Throws std::runtime_error where a settling does not reach the ratio, or
   * the settled deposit does not cover the ground surface (raise
   * `fill_height` or lower `porosity`), naming the entry. `progress`, if
   * given, is told a line on each settling every ten seconds.
   */
  BuiltSlope build_dem_slope(dem::Simulation<2> &sim, const SlopeProfile &profile, std::uint16_t soil,
                             std::uint16_t wall, const DemSlopeSettings &settings,
                             const std::function<void(const std::string &)> &progress = {});

  /// The angle of repose of a material by a heap test: a column of discs
  /// against a wall, the gate on its other side lifted, the heap at rest.
  struct HeapSettings
  {
    dem::RadiusDistribution radii; ///< of the discs (dimension 2)
    /// Distribution of the column (as DemSlopeSettings).
    double      porosity = 0.16, overlap_limit = 0.5, relaxation_tolerance = 0.02;
    std::size_t relaxation_steps = 20000;
    double      column_width     = 10;   ///< and the column's height (aspect ratio 1) [m]
    double      gravity          = 9.81; ///< [m/s^2], along -y
    /// The gate rises by the column's height over this time (0: lifted at
    /// once), then the heap settles to the equilibrium ratio; both at the
    /// model's local damping, as the strength-reduction trials run [s].
    double        lift_time         = 0;
    double        equilibrium_ratio = 1e-4;
    std::size_t   max_settle_steps  = 500000;
    std::uint64_t seed              = 1;
  };

  /// What a heap test measured.
  struct Heap
  {
    /// The angle of the straight line fitted to the heap's face [deg]: the
    /// highest disc tops per stretch of two largest diameters, from the
    /// heap's highest top to its foot, those between 20 % and 80 % of its
    /// height.
    double              angle       = 0;
    double              height      = 0; ///< of the heap's highest top over the base [m]
    double              scatter     = 0; ///< root-mean-square distance of the fitted tops from the line [m]
    double              angle_error = 0; ///< the fitted angle's standard error [deg]
    Point2              line_from{}, line_to{}; ///< the fitted line over the fitted tops' x [m]
    std::size_t         n_fitted = 0;           ///< tops fitted
    std::vector<Point2> surface;                ///< the highest tops, left to right
    std::size_t         n_particles = 0;
    double              mass = 0, mass_at_rest = 0; ///< [kg/m] of the column and of the heap at rest
    std::size_t         steps = 0;                  ///< of the collapse and the settling
  };

  /**
   * The heap test of material `soil` in `sim` (its materials and settings
   * given, no particles or walls yet; it is initialised here): a column of
   * `column_width` square against a wall at x = 0 on a base of material
   * `wall` (walls "heap base", "heap left", "heap gate", "heap right"; the
   * base long enough for a heap of 15 degrees), distributed, relaxed and
   * settled under gravity; the gate is then lifted (at once, or steadily
   * over `lift_time`) and the heap settles to the equilibrium ratio. Throws
   * std::runtime_error where a settling does not reach the ratio or the
   * face holds fewer than three tops to fit (a wider column).
   */
  Heap angle_of_repose(dem::Simulation<2> &sim, std::uint16_t soil, std::uint16_t wall,
                       const HeapSettings                             &settings,
                       const std::function<void(const std::string &)> &progress = {});

  /// Settings of a DEM strength reduction.
  struct DemStrengthReductionSettings
  {
    double first_factor = 1, factor_step = 0.25; ///< the first trial, the bracketing step
    double tolerance = 0.05;                     ///< width of the final bracket [-]
    /// A trial is stable when, after `min_steps`, the unbalanced ratio
    /// falls to this and the surface layer's drift over the last check,
    /// kept up to `max_steps`, would not carry it past the displacement
    /// limit (a steadily sliding mechanism under local damping carries no
    /// unbalanced force)...
    double      equilibrium_ratio = 1e-4;
    std::size_t min_steps         = 1000;
    /// ...before the mean displacement of the discs within `surface_layer`
    /// of the ground surface (at the trial's start) passes this [m]; failure
    /// otherwise, or after `max_steps` without either.
    double       displacement_limit = 0, surface_layer = 0;
    std::size_t  max_steps      = 200000;
    unsigned int check_interval = 100; ///< steps between checks
  };

  /// One trial factor of a DEM strength reduction.
  struct DemStrengthReductionTrial
  {
    double      factor       = 0;
    bool        stable       = false;
    double      displacement = 0; ///< mean of the surface layer at the trial's end [m]
    double      ratio        = 0; ///< unbalanced ratio at its end
    std::size_t steps        = 0;
    std::string outcome; ///< "equilibrium", "displacement limit" or "step limit"
  };

  struct DemStrengthReductionResult
  {
    double                                 factor_of_safety = 0; ///< middle of the final bracket
    double                                 stable_factor = 0, failed_factor = 0;
    std::vector<DemStrengthReductionTrial> trials;
  };

  /**
   * Strength reduction of the slope in `sim` (built, at rest): each trial
   * starts from the built state (saved to `checkpoint`, a file this writes
   * and removes), divides the friction and the rolling friction of
   * material `soil` by F (the friction angle's tangent, as the FE study
   * does) and cycles under gravity until equilibrium, the displacement
   * limit or the step limit. Factors rise by the step from the first until
   * one fails (fall until one stands), then the bracket is bisected. `sim`
   * is left in the state of the last trial, its materials as they were and
   * the checkpoint removed, also where a trial or `progress` throws.
   * Throws std::invalid_argument for settings that cannot bracket (no
   * displacement limit or surface layer, a step or tolerance not above 0)
   * and std::runtime_error where F reaches 100 or 0.01 without a change.
   */
  DemStrengthReductionResult
  dem_strength_reduction(dem::Simulation<2> &sim, const SlopeProfile &profile, std::uint16_t soil,
                         const DemStrengthReductionSettings &settings, const std::string &checkpoint,
                         const std::function<void(const DemStrengthReductionTrial &)> &progress = {});

  /// The sliding process: a trigger, then the slope in real time.
  struct SlideSettings
  {
    /// The trigger: the soil's friction and rolling friction divided by this
    /// at the start (a drop of strength; 1: none) and gravity multiplied by
    /// this (1: none). A cut of the toe is made by the caller before.
    double strength_factor = 1.5, gravity_factor = 1;
    double duration      = 10;  ///< of the slide [s]
    double local_damping = 0;   ///< during the slide (0: the dynamics, contact dashpots dissipate)
    double interval      = 0.1; ///< between recorded frames [s]
    /// A disc that moved more than this by the end is of the sliding mass [m].
    double moved_threshold = 0;
    /// The slope's porosity, for the sliding mass's volume (below 0: the
    /// discs' area over the profile's, which a toe cut would make too low).
    double porosity = -1;
  };

  /// One recorded frame of a slide.
  struct SlideFrame
  {
    double                      time    = 0;                    ///< since the trigger [s]
    double                      kinetic = 0, largest_speed = 0; ///< [J/m], [m/s]
    dem::EnergyAccount          energy;                         ///< cumulative since the start of the run
    std::vector<dem::Vector<2>> positions;                      ///< of every disc
  };

  /// What a slide did.
  struct SlideResult
  {
    std::vector<SlideFrame>  frames;           ///< the first at the trigger, the last at the end
    std::vector<std::size_t> sliding;          ///< discs that moved more than the threshold
    double                   sliding_mass = 0; ///< [kg/m]
    double sliding_area = 0; ///< the discs' area over (1 - the slope's porosity) [m^2 per m]
    /// The sliding mass's centre at each frame [m] and its largest speed [m/s].
    std::vector<dem::Vector<2>> centre_path;
    double                      peak_speed = 0;
    /// How far beyond the toe (x = 0, towards -x) the sliding mass came to
    /// rest: the toe's x less the least x of a sliding disc's edge [m].
    double run_out = 0;
    /// The ground surface at the end: the highest disc top per stretch of
    /// two largest diameters, left to right.
    std::vector<Point2> deposit;
    /// Energy since the trigger [J/m]: the work of gravity (the potential
    /// energy released), what friction, dashpots and damping took, the
    /// kinetic and strain energy's change and the work of the walls; the
    /// balance's residual (0 for a closed account).
    double gravity_work = 0, dissipated = 0, kinetic_change = 0, strain_change = 0, wall_work = 0,
           residual = 0;
  };

  /// Where a slide resumes: the model restored from a checkpoint taken just
  /// after a frame was recorded, the frames up to it, the trigger's model
  /// time, and what the soil, the local damping and gravity were before the
  /// trigger.
  struct SlideResume
  {
    double                  trigger_time = 0;
    std::vector<SlideFrame> frames;
    dem::Material           original;
    double                  local_damping = 0;
    dem::Vector<2>          gravity       = dem::Vector<2>::Zero();
  };

  /**
   * The sliding process of the slope in `sim` (built, at rest, with the
   * energy account on): the trigger, then `duration` of model time at the
   * set local damping, a frame recorded every `interval` (and the frames so
   * far, the new one last, told to `frame`, if given). The sliding mass is found at the end. `sim` is left
   * at the end of the slide, its material, damping and gravity as they were. With
   * `resume`, `sim` is a checkpoint of a slide of the same settings taken
   * just after its last frame in `resume->frames`: the slide goes on from
   * there (no second trigger) and ends as the uninterrupted one, bit for bit.
   */
  SlideResult slide(dem::Simulation<2> &sim, const SlopeProfile &profile, std::uint16_t soil,
                    const SlideSettings                                        &settings,
                    const std::function<void(const std::vector<SlideFrame> &)> &frame  = {},
                    const SlideResume                                          *resume = nullptr);
} // namespace studies::slope
