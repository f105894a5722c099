#include <coupling/coupled_model.h>

#include <algorithm>
#include <stdexcept>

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
  const BandReport &CoupledModel<dim>::setup()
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
    field_.start_dynamics();
    const BandReport &report = coupler_.setup(field_, reference_, masses);
    dem_.set_shares(coupler_.particle_weights());

    // One time step for both; the particles keep their indices.
    auto s             = dem_.settings();
    s.reorder_interval = 0;
    s.time_step        = 0;
    dem_.set_settings(s);
    dem_.initialize();
    dt_ = settings_.time_step_safety * std::min(field_.stable_time_step(1.0), dem_.critical_time_step());
    s.time_step = dt_;
    dem_.set_settings(s);
    scratch_.resize(n);
    previous_velocity_.reinit(field_.locally_owned_dofs(), field_.communicator());
    force_.reinit(field_.locally_owned_dofs(), field_.communicator());
    return report;
  }

  namespace
  {
    /// F . v of the particles (their forces of the last step).
    template <int dim>
    double particle_power(const dem::Simulation<dim> &dem)
    {
      double sum = 0;
      for (std::size_t p = 0; p < dem.particles.size(); ++p)
        sum += dem.particles.force[p].dot(dem.particles.velocity[p]);
      return sum;
    }
  } // namespace

  template <int dim>
  void CoupledModel<dim>::constrain_velocities(const double                              drift_time,
                                               const dealii::PETScWrappers::MPI::Vector *force)
  {
    const double      fe_before = force ? (*force) * field_.velocity() : 0;
    const double      dem_power = force ? particle_power(dem_) : 0;
    const std::size_t n         = dem_.particles.size();
    for (std::size_t p = 0; p < n; ++p)
      for (unsigned int d = 0; d < dim; ++d)
        scratch_[p][d] = dem_.particles.velocity[p][d];
    last_velocity_ = coupler_.constrain_velocities(field_, scratch_, drift_time);
    // Only the band's particles change: their share of F . v changes with them.
    double dem_change = 0;
    for (const std::size_t p : coupler_.band_particles())
      for (unsigned int d = 0; d < dim; ++d)
        {
          dem_change += dem_.particles.force[p][d] * (scratch_[p][d] - dem_.particles.velocity[p][d]);
          dem_.particles.velocity[p][d] = scratch_[p][d];
        }
    dem_.velocities_changed();
    dem_.add_external_work(last_velocity_.dem_energy_change);
    ledger_.coupling_dissipation += last_velocity_.dissipated_energy;
    if (force)
      {
        const double fe_after = (*force) * field_.velocity();
        force_dot_velocity_   = fe_after + dem_power + dem_change;
        // The leapfrog term of the corrected velocities (COUPLING.md's
        // 1/2 lambda^T A lambda less this is what the scheme loses).
        ledger_.coupling_dissipation += 0.5 * dt_ * (fe_after - fe_before + dem_change);
      }
  }

  template <int dim>
  void CoupledModel<dim>::constrain_displacements()
  {
    const std::size_t n = dem_.particles.size();
    for (std::size_t p = 0; p < n; ++p)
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
    ledger_.leapfrog_term = -0.5 * dt_ * force_dot_velocity_;
    if (dem_.settings().track_energies)
      {
        const dem::EnergyAccount e = dem_.energy();
        ledger_.dem_kinetic        = e.kinetic;
        ledger_.dem_strain         = e.strain + e.bond_strain;
        ledger_.dem_dissipation    = e.slip + e.dashpot + e.damping + e.bond_breakage;
        ledger_.dem_work           = e.body_work + e.wall_work;
      }
    else
      ledger_.dem_kinetic = dem_.kinetic_energy();
  }

  template <int dim>
  void CoupledModel<dim>::tie()
  {
    if (dt_ == 0)
      throw std::logic_error("coupled model: tie() before setup()");
    constrain_velocities(0, nullptr);
    constrain_displacements();
    force_dot_velocity_ = 0; // (the far field's force is known after a step)
    update_ledger(field_.strain_energy());
  }

  template <int dim>
  void CoupledModel<dim>::step()
  {
    if (dt_ == 0)
      throw std::logic_error("coupled model: step() before setup()");
    const double fe_strain = field_.strain_energy(); // at n
    previous_velocity_     = field_.velocity();
    field_.advance(dt_);
    // The far field's force at n: M (v_{n+1/2} - v_{n-1/2}) / dt (with any
    // damping and dashpots in it).
    force_ = field_.velocity();
    force_ -= previous_velocity_;
    force_.scale(field_.lumped_mass());
    force_ /= dt_;
    constrain_velocities(dt_, &force_);
    update_ledger(fe_strain); // (the DEM's strain energy is that at n, its velocities at n + 1/2)
    dem_.step();
    ++n_steps_;
    if (settings_.displacement_interval > 0 && n_steps_ % settings_.displacement_interval == 0)
      constrain_displacements();
    if (settings_.non_affinity_interval > 0 && n_steps_ % settings_.non_affinity_interval == 0)
      {
        for (std::size_t p = 0; p < dem_.particles.size(); ++p)
          for (unsigned int d = 0; d < dim; ++d)
            scratch_[p][d] = dem_.particles.position[p][d] - reference_[p][d];
        non_affinity_        = coupler_.non_affinity(scratch_, largest_deformation_);
        largest_deformation_ = std::max(largest_deformation_, non_affinity_.largest_deformation);
        if (non_affinity_.largest > largest_non_affinity_.largest)
          largest_non_affinity_ = non_affinity_;
        if (non_affinity_.largest > settings_.non_affinity_warning)
          ++n_non_affine_;
      }
  }

  template class CoupledModel<2>;
  template class CoupledModel<3>;
} // namespace coupling
