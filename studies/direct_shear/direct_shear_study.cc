#include <dem/generate/random_packing.h>
#include <dem/io/atomic_file.h>
#include <dem/io/history_writer.h>
#include <dem/io/snapshot_writer.h>
#include <dem/measure/measurement_region.h>
#include <dem/simulation.h>
#include <dem/walls/servo_controller.h>
#include <studies/common/json.h>
#include <studies/common/model_sections.h>
#include <studies/direct_shear/direct_shear_study.h>
#include <studies/run_monitor.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

namespace studies
{
  using dealii::Patterns::Anything;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;

  namespace
  {
    constexpr double max_double = std::numeric_limits<double>::max();
  }

  void declare_direct_shear_study(Deck &deck, const int dim, const std::vector<std::string> &materials)
  {
    declare_model_sections(deck, dim, materials);
    deck.enter("direct shear");
    deck.declare("box width", "61.8e-3", Double(1e-9, max_double), "m",
                 "Inner width of the shear box (textbook: 61.8 mm).");
    deck.declare("specimen height", "20e-3", Double(1e-9, max_double), "m",
                 "Height of the specimen the particle count is computed for (20 mm).");
    deck.declare("generation height", "60e-3", Double(1e-9, max_double), "m",
                 "Height of the box the particles are first generated in without overlap "
                 "(method 2: 60 mm); the top and bottom walls then compress the specimen by "
                 "servo control. The boxes part at half this height.");
    deck.declare("porosity", "0.16", Double(0.01, 0.99), "-",
                 "Porosity of the specimen at the specimen height: sets the particle count "
                 "N = (1 - n) W H / mean(pi r^2).");
    deck.declare("minimum radius", "0.2e-3", Double(1e-12, max_double), "m", "Smallest radius.");
    deck.declare("maximum radius", "0.4e-3", Double(1e-12, max_double), "m",
                 "Largest radius (uniform distribution by number).");
    deck.declare("particle material", "", Anything(), "", "Material of the particles.");
    deck.declare("wall material", "", Anything(), "", "Material of the box walls.");
    deck.declare("seed", "1", Integer(0), "-", "Random seed of the specimen.");
    deck.declare("normal stresses", "100e3, 200e3, 300e3, 400e3", dealii::Patterns::List(Double(0, max_double)), "Pa",
                 "Normal stresses on the lid, one test each, from the same specimen.");
    deck.declare("preparation stress", "10e3", Double(0, max_double), "Pa",
                 "Stress of the top and bottom servos while the specimen is compressed.");
    deck.declare("preparation friction", "0", Double(0, max_double), "-",
                 "Particle friction during preparation (0 gives a dense specimen).");
    deck.declare("shearing friction", "0.5", Double(0, max_double), "-",
                 "Particle friction during consolidation and shearing.");
    deck.declare("shear velocity", "0.05", Double(0, max_double), "m/s",
                 "Velocity of the lower box during shearing (quasi-static: see the inertial "
                 "number in summary.json).");
    deck.declare("shear displacement", "6e-3", Double(0, max_double), "m",
                 "Horizontal displacement of the lower box at the end of shearing.");
    deck.declare("servo gain factor", "0.5", Double(1e-6, 1), "-",
                 "alpha of the PFC servo gain G = alpha A / (k dt).");
    deck.declare("servo maximum velocity", "0.5", Double(1e-12, max_double), "m/s",
                 "Cap of the servo walls' velocity.");
    deck.declare("equilibrium ratio", "1e-4", Double(0, 1), "-",
                 "A preparation or consolidation stage ends when the unbalanced ratio is "
                 "below this and the servos hold their stress within 1 %.");
    deck.declare("maximum stage steps", "2000000", Integer(1), "-",
                 "Cap on the steps of a preparation or consolidation stage.");
    deck.declare("history interval", "200", Integer(1), "steps",
                 "Steps between history rows during shearing.");
    deck.declare("snapshots per test", "5", Integer(0), "-",
                 "Particle snapshots during the shearing of each test.");
    deck.declare("output directory", "results/direct_shear", Anything(), "",
                 "Where results go.");
    deck.declare("progress interval", "5", Double(0, max_double), "s (wall clock)",
                 "Seconds between progress lines; 0: none.");
    deck.declare("plots", "true", dealii::Patterns::Bool(), "",
                 "Draw the figures with scripts/plot_direct_shear.py (python3-matplotlib).");
    deck.leave();
  }

