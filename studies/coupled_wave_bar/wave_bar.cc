#include <coupling/coupled_model.h>
#include <fem/meshes.h>
#include <studies/common/coupled_output.h>
#include <studies/common/lattice.h>
#include <studies/coupled_wave_bar/wave_bar.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

namespace studies::coupled
{
  using namespace dealii;

  double WaveBarSetup::density() const
  {
    return disc_density * M_PI * radius * radius / (4 * radius * radius);
  }

  double WaveBarSetup::wave_speed() const { return std::sqrt(stiffness / density()); }

  namespace
  {
    void strip(const WaveBarSetup &s, fem::FarField<2> &field)
    {
      fem::box<2>(field.triangulation(), Point<2>(s.length, s.height),
                  {static_cast<unsigned int>(std::lround(s.length / s.cell)),
                   static_cast<unsigned int>(std::lround(s.height / s.cell))});
      const double mu = s.stiffness / 3; // lambda = mu, lambda + 2 mu = k
      field.set_zone(0, fem::Zone{"lattice", 2 * mu * 1.25, 0.25, s.density()});
      field.fix(2, {1});
      field.fix(3, {1});
      for (const unsigned int b : {0u, 1u})
        if (s.fixed_ends)
          field.fix(b, {0});
        else
          field.add_absorbing_boundary({b, s.density(), s.wave_speed(), std::sqrt(mu / s.density()), {}});
    }

    /// u = e w sqrt(pi/2) (1 - erf((x - c t - x0) / (w sqrt 2))): strain -e g,
    /// velocity c e g, a compression going right (the velocity at -dt/2).
    void start_pulse(const WaveBarSetup &s, fem::FarField<2> &field, const double dt)
    {
      const double c = s.wave_speed();
      field.set_dynamic_state(
          [s](const Point<2> &x) {
            Tensor<1, 2> u;
            if (s.fixed_ends)
              return u;
            u[0] = s.pulse_strain * s.pulse_width * std::sqrt(M_PI / 2) *
                   (1 - std::erf((x[0] - s.pulse_centre) / (s.pulse_width * std::sqrt(2.0))));
            return u;
          },
          [s, c, dt](const Point<2> &x) {
            const double q = (x[0] - s.pulse_centre + c * dt / 2) / s.pulse_width;
            Tensor<1, 2> v;
            v[0] = c * s.pulse_strain * std::exp(-q * q / 2);
            return v;
          });
    }

    /// rho c H int v^2 dt over (from, to].
    double passed_energy(const WaveBarSetup &s, const WaveBarResult &r, const double from, const double to)
    {
      double e = 0;
      for (std::size_t k = 1; k < r.time.size(); ++k)
        if (r.time[k] > from && r.time[k] <= to)
          e += r.back_velocity[k] * r.back_velocity[k] * (r.time[k] - r.time[k - 1]);
      return s.density() * s.wave_speed() * s.height * e;
    }
  } // namespace

