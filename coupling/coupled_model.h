// A DEM zone and a far field advanced together through an overlap band
// (COUPLING.md, section 5): the step sequence and the energy ledger.
#pragma once

#include <coupling/overlap_coupler.h>
#include <dem/simulation.h>
#include <fem/far_field.h>

#include <functional>
#include <vector>

namespace coupling
{
  /**
   * The energy ledger of a coupled model [J], at each far-field step N (the
   * DEM at its first substep n): kinetic energies of the velocities at
   * N + 1/2 and n + 1/2, strain energies at N and n, and the central-difference
   * terms -dt/2 F_N . V_{N+1/2} and -dt_DEM/2 f_n . v_{n+1/2}, with which the
   * sum is what the scheme conserves exactly for linear forces (the
   * leapfrog's modified energy); and what has left or entered since the
   * start. Balance: total() + coupling_dissipation + dem_dissipation -
   * dem_work = its value at the start.
   */
  struct EnergyLedger
  {
    double fe_kinetic = 0, fe_strain = 0;   ///< weighted by the far field's share
    double dem_kinetic = 0, dem_strain = 0; ///< weighted by the particles' shares
    double leapfrog_term = 0;               ///< of both sides
    /// Energy the velocity constraints removed: 1/2 lambda^T A lambda less
    /// what the leapfrog term of the corrected velocities gives back (the
    /// part that the two sides' split forces put into their mismatch within
    /// a step, O(dt), is no loss).
    double coupling_dissipation = 0;
    double dem_dissipation      = 0; ///< slip, dashpots, damping, bond breakage
    double dem_work             = 0; ///< of gravity, the walls and the dead loads on the particles
    double total() const { return fe_kinetic + fe_strain + dem_kinetic + dem_strain + leapfrog_term; }
    /// What the balance says is the initial energy.
    double balance() const { return total() + coupling_dissipation + dem_dissipation - dem_work; }
  };

  /// Where a coupled model's time went [s, wall clock].
  struct CoupledTimings
  {
    double      fe       = 0; ///< the far field's steps (and its K V_0 with substeps)
    double      dem      = 0; ///< the DEM's steps
    double      coupler  = 0; ///< constraints, ledger, monitor
    std::size_t fe_steps = 0, dem_steps = 0;
  };

  /// Settings of a coupled model.
  struct CoupledSettings
  {
    CouplerSettings coupler;
    /// The far field's share where the DEM zone carries all (inside the
    /// band's DEM-side edge): small, but above 0 so that its cells stay
    /// regular.
    double fe_share_floor = 1e-6;
    /// Safety factor on the two stable time steps.
    double time_step_safety = 0.8;
    /// DEM steps per far-field step, m (COUPLING.md, section 5); 0: the
    /// ratio of the two sides' steps, rounded up.
    unsigned int subcycles = 1;
    /// The far field's step [s]; 0: time_step_safety times the smaller of its
    /// stable step and m times the DEM's. Either way the far field's step may
    /// not pass its stable one, nor the DEM's step (the far field's over m)
    /// the DEM's critical one.
    double time_step = 0;
    /// Apply the displacement constraint every this many steps (0: never;
    /// the velocity constraint alone keeps the drift at round-off).
    unsigned int displacement_interval = 1;
    /// Evaluate the non-affinity monitor every this many steps (0: never),
    /// and the fraction above which the band's motion counts as non-affine.
    unsigned int non_affinity_interval = 10;
    double       non_affinity_warning  = 0.2;
  };

  /**
   * One DEM zone (a dem::Simulation whose particles fill the band's region)
   * in one far field, the far field's step divided into m DEM steps.
   * setup() sets the far field's share 1 - alpha and sets it up, ties the
   * particles of the band to it and sets their shares alpha; then step()
   * advances both by one far-field step:
   *  1. the far field's central-difference step (velocity at N + 1/2, displacement at N + 1);
   *  2. m times: the velocity constraint on the band (the far field's velocity
   *     is that of the whole step, so the band's particles follow a far field
   *     that moves linearly in time; the displacement at N + 1 moves by the
   *     step's remaining time times the correction), then the DEM step
   *     (positions from the corrected velocities, forces, velocities);
   *  3. the displacement constraint at N + 1 (the drift of the two sides);
   *  4. the ledger (at the first substep).
   * The far field's internal forces are evaluated once per step; the
   * multipliers tie the two sides at every DEM step.
   * The particles keep their indices (the DEM's reordering is switched off)
   * and none may be added or deleted while coupled.
   */
  template <int dim>
  class CoupledModel
  {
  public:
    using Vector = dealii::Tensor<1, dim>;

    /// The DEM model with its particles, materials and walls (not
    /// initialised); the far field with its mesh, zones and boundaries (not
    /// set up). Both must outlive this.
    CoupledModel(dem::Simulation<dim> &dem, fem::FarField<dim> &field, OverlapBand<dim> band,
                 CoupledSettings settings = {});
    ~CoupledModel();
    CoupledModel(const CoupledModel &)            = delete;
    CoupledModel &operator=(const CoupledModel &) = delete;

