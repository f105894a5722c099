#include <coupling/coupled_model.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace coupling
{
  template <int dim>
  CoupledModel<dim>::CoupledModel(dem::Simulation<dim> &dem, fem::FarField<dim> &field, OverlapBand<dim> band,
                                  CoupledSettings settings)
      : dem_(dem), field_(field), settings_(settings), coupler_(std::move(band), settings.coupler)
  {
    if (!(settings_.fe_share_floor > 0) || !(settings_.fe_share_floor <= coupler_.band().alpha_min()))
      throw std::invalid_argument("coupled model: the far field's share floor must lie in (0, alpha_min]");
    if (!(settings_.time_step_safety > 0) || !(settings_.time_step_safety <= 1))
      throw std::invalid_argument("coupled model: the time-step safety factor must lie in (0, 1]");
  }

  template <int dim>
  CoupledModel<dim>::~CoupledModel()
  {
    if (dead_load_hook_ != 0)
      dem_.remove_hook(dead_load_hook_);
  }

  template <int dim>
  double CoupledModel<dim>::dead_load_work() const
  {
    double work = dead_moment_work_;
    for (std::size_t p = 0; p < dead_load_.size(); ++p)
      work += dead_load_[p].dot(dem_.particles.position[p] - held_position_[p]);
    return work;
  }

  template <int dim>
  double CoupledModel<dim>::hold_current_state()
  {
    if (dt_ == 0)
      throw std::logic_error("coupled model: hold_current_state() before setup()");
    dem_.evaluate_forces();
    // The work of earlier dead loads stays in the ledger.
    dead_work_before_ += dead_load_work();
    dead_moment_work_   = 0;
    const std::size_t n = dem_.particles.size();
    dead_load_.resize(n);
    dead_moment_.resize(n);
    held_position_.resize(n);
    double largest = 0;
    for (std::size_t p = 0; p < n; ++p)
      {
        dead_load_[p]     = -dem_.particles.force[p];
        dead_moment_[p]   = -dem_.particles.moment[p];
        held_position_[p] = dem_.particles.position[p];
        largest           = std::max(largest, dead_load_[p].norm());
      }
    if (dead_load_hook_ == 0)
      dead_load_hook_ = dem_.add_hook(dem::HookPoint::post_force, [this](dem::Simulation<dim> &sim) {
        // (The spins are those of the drift just made: the dead moments' work over it.)
        for (std::size_t p = 0; p < dead_load_.size(); ++p)
          {
            sim.particles.force[p] += dead_load_[p];
            sim.particles.moment[p] += dead_moment_[p];
            dead_moment_work_ += sim.time_step() * dead_moment_[p].dot(sim.particles.spin[p]);
          }
      });
    return largest;
  }

  template <int dim>
  const BandReport &CoupledModel<dim>::setup(const std::function<void(fem::FarField<dim> &)> &static_state)
  {
    // The reference positions and the particles' own masses, before the shares.
    const std::size_t n = dem_.particles.size();
    reference_.resize(n);
    std::vector<double> masses(n);
    for (std::size_t p = 0; p < n; ++p)
      {
        for (unsigned int d = 0; d < dim; ++d)
          reference_[p][d] = dem_.particles.position[p][d];
        masses[p] = dem_.particles.mass[p] / dem_.particles.share[p];
      }

    const OverlapBand<dim> band  = coupler_.band();
    const double           floor = settings_.fe_share_floor;
    field_.set_share(
        [band, floor](const dealii::Point<dim> &x) { return std::max(band.fe_weight(x), floor); });
    field_.setup();
    if (static_state)
      static_state(field_);
    field_.start_dynamics();
    const BandReport &report = coupler_.setup(field_, reference_, masses);
    dem_.set_shares(coupler_.particle_weights());

    // The particles keep their indices.
    auto s             = dem_.settings();
    s.reorder_interval = 0;
    s.time_step        = 0;
    dem_.set_settings(s);
    dem_.initialize();
    choose_time_steps();
    s.time_step = dem_dt_;
    dem_.set_settings(s);
    scratch_.resize(n);
    previous_velocity_.reinit(field_.locally_owned_dofs(), field_.communicator());
    force_.reinit(field_.locally_owned_dofs(), field_.communicator());
    stiffness_velocity_.reinit(field_.locally_owned_dofs(), field_.communicator());
    return report;
  }

  template <int dim>
  void CoupledModel<dim>::choose_time_steps()
  {
    const double fe_stable = field_.stable_time_step(1.0), dem_stable = dem_.critical_time_step();
    const double safety = settings_.time_step_safety;
    auto         ratio  = [&](const double dt) {
      return std::max(1u, static_cast<unsigned int>(std::ceil(dt / (safety * dem_stable) * (1 - 1e-12))));
    };
    if (settings_.time_step > 0)
      {
        dt_        = settings_.time_step;
        subcycles_ = settings_.subcycles > 0 ? settings_.subcycles : ratio(dt_);
      }
    else if (settings_.subcycles > 0)
      {
        subcycles_ = settings_.subcycles;
        dt_        = safety * std::min(fe_stable, subcycles_ * dem_stable);
      }
    else
      {
        // (one substep, at the far field's step, where the DEM's is the larger)
        dt_        = safety * fe_stable;
        subcycles_ = ratio(dt_);
      }
    dem_dt_ = dt_ / subcycles_;
    if (dt_ > fe_stable)
      throw std::invalid_argument("coupled model: the far field's step " + std::to_string(dt_) +
                                  " s is above its stable step " + std::to_string(fe_stable) + " s");
    if (dem_dt_ > dem_stable)
      throw std::invalid_argument("coupled model: the DEM's step " + std::to_string(dem_dt_) + " s (" +
                                  std::to_string(dt_) + " s over " + std::to_string(subcycles_) +
                                  " substeps) is above its critical step " + std::to_string(dem_stable) +
                                  " s: more substeps or a smaller far-field step");
  }

  namespace
  {
    /// F . v + M . omega of the particles (their forces and moments of the
    /// last step): the power in the leapfrog's modified energy.
    template <int dim>
    double particle_power(const dem::Simulation<dim> &dem)
    {
      double sum = 0;
      for (std::size_t p = 0; p < dem.particles.size(); ++p)
        sum += dem.particles.force[p].dot(dem.particles.velocity[p]) +
               dem.particles.moment[p].dot(dem.particles.spin[p]);
      return sum;
    }
  } // namespace

  template <int dim>
  void CoupledModel<dim>::constrain_velocities(const double                              drift_time,
                                               const dealii::PETScWrappers::MPI::Vector *force,
                                               const bool                                first_substep)
  {
    const double fe_before = force ? (*force) * field_.velocity() : 0;
    const double dem_power = force && first_substep ? particle_power(dem_) : 0;
    // (The coupler reads and corrects the band's particles alone.)
    for (const std::size_t p : coupler_.band_particles())
      for (unsigned int d = 0; d < dim; ++d)
        scratch_[p][d] = dem_.particles.velocity[p][d];
    last_velocity_ = coupler_.constrain_velocities(field_, scratch_, drift_time);
    // Only the band's particles change: their share of f . v changes with them.
    double dem_change = 0;
    for (const std::size_t p : coupler_.band_particles())
      for (unsigned int d = 0; d < dim; ++d)
        {
          dem_change += dem_.particles.force[p][d] * (scratch_[p][d] - dem_.particles.velocity[p][d]);
          dem_.particles.velocity[p][d] = scratch_[p][d];
        }
    dem_.velocities_changed(coupler_.band_particles());
    dem_.add_external_work(last_velocity_.dem_energy_change);
    ledger_.coupling_dissipation += last_velocity_.dissipated_energy;
    if (force)
      {
        // 1/2 lambda^T A lambda less what the modified energies of the
        // corrected velocities give back is what the scheme loses. The
        // DEM's: -dt_DEM/2 f . dv. The far field's, of a correction dV with
        // tau of its step left (its displacement at N + 1 moves by tau dV):
        // -(tau - dt/2) F . dV, to first order in dt (the change of F over
        // the step neglected); at the first substep tau = dt.
        const double fe_after = (*force) * field_.velocity();
        ledger_.coupling_dissipation += (drift_time - 0.5 * dt_) * (fe_after - fe_before) +
                                        0.5 * dem_dt_ * dem_change;
        if (first_substep)
          leapfrog_term_ = -0.5 * (dt_ * fe_after + dem_dt_ * (dem_power + dem_change));
      }
  }

  template <int dim>
  void CoupledModel<dim>::constrain_displacements()
  {
    for (const std::size_t p : coupler_.band_particles())
      for (unsigned int d = 0; d < dim; ++d)
        scratch_[p][d] = dem_.particles.position[p][d] - reference_[p][d];
    const ConstraintReport r = coupler_.constrain_displacements(field_, scratch_);
    displacement_mismatch_   = r.mismatch;
    double largest           = 0;
    for (const std::size_t p : coupler_.band_particles())
      {
        dem::Vector<dim> moved;
        for (unsigned int d = 0; d < dim; ++d)
          moved[d] = reference_[p][d] + scratch_[p][d] - dem_.particles.position[p][d];
        dem_.particles.position[p] += moved;
        largest = std::max(largest, moved.norm());
      }
    dem_.positions_moved(largest);
  }

  template <int dim>
  void CoupledModel<dim>::update_ledger(const double fe_strain)
  {
    // Kinetic energies at n + 1/2 and strain energies at n: the pair that
    // the central-difference scheme conserves to O(dt^2) oscillations.
    ledger_.fe_kinetic    = field_.kinetic_energy();
    ledger_.fe_strain     = fe_strain;
    ledger_.leapfrog_term = leapfrog_term_;
    if (dem_.settings().track_energies)
      {
        const dem::EnergyAccount e = dem_.energy();
        ledger_.dem_kinetic        = e.kinetic;
        ledger_.dem_strain         = e.strain + e.bond_strain;
        ledger_.dem_dissipation    = e.slip + e.dashpot + e.damping + e.bond_breakage;
        ledger_.dem_work           = e.body_work + e.wall_work;
        ledger_.dem_work += dead_work_before_ + dead_load_work();
      }
    else
      ledger_.dem_kinetic = dem_.kinetic_energy();
  }

  template <int dim>
  void CoupledModel<dim>::tie()
  {
    if (dt_ == 0)
      throw std::logic_error("coupled model: tie() before setup()");
    constrain_velocities(0, nullptr, true);
    constrain_displacements();
    leapfrog_term_ = 0; // (the far field's force is known after a step)
    update_ledger(field_.strain_energy());
  }

  template <int dim>
  void CoupledModel<dim>::step()
  {
    if (dt_ == 0)
      throw std::logic_error("coupled model: step() before setup()");
    using clock      = std::chrono::steady_clock;
    const auto since = [](const clock::time_point t) {
      return std::chrono::duration<double>(clock::now() - t).count();
    };
    auto         t0        = clock::now();
    const double fe_strain = field_.strain_energy(); // at n (the ledger's)
    timings_.coupler += since(t0);
    t0                 = clock::now();
    previous_velocity_ = field_.velocity();
    field_.advance(dt_);
    // The far field's force at n: M (v_{n+1/2} - v_{n-1/2}) / dt (with any
    // damping and dashpots in it).
    force_ = field_.velocity();
    force_ -= previous_velocity_;
    force_.scale(field_.lumped_mass());
    force_ /= dt_;
    timings_.fe += since(t0);
    ++timings_.fe_steps;
    t0 = clock::now();
    // With substeps, the far field's corrections dV_k at tau_k of the step
    // left change its modified energy at N + 1 by more than its kinetic
    // energy and -(tau - dt/2) F_N . dV (constrain_velocities()): with
    // V_0 its velocity after the step and K its stiffness, exactly
    //   dt/2 (tau_k - dt) dV_k K V_0 + tau_k (tau_k - dt)/2 dV_k K dV_k
    //   + sum_{j<k} [(tau_k - dt/2) tau_j - dt tau_k/2] dV_k K dV_j
    // (0 at k = 0, where tau = dt). The dV live on the band: K's band block.
    const bool substeps = subcycles_ > 1;
    if (substeps)
      {
        field_.stiffness_matrix().vmult(stiffness_velocity_, field_.velocity());
        band_stiffness_velocity_ = coupler_.band_values(stiffness_velocity_);
        earlier_a_.assign(band_stiffness_velocity_.size(), 0.0);
        earlier_b_.assign(band_stiffness_velocity_.size(), 0.0);
      }
    for (unsigned int k = 0; k < subcycles_; ++k)
      {
        const double tau = (subcycles_ - k) * dem_dt_;
        constrain_velocities(tau, &force_, k == 0);
        if (substeps)
          {
            const std::vector<double> &dv = coupler_.last_correction();
            std::vector<double>       &kd = band_stiffness_correction_;
            coupler_.band_stiffness_times(dv, kd);
            double change = 0;
            for (std::size_t i = 0; i < dv.size(); ++i)
              change += 0.5 * dt_ * (tau - dt_) * dv[i] * band_stiffness_velocity_[i] +
                        0.5 * tau * (tau - dt_) * dv[i] * kd[i] +
                        (tau * earlier_a_[i] - 0.5 * dt_ * earlier_b_[i]) * kd[i];
            ledger_.coupling_dissipation -= change;
            for (std::size_t i = 0; i < dv.size(); ++i)
              {
                earlier_a_[i] += (tau - 0.5 * dt_) * dv[i];
                earlier_b_[i] += tau * dv[i];
              }
          }
        if (k == 0)
          update_ledger(fe_strain); // (the DEM's strain energy is that at n, its velocities at n + 1/2)
        timings_.coupler += since(t0);
        t0 = clock::now();
        dem_.step();
        timings_.dem += since(t0);
        ++timings_.dem_steps;
        t0 = clock::now();
      }
    ++n_steps_;
    if (settings_.displacement_interval > 0 && n_steps_ % settings_.displacement_interval == 0)
      constrain_displacements();
    if (settings_.non_affinity_interval > 0 && n_steps_ % settings_.non_affinity_interval == 0)
      {
        for (const std::size_t p : coupler_.band_particles())
          for (unsigned int d = 0; d < dim; ++d)
            scratch_[p][d] = dem_.particles.position[p][d] - reference_[p][d];
        non_affinity_        = coupler_.non_affinity(scratch_, largest_deformation_);
        largest_deformation_ = std::max(largest_deformation_, non_affinity_.largest_deformation);
        if (non_affinity_.largest > largest_non_affinity_.largest)
          largest_non_affinity_ = non_affinity_;
        if (non_affinity_.largest > settings_.non_affinity_warning)
          ++n_non_affine_;
      }
    timings_.coupler += since(t0);
  }

  template class CoupledModel<2>;
  template class CoupledModel<3>;
} // namespace coupling