  WaveBarResult run_wave_bar(const WaveBarSetup &s, MPI_Comm communicator)
  {
    const auto   start = std::chrono::steady_clock::now();
    const double c     = s.wave_speed();
    const double x0 = s.pulse_centre, back = s.back_probe();
    // Echo arrivals at the back probe: of the first band, the second, the far end.
    const double  first  = (2 * (s.dem_begin - x0) + x0 - back) / c;
    const double  second = (2 * (s.dem_end - x0) + x0 - back) / c;
    const double  far    = (2 * (s.length - x0) + x0 - back) / c;
    WaveBarResult r;
    r.end_time      = s.transits > 0 ? s.transits * s.length / c : 0.5 * (second + far);
    r.peak_exact    = c * s.pulse_strain;
    r.arrival_exact = (s.through_probe() - x0) / c;

    fem::FarField<2>                           field(communicator, 1);
    dem::Simulation<2>                         dem;
    std::unique_ptr<coupling::CoupledModel<2>> model;
    strip(s, field);
    double dt = 0;
    if (s.coupled)
      {
        dem.materials.push_back(lattice_material(s.stiffness, s.disc_density, 0));
        add_lattice(dem, dem::Vector<2>(s.dem_begin, 0), dem::Vector<2>(s.dem_end, s.height), s.radius,
                    s.disc_density, 2 * s.radius * (1 - s.prestrain), 2 * s.radius,
                    dem::fixity::translation(1) | dem::fixity::rotation(0));
        const auto                region = coupling::DemRegion<2>::box(Point<2>(s.dem_begin, 0),
                                                                       Point<2>(s.dem_end, s.height),
                                                                       {true, true, false, false});
        coupling::CoupledSettings settings;
        settings.coupler.min_band_elements = std::min(2.0, s.band_elements);
        // The monitor looks at strains from a tenth of the pulse's on (the
        // Gaussian's front is curved within a cell, and tiny).
        settings.coupler.non_affinity_strain_floor = 0.1 * s.pulse_strain;
        settings.subcycles                         = s.subcycles;
        settings.time_step                         = s.time_step;
        model                                      = std::make_unique<coupling::CoupledModel<2>>(
            dem, field, coupling::OverlapBand<2>(region, s.band_elements * s.cell, s.alpha_min), settings);
        print_warnings(model->setup(), communicator, "coupled wave bar");
        if (s.prestrain > 0)
          model->hold_current_state();
        dt            = model->time_step();
        r.subcycles   = model->subcycles();
        r.n_particles = dem.particles.size();
      }
    else
      {
        field.setup();
        field.start_dynamics();
        // The coupled strip's step: that of the lattice.
        const double m = s.disc_density * M_PI * s.radius * s.radius;
        dt             = s.time_step > 0 ? s.time_step
                                         : 0.8 * std::min(field.stable_time_step(1.0), std::sqrt(m / (2 * s.stiffness)));
      }
    r.time_step = dt;
    start_pulse(s, field, dt);
    if (model)
      model->tie();
    const auto paraview = model
                              ? CoupledOutput<2>::every(s.paraview_interval, s.paraview_directory, field, dem)
                              : nullptr;
    r.initial_energy    = field.kinetic_energy() + field.strain_energy();
    const auto probes   = field.monitor(
          {Point<2>(back, 0.5 * s.height), Point<2>(s.through_probe(), 0.5 * s.height)});
    const double ledger_until  = s.fixed_ends ? r.end_time : (s.length - x0 - 4.5 * s.pulse_width) / c;
    double       first_balance = NAN;
    double       t             = 0;
    while (t < r.end_time - 0.5 * dt)
      {
        if (model)
          {
            model->step();
            t                    = model->time();
            const double balance = model->ledger().balance();
            if (std::isnan(first_balance))
              first_balance = balance;
            if (t < ledger_until)
              r.ledger_drift = std::max(r.ledger_drift, std::abs(balance - first_balance));
            r.displacement_residual.push_back(model->displacement_mismatch());
            r.ledger.push_back(model->ledger());
          }
        else
          {
            field.advance(dt);
            t = field.time();
          }
        const auto v = field.velocities(probes);
        r.time.push_back(t - 0.5 * dt);
        r.back_velocity.push_back(v[0][0]);
        r.through_velocity.push_back(v[1][0]);
        ++r.n_steps;
        if (paraview)
          paraview->write_if_due(field, dem, t, dt);
      }
    const double split = 0.5 * (first + second);
    r.reflected_first  = passed_energy(s, r, 0, split) / r.initial_energy;
    r.reflected_second = passed_energy(s, r, split, r.end_time) / r.initial_energy;
    const auto best    = std::max_element(r.through_velocity.begin(), r.through_velocity.end());
    r.peak             = *best;
    r.arrival          = r.time[best - r.through_velocity.begin()];
    r.ledger_drift /= r.initial_energy;
    if (model)
      {
        r.coupling_dissipation = model->ledger().coupling_dissipation / r.initial_energy;
        r.non_affinity         = model->largest_non_affinity().largest;
        r.timings              = model->timings();
      }
    r.wall_clock = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }

  double probe_difference(const WaveBarResult &a, const WaveBarResult &ref, const bool back)
  {
    const auto at = [&ref](const std::vector<double> &v, const double t) {
      const auto   k = std::upper_bound(ref.time.begin(), ref.time.end(), t) - ref.time.begin();
      const size_t j = std::clamp<std::size_t>(k, 1, ref.time.size() - 1);
      const double w = (t - ref.time[j - 1]) / (ref.time[j] - ref.time[j - 1]);
      return (1 - w) * v[j - 1] + w * v[j];
    };
    double difference = 0, norm = 0;
    for (std::size_t k = 0; k < a.time.size(); ++k)
      {
        const double va = back ? a.back_velocity[k] : a.through_velocity[k];
        const double vb = at(back ? ref.back_velocity : ref.through_velocity, a.time[k]);
        const double vc = at(ref.through_velocity, a.time[k]);
        difference += (va - vb) * (va - vb);
        norm += vc * vc;
      }
    return std::sqrt(difference / norm);
  }
} // namespace studies::coupled