    /// Set up both sides and the band (dynamics of the far field started);
    /// returns what the coupler found. `static_state`, if given, is called
    /// with the far field set up and before its dynamics start: there its
    /// in-situ stress is set (FarField::set_initial_stress). The far field's
    /// dynamics are measured from its static state and see neither that
    /// stress nor its weight (their balance is assumed): the stress is what
    /// its output and a later static solve start from.
    const BandReport &setup(const std::function<void(fem::FarField<dim> &)> &static_state = {});
    /// The initial state of the far field was set (its set_dynamic_state) or
    /// the particles' velocities: tie the two sides' velocities and
    /// displacements once, as the steps do.
    void tie();
    /// Hold the particles' present state (at rest, after setup()): the
    /// residual force and moment of each, such as those of a prestressed
    /// zone at its coupled boundary or the band's split of the weight and of
    /// the stresses (the far field's own is held by its dynamics being
    /// measured from its static state), are recorded and their opposites
    /// applied at every step as dead loads (COUPLING.md, section 7; their
    /// work is in the ledger's dem_work). Returns the largest residual force
    /// [N]. Particles at the band's outer edge then hang on their contacts
    /// alone: without rolling resistance a disc there may roll away under its
    /// dead load (tests/coupling/geostatic_test.cc).
    double hold_current_state();
    /// The dead loads of hold_current_state(), one per particle [N] (empty before).
    const std::vector<dem::Vector<dim>> &dead_loads() const { return dead_load_; }
    /// One coupled step.
    void step();

    double                  time() const { return dem_.time(); }
    double                  time_step() const { return dt_; } ///< the far field's [s]
    double                  dem_time_step() const { return dem_dt_; }
    unsigned int            subcycles() const { return subcycles_; }
    const EnergyLedger     &ledger() const { return ledger_; }
    const ConstraintReport &last_velocity_constraint() const { return last_velocity_; }
    /// Largest |G U - R u| of the last displacement constraint (before it).
    double                     displacement_mismatch() const { return displacement_mismatch_; }
    const OverlapCoupler<dim> &coupler() const { return coupler_; }
    /// The last evaluation of the non-affinity monitor, the largest so far,
    /// and the number of evaluations above the warning fraction.
    const NonAffinity<dim> &non_affinity() const { return non_affinity_; }
    const NonAffinity<dim> &largest_non_affinity() const { return largest_non_affinity_; }
    std::size_t             n_non_affine() const { return n_non_affine_; }
    const CoupledTimings   &timings() const { return timings_; }

  private:
    /// The velocity constraint with `drift_time` of the far field's step
    /// left; with a `force` of the far field (its last step's) the change
    /// of both sides' leapfrog terms, and at the first substep their F . v.
    void constrain_velocities(double drift_time, const dealii::PETScWrappers::MPI::Vector *force,
                              bool first_substep);
    /// The far field's step, the DEM's and m from the settings and the two
    /// stable steps.
    void choose_time_steps();
    void constrain_displacements();
    void update_ledger(double fe_strain);

    dem::Simulation<dim>              &dem_;
    fem::FarField<dim>                &field_;
    CoupledSettings                    settings_;
    OverlapCoupler<dim>                coupler_;
    std::vector<dealii::Point<dim>>    reference_;
    std::vector<Vector>                scratch_;
    double                             dt_ = 0, dem_dt_ = 0;
    unsigned int                       subcycles_ = 1;
    std::size_t                        n_steps_   = 0;
    EnergyLedger                       ledger_;
    ConstraintReport                   last_velocity_;
    double                             displacement_mismatch_ = 0;
    NonAffinity<dim>                   non_affinity_, largest_non_affinity_;
    std::size_t                        n_non_affine_        = 0;
    double                             largest_deformation_ = 0; // of a band cell so far [m]
    dealii::PETScWrappers::MPI::Vector previous_velocity_, force_, stiffness_velocity_;
    // With substeps: K V_0 at the band DoFs and the step's earlier
    // corrections, sum (tau_j - dt/2) dV_j and sum tau_j dV_j.
    std::vector<double> band_stiffness_velocity_, earlier_a_, earlier_b_, band_stiffness_correction_;
    // Of hold_current_state(): the dead loads and moments, the held positions.
    std::vector<dem::Vector<dim>>   dead_load_, held_position_;
    std::vector<dem::Rotation<dim>> dead_moment_;
    double                          dead_moment_work_ = 0; // of the present dead moments so far [J]
    double dead_work_before_ = 0; // of the dead loads of earlier hold_current_state() calls [J]
    /// The work of the present dead loads and moments since they were set.
    double      dead_load_work() const;
    std::size_t dead_load_hook_ = 0;
    double      leapfrog_term_ = 0; // -1/2 (dt F . V + dt_DEM (f . v + M . omega)) after the first constraint
    CoupledTimings timings_;
  };
} // namespace coupling