  namespace
  {
    /// The eight walls of the 2D shear box.
    struct ShearBox
    {
      std::size_t lid, bottom, upper_left, upper_right, lower_left, lower_right, upper_wing,
        lower_wing;
      std::vector<std::size_t> lower_box() const { return {bottom, lower_left, lower_right, lower_wing}; }
      std::vector<std::size_t> upper_box() const { return {lid, upper_left, upper_right, upper_wing}; }
    };

    ShearBox add_shear_box(dem::Simulation<2> &sim, const double w, const double h,
                           const double wing, const std::uint16_t material)
    {
      using S         = dem::WallShape<2>::Segment;
      using V         = dem::Vector<2>;
      const double g  = 0.5 * h; // the boxes part here
      const V      c(0.5 * w, g);
      auto         add = [&](const std::string &name, const V &a, const V &b) {
        sim.walls.emplace_back(name, S{a, b}, c, material);
        return sim.walls.size() - 1;
      };
      ShearBox box;
      box.lid         = add("lid", V(-wing, h), V(w + wing, h));
      box.bottom      = add("bottom", V(-wing, 0), V(w + wing, 0));
      box.upper_left  = add("upper left", V(0, g), V(0, 1.5 * h));
      box.upper_right = add("upper right", V(w, g), V(w, 1.5 * h));
      box.lower_left  = add("lower left", V(0, -0.5 * h), V(0, g));
      box.lower_right = add("lower right", V(w, -0.5 * h), V(w, g));
      box.upper_wing  = add("upper wing", V(w, g), V(w + wing, g));
      box.lower_wing  = add("lower wing", V(-wing, g), V(0, g));
      return box;
    }

    /// Run until `done` holds or `max_steps`; returns true if `done` was reached.
    template <int dim, typename Done, typename Each, typename Label>
    bool run_until(dem::Simulation<dim> &sim, const std::size_t max_steps, Done done, Each each,
                   RunMonitor &monitor, Label stage)
    {
      for (std::size_t s = 0; s < max_steps; ++s)
        {
          sim.step();
          each();
          if (done())
            return true;
          if (monitor.due(sim.n_steps()))
            monitor.progress(std::cout, sim.time(), sim.n_steps(), sim.unbalanced_ratio(), stage());
        }
      return false;
    }


    /// Least-squares line y = a + b x.
    std::pair<double, double> fit_line(const std::vector<double> &x, const std::vector<double> &y)
    {
      const double n = static_cast<double>(x.size());
      double       sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (std::size_t k = 0; k < x.size(); ++k)
        {
          sx += x[k];
          sy += y[k];
          sxx += x[k] * x[k];
          sxy += x[k] * y[k];
        }
      const double d = n * sxx - sx * sx;
      if (x.size() < 2 || d == 0)
        return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
      const double b = (n * sxy - sx * sy) / d;
      return {(sy - b * sx) / n, b};
    }

    std::string case_name(const double sigma)
    {
      std::ostringstream s;
      s << "sigma_" << std::setprecision(6) << sigma / 1e3 << "kPa";
      return s.str();
    }
  } // namespace

