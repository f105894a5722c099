#include <coupling/coupled_model.h>
#include <fem/meshes.h>
#include <studies/common/coupled_output.h>
#include <studies/common/lattice.h>
#include <studies/coupled_column/column.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace studies::coupled
{
  using namespace dealii;

  double ColumnSetup::shear_modulus() const { return stiffness * (1 - prestrain); }

  double ColumnSetup::density() const
  {
    return disc_density * M_PI * radius * radius / (4 * radius * radius * (1 - prestrain));
  }

  double ColumnSetup::shear_speed() const { return std::sqrt(shear_modulus() / density()); }

  namespace
  {
    void ground(const ColumnSetup &s, fem::FarField<2> &field)
    {
      fem::box<2>(field.triangulation(), Point<2>(s.width, s.height),
                  {static_cast<unsigned int>(std::lround(s.width / s.cell)),
                   static_cast<unsigned int>(std::lround(s.height / s.cell))});
      const double g = s.shear_modulus();
      field.set_zone(0, fem::Zone{"lattice", 2 * g * 1.25, 0.25, s.density()});
      for (const unsigned int b : {0u, 1u, 2u, 3u})
        field.fix(b, {1});
      const double rock_p = s.rock_speed * std::sqrt(3.0); // Poisson's ratio 0.25
      const auto   input  = s.incident;
      field.add_absorbing_boundary({2, s.rock_density, rock_p, s.rock_speed, [input](const double t) {
                                      return Tensor<1, 2>({input(t), 0.0});
                                    }});
    }
  } // namespace

  ColumnResult run_column(const ColumnSetup &s, MPI_Comm communicator,
                          const std::function<void(double)> &progress)
  {
    if (!s.incident)
      throw std::invalid_argument("coupled column: no incident motion");
    const auto                                 start = std::chrono::steady_clock::now();
    ColumnResult                               r;
    fem::FarField<2>                           field(communicator, 1);
    dem::Simulation<2>                         dem;
    std::unique_ptr<coupling::CoupledModel<2>> model;
    ground(s, field);
    double dt = 0;
    if (s.coupled)
      {
        dem.materials.push_back(lattice_material(s.stiffness, s.disc_density, s.friction));
        add_lattice(dem, dem::Vector<2>(0, s.dem_begin()), dem::Vector<2>(s.width, s.dem_end()), s.radius,
                    s.disc_density, 2 * s.radius, 2 * s.radius * (1 - s.prestrain),
                    dem::fixity::translation(1) | dem::fixity::rotation(0));
        const auto                region = coupling::DemRegion<2>::box(Point<2>(0, s.dem_begin()),
                                                                       Point<2>(s.width, s.dem_end()),
                                                                       {false, false, true, true});
        coupling::CoupledSettings settings;
        settings.subcycles = s.subcycles;
        settings.time_step = s.time_step;
        model              = std::make_unique<coupling::CoupledModel<2>>(
            dem, field, coupling::OverlapBand<2>(region, s.band_elements * s.cell, s.alpha_min), settings);
        print_warnings(model->setup(), communicator, "coupled column");
        r.largest_dead_load = model->hold_current_state();
        model->tie();
        dt            = model->time_step();
        r.subcycles   = model->subcycles();
        r.n_particles = dem.particles.size();
      }
    else
      {
        field.setup();
        field.start_dynamics();
        dt = s.time_step > 0 ? s.time_step : field.stable_time_step(0.8);
      }
    const auto paraview  = model
                               ? CoupledOutput<2>::every(s.paraview_interval, s.paraview_directory, field, dem)
                               : nullptr;
    r.time_step          = dt;
    const auto   surface = field.monitor({Point<2>(0.5 * s.width, s.height)});
    double       t = 0, previous = 0;
    const double report_every = std::max(1.0, s.duration / 20);
    double       next_report  = report_every;
    while (t < s.duration - 0.5 * dt)
      {
        if (model)
          {
            model->step();
            t = model->time();
          }
        else
          {
            field.advance(dt);
            t = field.time();
          }
        const double v = field.velocities(surface)[0][0];
        if (!r.time.empty())
          r.peak_acceleration = std::max(r.peak_acceleration, std::abs(v - previous) / dt);
        r.peak_velocity = std::max(r.peak_velocity, std::abs(v));
        r.time.push_back(t - 0.5 * dt);
        r.surface.push_back(v);
        previous = v;
        if (paraview)
          paraview->write_if_due(field, dem, t, dt);
        if (progress && t >= next_report)
          {
            progress(t);
            next_report += report_every;
          }
      }
    if (model)
      {
        r.non_affinity = model->largest_non_affinity().largest;
      }
    r.wall_clock = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }
} // namespace studies::coupled
