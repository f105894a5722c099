// An embankment on layered ground under seismic input (plane strain, the far
// field alone): vertically incident waves through a compliant base (an
// outcrop or incident record, or a pulse), free-field columns on both sides,
// Rayleigh damping; the horizontal motion of the crest, the faces, the toe
// and the free field, with their amplification against frequency and the
// closed-form transfer function of the layered ground.
#include <dem/io/atomic_file.h>
#include <fem/closed_forms.h>
#include <fem/far_field.h>
#include <fem/meshes.h>
#include <studies/common/json.h>
#include <studies/common/plot_script.h>
#include <studies/common/progress.h>
#include <studies/deck/deck.h>
#include <studies/far_field/far_field_common.h>
#include <studies/far_field/far_field_study.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace studies::far_field
{
  using namespace dealii;
  using Patterns::Double;

  void declare_embankment(Deck &deck)
  {
    deck.declare("layer thicknesses", "10, 20", Patterns::List(Double(1e-6, max_double)), "m",
                 "Thicknesses of the foundation's horizontal layers, from the surface down.");
    deck.declare("layer shear wave speeds", "150, 300", Patterns::List(Double(1e-6, max_double)), "m/s",
                 "Shear wave speed Vs of each layer.");
    deck.declare("layer densities", "1800, 2000", Patterns::List(Double(1e-6, max_double)), "kg/m^3",
                 "Density of each layer.");
    deck.declare("layer poisson's ratios", "0.3, 0.3", Patterns::List(Double(0, 0.4999)), "-",
                 "Poisson's ratio of each layer.");
    deck.declare("height", "8", Double(0, max_double), "m",
                 "Height of the embankment (0: level ground only).");
    deck.declare("crest width", "10", Double(1e-6, max_double), "m", "Width of the embankment's crest.");
    deck.declare("side slope", "2", Double(0, max_double), "-",
                 "Horizontal run of each face per unit height (2: a 2H:1V face).");
    deck.declare("embankment shear wave speed", "200", Double(1e-6, max_double), "m/s", "Vs of the fill.");
    deck.declare("embankment density", "1900", Double(1e-6, max_double), "kg/m^3", "Density of the fill.");
    deck.declare("embankment poisson's ratio", "0.3", Double(0, 0.4999), "-", "Poisson's ratio of the fill.");
    deck.declare("model half width", "100", Double(1e-6, max_double), "m",
                 "The model reaches from -this to +this about the embankment's axis; free-field "
                 "columns stand beyond.");
    deck.declare("damping ratio", "0.02", Double(0, 0.5), "-",
                 "Rayleigh damping ratio of all zones, matched at the first resonance of the layered "
                 "ground and at five times it.");
    declare_rock(deck, "800");
    declare_input_motion(deck);
    deck.declare("duration", "8", Double(1e-6, max_double), "s", "Simulated time.");
    deck.declare("maximum frequency", "10", Double(1e-3, max_double), "Hz",
                 "Highest frequency to carry: cells of at most Vs / (5 f) (Q2 elements).");
    deck.declare("field outputs", "10", Patterns::Integer(0, 10000), "-",
                 "Number of field files (.pvtu) written over the run, evenly spaced.");
    declare_output(deck, "embankment");
  }

  namespace
  {
    /// A list entry with one number per layer.
    std::vector<double> per_layer(Deck &deck, const std::string &key, std::size_t n)
    {
      const std::vector<double> v = deck.get_numbers(key);
      if (v.size() != n)
        deck.fail(key, std::to_string(n) + " values, one per layer (as 'layer thicknesses')");
      return v;
    }

    /// A monitored point of the surface.
    struct Monitor
    {
      std::string         name;
      Point<2>            at;
      std::vector<double> velocity; // horizontal, per step
      double              peak_acceleration = 0;
    };
  } // namespace

  int run_embankment(Deck &deck)
  {
    const auto                start = std::chrono::steady_clock::now();
    const std::vector<double> thick = deck.get_numbers("layer thicknesses");
    const std::size_t         nl    = thick.size();
    if (nl == 0)
      deck.fail("layer thicknesses", "at least one layer");
    const std::vector<double> vs       = per_layer(deck, "layer shear wave speeds", nl);
    const std::vector<double> rho      = per_layer(deck, "layer densities", nl);
    const std::vector<double> nu       = per_layer(deck, "layer poisson's ratios", nl);
    const double              height   = deck.get_double("height");
    const double              crest    = deck.get_double("crest width");
    const double              run      = deck.get_double("side slope") * height;
    const double              half     = deck.get_double("model half width");
    const double              xi       = deck.get_double("damping ratio");
    const double              vr       = deck.get_double("rock shear wave speed");
    const double              rho_r    = deck.get_double("rock density");
    const double              duration = deck.get_double("duration");
    const double              f_max    = deck.get_double("maximum frequency");
    const auto                n_fields = static_cast<unsigned int>(deck.get_integer("field outputs"));
    const double              base     = crest / 2 + run;
    if (height > 0 && !(half > base + 2 * thick[0]))
      deck.fail("model half width", "more than the embankment's half base plus two top-layer thicknesses (" +
                                        std::to_string(base + 2 * thick[0]) + " m)");
    auto zone_of = [](const std::string &name, double v, double r, double n) {
      return fem::Zone{name, 2 * r * v * v * (1 + n), n, r};
    };
    std::vector<fem::Zone> zones;
    for (std::size_t l = 0; l < nl; ++l)
      zones.push_back(zone_of("layer " + std::to_string(l + 1), vs[l], rho[l], nu[l]));
    const fem::Zone   fill  = zone_of("embankment", deck.get_double("embankment shear wave speed"),
                                      deck.get_double("embankment density"),
                                      deck.get_double("embankment poisson's ratio"));
    const InputMotion input = read_input_motion(deck);
    const bool        plots = deck.get_bool("plots");
    const std::string out   = output_folder(deck);

    // The layered ground's transfer function and its first resonance.
    std::vector<fem::closed_form::Layer> layers;
    double                               depth = 0, slowest = fill.s_wave_speed();
    for (std::size_t l = 0; l < nl; ++l)
      {
        layers.push_back({thick[l], vs[l], rho[l], xi});
        depth += thick[l];
        slowest = std::min(slowest, vs[l]);
      }
    double travel = 0;
    for (std::size_t l = 0; l < nl; ++l)
      travel += thick[l] / vs[l];
    const double f_estimate = 1 / (4 * travel); // quarter-wavelength estimate
    double       f1 = f_estimate, a1 = 0;
    for (double f = 0.3 * f_estimate; f < 2 * f_estimate; f += 0.001 * f_estimate)
      {
        const double a = std::abs(fem::closed_form::layers_on_half_space(f, layers, vr, rho_r));
        if (a > a1)
          a1 = a, f1 = f;
      }
    const double cell     = slowest / (5 * f_max);
    const double rock_p   = vr * std::sqrt(2 * (1 - 0.25) / (1 - 2 * 0.25));
    auto         incident = [&](double t) { return Tensor<1, 2>({input.incident(t), 0.0}); };
    const double wa = 2 * M_PI * f1, wb = 5 * wa;
    const double alpha = 2 * xi * wa * wb / (wa + wb), beta = 2 * xi / (wa + wb);

    // The free-field column (one cell wide, on this rank alone) and the model.
    auto column = std::make_shared<fem::FarField<2>>(MPI_COMM_SELF, 2);
    fem::layered_ground(column->triangulation(), cell / 2, thick, cell);
    for (std::size_t l = 0; l < nl; ++l)
      column->set_zone(types::material_id(l), zones[l]);
    column->fix(0, {1});
    column->fix(1, {1});
    column->add_absorbing_boundary({2, rho_r, rock_p, vr, incident});
    if (xi > 0)
      column->set_rayleigh_damping(alpha, beta);
    column->setup();
    column->start_dynamics();

    fem::FarField<2> field(MPI_COMM_WORLD, 2);
    fem::layered_ground(field.triangulation(), half, thick, cell, height, crest, run);
    for (std::size_t l = 0; l < nl; ++l)
      field.set_zone(types::material_id(l), zones[l]);
    field.set_zone(types::material_id(nl), fill);
    field.add_absorbing_boundary({2, rho_r, rock_p, vr, incident});
    field.add_free_field(0, 0, 0, 0, column);
    field.add_free_field(1, 0, 0, 0, column);
    if (xi > 0)
      field.set_rayleigh_damping(alpha, beta);
    field.setup();
    field.start_dynamics();
    const double dt = std::min(field.stable_time_step(), column->stable_time_step());
    if (root())
      std::cout << "embankment: " << field.n_dofs() << " dofs, cells of " << cell << " m, time step " << dt
                << " s; layered ground resonates at " << f1 << " Hz (closed form)\n"
                << std::flush;

    std::vector<Monitor> monitors;
    if (height > 0)
      {
        monitors.push_back({"crest", Point<2>(0, height), {}, 0});
        monitors.push_back({"mid-face", Point<2>(crest / 2 + run / 2, height / 2), {}, 0});
        monitors.push_back({"toe", Point<2>(base, 0), {}, 0});
      }
    monitors.push_back({"model side", Point<2>(half - cell / 2, 0), {}, 0});
    Monitor column_top{"column", Point<2>(0, 0), {}, 0};

    std::ostringstream history;
    history << "# demfem embankment: horizontal surface motion (velocity [m/s], acceleration [m/s^2])\n"
            << "time [s],incident velocity [m/s]";
    for (const auto &m : monitors)
      history << "," << m.name << " velocity [m/s]," << m.name << " acceleration [m/s^2]";
    history << ",column velocity [m/s],column acceleration [m/s^2]\n";
    std::vector<double>                         times;
    std::vector<std::pair<double, std::string>> fields;
    const double field_every = n_fields > 0 ? duration / n_fields : 2 * duration;
    double       next_field = 0, last_report = 0;
    StageClock   clock;
    unsigned int counter = 0;
    auto         record  = [&](Monitor &m, double v) {
      if (!m.velocity.empty())
        m.peak_acceleration = std::max(m.peak_acceleration, std::abs(v - m.velocity.back()) / dt);
      m.velocity.push_back(v);
    };
    // The monitored points are found once; every step reads their velocity.
    std::vector<Point<2>> at;
    for (const auto &m : monitors)
      at.push_back(m.at);
    const auto in_field = field.monitor(at), in_column = column->monitor({column_top.at});
    while (field.time() < duration)
      {
        field.advance(dt); // advances the column too
        const double t = field.time() - dt / 2;
        times.push_back(t);
        const auto v = field.velocities(in_field);
        for (std::size_t k = 0; k < monitors.size(); ++k)
          record(monitors[k], v[k][0]);
        record(column_top, column->velocities(in_column)[0][0]);
        const std::size_t k = times.size() - 1;
        if (k % 10 == 0)
          {
            history << t << "," << input.incident(t);
            for (const auto &m : monitors)
              history << "," << m.velocity[k] << ","
                      << (k > 0 ? (m.velocity[k] - m.velocity[k - 1]) / dt : 0.0);
            history << "," << column_top.velocity[k] << ","
                    << (k > 0 ? (column_top.velocity[k] - column_top.velocity[k - 1]) / dt : 0.0) << "\n";
          }
        if (n_fields > 0 && field.time() >= next_field)
          {
            fields.emplace_back(field.time(), field.write_fields(out, "fields", counter++));
            next_field += field_every;
          }
        if (root() && seconds_since(start) - last_report > 10)
          {
            last_report = seconds_since(start);
            std::cout << "embankment: t = " << t << " of " << duration << " s (" << last_report << " s | "
                      << clock.report({"shaking", t / duration, -1, 0, t}) << ")\n"
                      << std::flush;
          }
      }

    // Amplification against frequency, and the first peaks (below 2 f1).
    std::ostringstream spectrum;
    spectrum << "# demfem embankment: surface / incident horizontal motion against frequency\nfrequency [Hz]";
    for (const auto &m : monitors)
      spectrum << "," << m.name << " [-]";
    spectrum << ",column [-],closed-form layered ground [-]\n";
    std::vector<double> peak(monitors.size(), 0), peak_f(monitors.size(), 0);
    double              col_peak = 0, col_f = 0;
    for (double f = 0.05 * f1; f <= std::min(f_max, 8 * f1); f += 0.005 * f1)
      {
        spectrum << f;
        for (std::size_t k = 0; k < monitors.size(); ++k)
          {
            const double a = input.amplification(times, monitors[k].velocity, f);
            spectrum << "," << a;
            if (f < 2 * f1 && a > peak[k])
              peak[k] = a, peak_f[k] = f;
          }
        const double a = input.amplification(times, column_top.velocity, f);
        if (f < 2 * f1 && a > col_peak)
          col_peak = a, col_f = f;
        spectrum << "," << a << "," << std::abs(fem::closed_form::layers_on_half_space(f, layers, vr, rho_r))
                 << "\n";
      }
    if (root())
      {
        dem::io::write_file_atomically(out + "/history.csv", history.str());
        dem::io::write_file_atomically(out + "/amplification.csv", spectrum.str());
        std::ostringstream json;
        json << "{\n  \"study\": \"embankment\",\n  \"model\": \"fe\",\n  \"dimension\": 2,\n"
             << "  \"height [m]\": " << json_number(height) << ",\n"
             << "  \"crest width [m]\": " << json_number(crest) << ",\n"
             << "  \"foundation depth [m]\": " << json_number(depth) << ",\n"
             << "  \"layers\": " << nl << ",\n"
             << "  \"damping ratio\": " << json_number(xi) << ",\n"
             << "  \"closed-form first resonance [Hz]\": " << json_number(f1) << ",\n"
             << "  \"closed-form first peak amplification\": " << json_number(a1) << ",\n"
             << "  \"free-field first resonance [Hz]\": " << json_number(col_f) << ",\n"
             << "  \"free-field first peak amplification\": " << json_number(col_peak) << ",\n"
             << "  \"free-field peak acceleration [m/s^2]\": " << json_number(column_top.peak_acceleration)
             << ",\n";
        for (std::size_t k = 0; k < monitors.size(); ++k)
          json << "  " << json_string(monitors[k].name + " peak acceleration [m/s^2]") << ": "
               << json_number(monitors[k].peak_acceleration) << ",\n"
               << "  " << json_string(monitors[k].name + " first peak amplification") << ": "
               << json_number(peak[k]) << ",\n"
               << "  " << json_string(monitors[k].name + " first resonance [Hz]") << ": "
               << json_number(peak_f[k]) << ",\n";
        json << "  \"time step [s]\": " << json_number(dt)
             << ",\n  \"degrees of freedom\": " << field.n_dofs()
             << ",\n  \"fields\": \"fields.pvd\",\n  \"history\": \"history.csv\",\n"
             << "  \"amplification\": \"amplification.csv\",\n"
             << "  \"wall clock [s]\": " << json_number(seconds_since(start)) << "\n}\n";
        dem::io::write_file_atomically(out + "/summary.json", json.str());
        std::cout << "embankment: free field resonates at " << col_f << " Hz with " << col_peak
                  << " (closed form " << f1 << " Hz, " << a1 << ")";
        for (std::size_t k = 0; k < monitors.size(); ++k)
          std::cout << "; " << monitors[k].name << " peak acceleration " << monitors[k].peak_acceleration;
        std::cout << " m/s^2\nresults in " << out << "/\n";
      }
    write_pvd(out, fields);
    if (plots && root())
      run_plot_script("plot_far_field.py", {out});
    return 0;
  }
} // namespace studies::far_field