  template <>
  int run_direct_shear_study<2>(Deck &deck, const std::vector<std::string> &material_names)
  {
    constexpr int                dim = 2;
    dem::SimulationSettings<dim> settings;
    std::vector<dem::Vector<dim>> domain;
    read_simulation_section(deck, settings, domain);
    std::vector<dem::Material> materials;
    const MaterialTable        table = read_material_sections(deck, material_names, materials);

    deck.enter("direct shear");
    const double w = deck.get_double("box width"), h = deck.get_double("specimen height");
    const double hg = deck.get_double("generation height"), porosity = deck.get_double("porosity");
    dem::RadiusDistribution radii;
    radii.minimum = deck.get_double("minimum radius");
    radii.maximum = deck.get_double("maximum radius");
    if (radii.maximum < radii.minimum)
      deck.fail("maximum radius", "a value not below 'minimum radius'");
    if (hg <= h)
      deck.fail("generation height", "a height above the specimen height");
    const std::uint16_t particle_material = table.index(deck, "particle material");
    const std::uint16_t wall_material     = table.index(deck, "wall material");
    const auto   seed          = static_cast<std::uint64_t>(deck.get_integer("seed"));
    const auto   sigmas        = deck.get_numbers("normal stresses");
    const double sigma_prepare = deck.get_double("preparation stress");
    const double mu_prepare    = deck.get_double("preparation friction");
    const double mu_shear      = deck.get_double("shearing friction");
    const double velocity      = deck.get_double("shear velocity");
    const double displacement  = deck.get_double("shear displacement");
    const double alpha         = deck.get_double("servo gain factor");
    const double v_max         = deck.get_double("servo maximum velocity");
    const double ratio         = deck.get_double("equilibrium ratio");
    const auto   max_steps     = static_cast<std::size_t>(deck.get_integer("maximum stage steps"));
    const auto   every         = static_cast<std::size_t>(deck.get_integer("history interval"));
    const auto   n_snapshots   = deck.get_integer("snapshots per test");
    const std::string out      = deck.get("output directory");
    const double progress_every = deck.get_double("progress interval");
    const bool   plots         = deck.get_bool("plots");
    if (sigmas.empty())
      deck.fail("normal stresses", "at least one normal stress");
    deck.leave();

    // ---- specimen (method 2): N discs without overlap in the tall box.
    const double mean_r2 =
      radii.maximum > radii.minimum
        ? (std::pow(radii.maximum, 3) - std::pow(radii.minimum, 3)) /
            (3 * (radii.maximum - radii.minimum))
        : radii.minimum * radii.minimum;
    const auto n = static_cast<std::size_t>(std::llround((1 - porosity) * w * h / (dem::pi * mean_r2)));
    materials[particle_material].friction = mu_prepare;
    dem::Simulation<dim> prep(settings);
    prep.materials    = materials;
    const ShearBox box = add_shear_box(prep, w, hg, displacement + 4 * radii.maximum, wall_material);
    std::vector<dem::PlacedParticle<dim>> placed;
    try
      {
        placed = dem::place_without_overlap<dim>(n, radii, dem::Vector<dim>(0, 0),
                                                 dem::Vector<dim>(w, hg), seed);
      }
    catch (const std::exception &e)
      {
        throw DeckError("bad deck " + deck.file() + ", section 'direct shear': " + e.what() +
                        " (raise 'generation height' or 'porosity')");
      }
    std::uint64_t id = 1;
    for (const auto &p : placed)
      prep.particles.add(p.centre, p.radius, materials[particle_material].density,
                         particle_material, id++);
    set_domain(prep, domain);
    try
      {
        prep.initialize();
      }
    catch (const std::invalid_argument &e)
      {
        throw DeckError("bad deck " + deck.file() + ": " + e.what());
      }
    std::cout << "demfem direct shear, 2D: " << n << " discs (porosity " << porosity << " at "
              << h * 1e3 << " mm), box " << w * 1e3 << " mm wide, time step " << prep.time_step()
              << " s\n";

    auto area = [w](const dem::Simulation<dim> &) { return w; };
    dem::ServoController<dim> lid_servo({box.lid}, dem::Vector<dim>(0, -1), area, sigma_prepare,
                                        v_max, alpha);
    dem::ServoController<dim> bottom_servo({box.bottom}, dem::Vector<dim>(0, 1), area,
                                           sigma_prepare, v_max, alpha);
    prep.add_hook(dem::HookPoint::end_of_step, [&](dem::Simulation<dim> &s) {
      lid_servo.update(s);
      bottom_servo.update(s);
    });
    RunLimits  no_limits;
    RunMonitor monitor(no_limits, progress_every);
    auto settled = [&](const dem::Simulation<dim> &s, const dem::ServoController<dim> &servo) {
      return s.unbalanced_ratio() < ratio && servo.relative_error() < 0.01;
    };
    const bool prepared = run_until(
      prep, max_steps,
      [&] { return settled(prep, lid_servo) && bottom_servo.relative_error() < 0.01; }, [] {}, monitor,
      [&] {
        std::ostringstream s;
        s << "preparation | lid " << lid_servo.measured_stress() / 1e3 << " kPa, bottom "
          << bottom_servo.measured_stress() / 1e3 << " kPa, target " << sigma_prepare / 1e3
          << " kPa";
        return s.str();
      });
    auto height = [&](const dem::Simulation<dim> &s) {
      return std::get<dem::WallShape<2>::Segment>(s.walls[box.lid].shape).a[1] -
             std::get<dem::WallShape<2>::Segment>(s.walls[box.bottom].shape).a[1];
    };
    double solid = 0;
    for (const double r : prep.particles.radius)
      solid += dem::pi * r * r;
    const double prepared_height   = height(prep);
    const double prepared_porosity = 1 - solid / (w * prepared_height);
    std::cout << "specimen prepared" << (prepared ? "" : " (stage cap reached)") << ": height "
              << prepared_height * 1e3 << " mm, porosity " << prepared_porosity
              << ", coordination number " << prep.coordination_number() << "\n";
    {
      dem::io::SnapshotWriter<dim> specimen(out, "specimen");
      specimen.write(prep.particles, prep.time(), prep.n_steps());
      // Gradation: mass fraction finer than each diameter (discs: mass ~ r^2).
      std::vector<double> r = prep.particles.radius;
      std::sort(r.begin(), r.end());
      std::ostringstream g;
      g << "# specimen gradation: mass fraction of particles with a smaller diameter\n"
        << "diameter [m],passing [-]\n";
      double cumulative = 0;
      for (const double x : r)
        {
          cumulative += dem::pi * x * x;
          g << std::setprecision(10) << 2 * x << "," << cumulative / solid << "\n";
        }
      dem::io::write_file_atomically(out + "/gradation.csv", g.str());
    }

    // ---- one test per normal stress, each from the prepared specimen.
    struct Result
    {
      double sigma, peak, residual, peak_displacement, max_servo_error, inertial_number;
      double region_stress_after_consolidation;
      std::string status;
    };
    std::vector<Result> results;
    int                 exit_code = 0;
    for (const double sigma : sigmas)
      {
        const std::string name = case_name(sigma);
        const std::string dir  = out + "/" + name;
        materials[particle_material].friction = mu_shear;
        dem::Simulation<dim> sim(prep.settings());
        sim.materials = materials;
        sim.particles = prep.particles;
        sim.walls     = prep.walls;
        for (std::size_t i = 0; i < sim.particles.size(); ++i)
          {
            sim.particles.velocity[i].setZero();
            sim.particles.spin[i].setZero();
          }
        for (auto &wall : sim.walls)
          wall.velocity.setZero();
        sim.initialize();
        dem::ServoController<dim> servo({box.lid}, dem::Vector<dim>(0, -1), area, sigma, v_max, alpha);
        sim.add_hook(dem::HookPoint::end_of_step, [&](dem::Simulation<dim> &s) { servo.update(s); });

        std::cout << name << ": consolidation\n";
        Result r{sigma, 0, 0, 0, 0, 0, 0, "completed"};
        // A measurement circle in the middle of the specimen, 0.4 of its height.
        auto region = [&] {
          const double y_lid = std::get<dem::WallShape<2>::Segment>(sim.walls[box.lid].shape).a[1];
          const double hh    = height(sim);
          return dem::MeasurementRegion<dim>("centre", dem::Vector<dim>(0.5 * w, y_lid - 0.5 * hh),
                                             0.4 * hh);
        };
        try
          {
            auto label = [&](const std::string &stage) {
              return [&, stage] {
                std::ostringstream s;
                s << name << " " << stage << " | lid " << servo.measured_stress() / 1e3 << " kPa";
                return s.str();
              };
            };
            if (!run_until(sim, max_steps, [&] { return settled(sim, servo); }, [] {}, monitor,
                           label("consolidation")))
              r.status = "consolidation did not reach equilibrium within the step cap";
            r.region_stress_after_consolidation = region().measure(sim).stress(1, 1);

            // Shearing: the lower box moves at the shear velocity.
            for (const auto wall : box.lower_box())
              sim.walls[wall].velocity = dem::Vector<dim>(velocity, 0);
            const double x0 = sim.walls[box.bottom].displacement[0];
            const double y0 = sim.walls[box.lid].displacement[1];
            dem::io::HistoryWriter history(
              dir + "/history.csv",
              {{"time", "s"},
               {"shear displacement", "m"},
               {"vertical displacement", "m"},
               {"normal stress", "Pa"},
               {"shear stress", "Pa"},
               {"stress ratio", "-"},
               {"porosity", "-"},
               {"coordination number", "-"},
               {"unbalanced ratio", "-"},
               {"circle normal stress", "Pa"},
               {"circle shear stress", "Pa"},
               {"circle porosity", "-"},
               {"circle coordination number", "-"}},
              {"demfem direct shear test, 2D, normal stress " + json_number(sigma) + " Pa",
               "vertical displacement of the lid: compression positive, dilation negative",
               "shear stress: horizontal load of the particles on the upper box / box width",
               "circle: measurement circle at the centre of the specimen, radius 0.4 of its "
               "height; stresses compression positive",
               "2D: discs of unit thickness"});
            dem::io::SnapshotWriter<dim> snapshots(dir);
            snapshots.write(sim.particles, sim.time(), sim.n_steps());
            const double snapshot_step =
              n_snapshots > 0 ? displacement / static_cast<double>(n_snapshots) : max_double;
            double next_snapshot = snapshot_step;
            std::vector<double> dx_series, tau_series;
            auto shear_stress = [&] {
              double f = 0;
              for (const auto wall : box.upper_box())
                f += sim.walls[wall].force[0];
              return f / w;
            };
            auto record = [&] {
              const double dx  = sim.walls[box.bottom].displacement[0] - x0;
              const double dy  = -(sim.walls[box.lid].displacement[1] - y0);
              const double tau = shear_stress();
              const double hh  = height(sim);
              const auto   m   = region().measure(sim);
              history.add_row({sim.time(), dx, dy, servo.measured_stress(), tau,
                               tau / std::max(servo.measured_stress(), 1e-300),
                               1 - solid / (w * hh), sim.coordination_number(),
                               sim.unbalanced_ratio(), m.stress(1, 1), m.stress(0, 1), m.porosity,
                               m.coordination_number});
              dx_series.push_back(dx);
              tau_series.push_back(tau);
              if (dx > 0.05 * displacement)
                r.max_servo_error = std::max(r.max_servo_error, servo.relative_error());
            };
            std::cout << name << ": shearing\n";
            record();
            run_until(
              sim, std::numeric_limits<std::size_t>::max(),
              [&] { return sim.walls[box.bottom].displacement[0] - x0 >= displacement; },
              [&] {
                if (sim.n_steps() % every == 0)
                  record();
                if (sim.walls[box.bottom].displacement[0] - x0 >= next_snapshot)
                  {
                    snapshots.write(sim.particles, sim.time(), sim.n_steps());
                    next_snapshot += snapshot_step;
                  }
              },
              monitor, label("shearing"));
            record();
            history.flush();
            // Peak, and residual as the mean over the last 10 % of the displacement.
            const auto peak = std::max_element(tau_series.begin(), tau_series.end());
            r.peak              = *peak;
            r.peak_displacement = dx_series[peak - tau_series.begin()];
            double sum = 0, count = 0;
            for (std::size_t k = 0; k < dx_series.size(); ++k)
              if (dx_series[k] >= 0.9 * displacement)
                {
                  sum += tau_series[k];
                  count += 1;
                }
            r.residual = count > 0 ? sum / count : tau_series.back();
            // Inertial number I = gamma_dot d sqrt(rho / sigma), gamma_dot = v / h.
            const double d_mean = radii.minimum + radii.maximum;
            r.inertial_number   = velocity / height(sim) * d_mean *
                                std::sqrt(materials[particle_material].density / std::max(sigma, 1e-300));
          }
        catch (const dem::DivergenceError &e)
          {
            r.status  = std::string("diverged: ") + e.what();
            exit_code = 2;
            std::cerr << "demfem: " << e.what() << "\n";
          }
        std::cout << name << ": peak shear stress " << r.peak / 1e3 << " kPa, residual "
                  << r.residual / 1e3 << " kPa\n";
        results.push_back(r);
      }

    // ---- summary: peaks, residuals, Mohr-Coulomb fits.
    std::vector<double> s, peaks, residuals;
    for (const auto &r : results)
      {
        s.push_back(r.sigma);
        peaks.push_back(r.peak);
        residuals.push_back(r.residual);
      }
    const auto peak_fit     = fit_line(s, peaks);
    const auto residual_fit = fit_line(s, residuals);
    const double deg        = 180.0 / dem::pi;
    std::ostringstream json;
    json << "{\n  \"study\": \"direct shear\",\n  \"dimension\": 2,\n"
         << "  \"particles\": " << n << ",\n"
         << "  \"specimen height [m]\": " << json_number(prepared_height) << ",\n"
         << "  \"specimen porosity\": " << json_number(prepared_porosity) << ",\n"
         << "  \"specimen prepared to equilibrium\": " << (prepared ? "true" : "false") << ",\n"
         << "  \"time step [s]\": " << json_number(prep.time_step()) << ",\n"
         << "  \"peak friction angle [deg]\": " << json_number(std::atan(peak_fit.second) * deg) << ",\n"
         << "  \"peak cohesion [Pa]\": " << json_number(peak_fit.first) << ",\n"
         << "  \"residual friction angle [deg]\": " << json_number(std::atan(residual_fit.second) * deg) << ",\n"
         << "  \"residual cohesion [Pa]\": " << json_number(residual_fit.first) << ",\n"
         << "  \"wall clock [s]\": " << json_number(monitor.elapsed()) << ",\n"
         << "  \"tests\": [\n";
    for (std::size_t k = 0; k < results.size(); ++k)
      {
        const auto &r = results[k];
        json << "    {\"normal stress [Pa]\": " << json_number(r.sigma)
             << ", \"peak shear stress [Pa]\": " << json_number(r.peak)
             << ", \"shear displacement at peak [m]\": " << json_number(r.peak_displacement)
             << ", \"residual shear stress [Pa]\": " << json_number(r.residual)
             << ", \"largest servo error during shearing\": " << json_number(r.max_servo_error)
             << ", \"inertial number\": " << json_number(r.inertial_number)
             << ", \"circle normal stress after consolidation [Pa]\": "
             << json_number(r.region_stress_after_consolidation)
             << ", \"history\": " << std::quoted(case_name(r.sigma) + "/history.csv")
             << ", \"status\": " << std::quoted(r.status) << "}"
             << (k + 1 < results.size() ? "," : "") << "\n";
      }
    json << "  ]\n}\n";
    dem::io::write_file_atomically(out + "/summary.json", json.str());
    std::cout << "peak friction angle " << std::atan(peak_fit.second) * deg << " deg, cohesion "
              << peak_fit.first / 1e3 << " kPa; residual " << std::atan(residual_fit.second) * deg
              << " deg, " << residual_fit.first / 1e3 << " kPa; " << monitor.elapsed()
              << " s wall clock\nresults in " << out << "/\n";

    if (plots)
      {
        // Debian's interpreter, where python3-matplotlib lives, even if another
        // python3 comes first on the PATH.
        const std::string python  = std::ifstream("/usr/bin/python3").good() ? "/usr/bin/python3" : "python3";
        const std::string command = python + " '" DEMFEM_SOURCE_DIR "/scripts/plot_direct_shear.py' '" + out + "'";
        if (std::system(command.c_str()) != 0)
          std::cerr << "demfem: the figures could not be drawn (needs python3-matplotlib): "
                    << command << "\n";
      }
    return exit_code;
  }

  template <>
  int run_direct_shear_study<3>(Deck &deck, const std::vector<std::string> &)
  {
    throw DeckError("bad deck " + deck.file() +
                    ", top level, key 'dimension': expected 2 for the direct shear study (the "
                    "3D cylindrical box is not available yet), got '3'");
  }
} // namespace studies
