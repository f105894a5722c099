#include <dem/io/atomic_file.h>
#include <dem/walls/ground_motion.h>
#include <fem/closed_forms.h>
#include <studies/common/json.h>
#include <studies/common/lattice.h>
#include <studies/common/plot_script.h>
#include <studies/common/progress.h>
#include <studies/coupled_column/column.h>
#include <studies/coupled_column/coupled_column_study.h>
#include <studies/far_field/far_field_common.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

namespace studies::coupled
{
  using dealii::Patterns::Double;
  using far_field::max_double;

  void declare_column_study(Deck &deck)
  {
    declare_lattice(deck,
                    "Normal and shear stiffness k of a contact: the lattice's shear modulus (the far field "
                    "gets the same, Poisson's ratio 0.25).");
    deck.declare("friction", "1", Double(0, max_double), "-",
                 "Friction coefficient of the contacts (high enough that they do not slip).");
    deck.declare("prestrain", "2e-3", Double(0, 0.1), "-",
                 "Vertical prestrain of the lattice (held by dead loads): its contacts' normal force, "
                 "against which friction holds the shear.");
    deck.declare("column height", "3", Double(1e-9, max_double), "m",
                 "Height H of the column (its middle third is the DEM zone).");
    deck.declare("column width", "0.2", Double(1e-9, max_double), "m",
                 "Width of the column (a whole number of elements and of disc diameters).");
    deck.declare("rock shear wave speed", "109.6", Double(1e-9, max_double), "m/s",
                 "Shear wave speed of the elastic rock under the column (the compliant base).");
    deck.declare("rock density", "2497", Double(1e-9, max_double), "kg/m^3", "Density of the rock.");
    deck.declare("band width", "2", Double(0.5, 100), "elements", "Width of the overlap bands.");
    deck.declare("alpha min", "0.05", Double(1e-6, 0.49), "-", "Clamp of the bands' weight.");
    deck.declare("subcycles", "0", dealii::Patterns::Integer(0, 4096), "-",
                 "DEM steps per far-field step (0: as many as the two stable steps' ratio asks).");
    deck.declare("pulse width", "0.05", Double(1e-6, max_double), "s",
                 "Width w of the incident Gaussian velocity pulse v exp(-((t - 6 w) / w)^2).");
    deck.declare("pulse peak velocity", "1e-4", Double(1e-12, max_double), "m/s",
                 "Its peak (small: the lattice stays linear).");
    deck.declare("pulse duration", "6", Double(1e-6, max_double), "s",
                 "Simulated time of the pulse runs (long enough for the column to ring down).");
    deck.declare("record", "true", dealii::Patterns::Bool(), "", "Also run the record.");
    deck.declare("record file", "../data/ground_motions/elcentro_1940_ns.csv", dealii::Patterns::Anything(),
                 "",
                 "CSV acceleration record (time, acceleration), relative to the deck; the motion of rock "
                 "outcrop (twice the incident wave).");
    deck.declare("record unit", "g", dealii::Patterns::Selection("g|m/s^2"), "",
                 "Unit of the record's accelerations.");
    deck.declare("record peak acceleration", "0.01", Double(1e-12, max_double), "m/s^2",
                 "The record scaled to this peak (baseline corrected).");
    deck.declare("record duration", "0", Double(0, max_double), "s",
                 "Simulated time of the record runs (0: the record and 2 s more).");
    deck.declare("paraview interval", "0.1", Double(0, max_double), "s",
                 "ParaView output of both sides of the coupled pulse run (the far field's fields and the "
                 "particles, one time series: paraview/coupled.pvd) every this many seconds; 0: none.");
    far_field::declare_output(deck, "coupled column");
  }

  namespace
  {
    ColumnSetup read_setup(Deck &deck)
    {
      ColumnSetup s;
      read_lattice(deck, s);
      s.friction      = deck.get_double("friction");
      s.prestrain     = deck.get_double("prestrain");
      s.height        = deck.get_double("column height");
      s.width         = deck.get_double("column width");
      s.rock_speed    = deck.get_double("rock shear wave speed");
      s.rock_density  = deck.get_double("rock density");
      s.band_elements = deck.get_double("band width");
      s.alpha_min     = deck.get_double("alpha min");
      s.subcycles     = static_cast<unsigned int>(deck.get_integer("subcycles"));
      require_cells_and_discs(deck, "column width", s.width, s);
      if (!whole_multiple(s.height, 3 * s.cell))
        deck.fail("column height", "a whole number of elements in each third");
      if (!(s.height / 3 >= 2 * (s.band_elements + 1) * s.cell))
        deck.fail("band width", "two bands and two more elements within the DEM zone (the middle third)");
      return s;
    }

    /// What one input gives: the coupled and the all-FE column.
    struct Pair
    {
      ColumnResult coupled, whole;
    };

    Pair run_pair(ColumnSetup s, const std::string &what, const std::chrono::steady_clock::time_point start)
    {
      StageClock clock;
      const auto progress = [&](const double t) {
        if (far_field::root())
          std::cout << "coupled column: " << what << ", t = " << t << " of " << s.duration << " s ("
                    << far_field::seconds_since(start) << " s | "
                    << clock.report({"coupled column: " + what, t / s.duration, -1, 0, t}) << ")\n"
                    << std::flush;
      };
      Pair p;
      p.coupled   = run_column(s, MPI_COMM_WORLD, progress);
      s.coupled   = false;
      s.time_step = p.coupled.time_step;
      p.whole     = run_column(s, MPI_COMM_WORLD);
      return p;
    }

    /// The first resonance (below twice the closed form's) and its amplification.
    std::pair<double, double> first_peak(const std::function<double(double)> &a, const double f1)
    {
      std::pair<double, double> best{0, 0};
      for (double f = 0.3 * f1; f < 2 * f1; f += 0.002 * f1)
        {
          const double v = a(f);
          if (v > best.second)
            best = {f, v};
        }
      return best;
    }
  } // namespace

  int run_column_study(Deck &deck)
  {
    const auto        start = std::chrono::steady_clock::now();
    ColumnSetup       setup = read_setup(deck);
    const bool        plots = deck.get_bool("plots");
    const std::string out   = far_field::output_folder(deck);
    const bool        root  = far_field::root();
    const double      f1    = setup.first_resonance();

    // The record (read first, so that a bad one stops before any run): the
    // outcrop motion, half of it the incident wave.
    Pair                               record;
    const bool                         with_record = deck.get_bool("record");
    std::shared_ptr<dem::GroundMotion> motion;
    ColumnSetup                        record_setup = setup;
    if (with_record)
      {
        const std::string file = deck.get_path("record file");
        try
          {
            motion = std::make_shared<dem::GroundMotion>(
                dem::read_acceleration_record(file, deck.get("record unit")),
                deck.get_double("record peak acceleration"));
          }
        catch (const std::exception &e)
          {
            deck.fail("record file", std::string("a readable acceleration record (") + e.what() + ")");
          }
      }

    // T-C7: a Gaussian shear pulse, coupled and all far field.
    const double width = deck.get_double("pulse width"), peak = deck.get_double("pulse peak velocity");
    ColumnSetup  pulse_setup = setup;
    pulse_setup.incident     = [width, peak](const double t) {
      return peak * std::exp(-std::pow((t - 6 * width) / width, 2));
    };
    pulse_setup.duration           = deck.get_double("pulse duration");
    pulse_setup.paraview_interval  = deck.get_double("paraview interval");
    pulse_setup.paraview_directory = out + "/paraview";
    const Pair pulse               = run_pair(pulse_setup, "pulse", start);

    const auto exact = [&](const double f) {
      return std::abs(fem::closed_form::layer_on_half_space(f, setup.height, setup.shear_speed(),
                                                            setup.density(), 0, setup.rock_speed,
                                                            setup.rock_density));
    };
    const auto coupled = [&](const double f) {
      return far_field::amplification(pulse.coupled.time, pulse.coupled.surface, pulse_setup.incident, f);
    };
    const auto whole = [&](const double f) {
      return far_field::amplification(pulse.whole.time, pulse.whole.surface, pulse_setup.incident, f);
    };
    const auto coupled_peak = first_peak(coupled, f1);
    const auto whole_peak   = first_peak(whole, f1);
    const auto exact_peak   = first_peak(exact, f1);

    if (with_record)
      {
        record_setup.incident = [motion](const double t) { return 0.5 * motion->velocity(t); };
        const double duration = deck.get_double("record duration");
        record_setup.duration = duration > 0 ? duration : motion->end_time() + 2;
        record                = run_pair(record_setup, "record", start);
      }

    if (root)
      {
        std::ostringstream spectrum;
        spectrum
            << "# demfem coupled column: surface / incident velocity against frequency (the pulse)\n"
            << "frequency [Hz],coupled amplification [-],all-FE amplification [-],closed-form amplification "
               "[-]\n";
        for (double f = 0.05 * f1; f <= 6 * f1; f += 0.01 * f1)
          spectrum << f << "," << coupled(f) << "," << whole(f) << "," << exact(f) << "\n";
        dem::io::write_file_atomically(out + "/amplification.csv", spectrum.str());
        const auto write_history = [&](const std::string &name, const ColumnSetup &s, const Pair &p) {
          std::ostringstream h;
          h << "# demfem coupled column: surface velocity, coupled and all FE, and the incident wave\n"
            << "time [s],incident velocity [m/s],coupled surface velocity [m/s],all-FE surface velocity "
               "[m/s]\n";
          for (std::size_t k = 0; k < p.coupled.time.size(); k += 4)
            h << p.coupled.time[k] << "," << s.incident(p.coupled.time[k]) << "," << p.coupled.surface[k]
              << "," << p.whole.surface[std::min(k, p.whole.surface.size() - 1)] << "\n";
          dem::io::write_file_atomically(out + "/" + name, h.str());
        };
        write_history("history_pulse.csv", pulse_setup, pulse);
        if (with_record)
          write_history("history_record.csv", record_setup, record);

        std::ostringstream json;
        json << "{\n  \"study\": \"coupled column\",\n  \"model\": \"coupled\",\n  \"dimension\": 2,\n"
             << "  \"shear wave speed [m/s]\": " << json_number(setup.shear_speed()) << ",\n"
             << "  \"impedance ratio\": " << json_number(setup.impedance_ratio()) << ",\n"
             << "  \"particles\": " << pulse.coupled.n_particles << ",\n"
             << "  \"far-field step [s]\": " << json_number(pulse.coupled.time_step) << ",\n"
             << "  \"subcycles\": " << pulse.coupled.subcycles << ",\n"
             << "  \"largest dead load [N]\": " << json_number(pulse.coupled.largest_dead_load) << ",\n"
             << "  \"pulse peak surface velocity [m/s]\": " << json_number(pulse.coupled.peak_velocity)
             << ",\n"
             << "  \"all-FE pulse peak surface velocity [m/s]\": " << json_number(pulse.whole.peak_velocity)
             << ",\n"
             << "  \"first resonance [Hz]\": " << json_number(coupled_peak.first) << ",\n"
             << "  \"first peak amplification\": " << json_number(coupled_peak.second) << ",\n"
             << "  \"all-FE first resonance [Hz]\": " << json_number(whole_peak.first) << ",\n"
             << "  \"all-FE first peak amplification\": " << json_number(whole_peak.second) << ",\n"
             << "  \"closed-form first resonance [Hz]\": " << json_number(exact_peak.first) << ",\n"
             << "  \"closed-form first peak amplification\": " << json_number(exact_peak.second) << ",\n"
             << "  \"pulse largest non-affinity\": " << json_number(pulse.coupled.non_affinity) << ",\n";
        if (with_record)
          json << "  \"record peak acceleration [m/s^2]\": " << json_number(motion->peak_acceleration())
               << ",\n"
               << "  \"record peak surface velocity [m/s]\": " << json_number(record.coupled.peak_velocity)
               << ",\n"
               << "  \"all-FE record peak surface velocity [m/s]\": "
               << json_number(record.whole.peak_velocity) << ",\n"
               << "  \"record peak surface acceleration [m/s^2]\": "
               << json_number(record.coupled.peak_acceleration) << ",\n"
               << "  \"all-FE record peak surface acceleration [m/s^2]\": "
               << json_number(record.whole.peak_acceleration) << ",\n"
               << "  \"record largest non-affinity\": " << json_number(record.coupled.non_affinity) << ",\n"
               << "  \"record coupled run [s]\": " << json_number(record.coupled.wall_clock) << ",\n"
               << "  \"record all-FE run [s]\": " << json_number(record.whole.wall_clock) << ",\n"
               << "  \"history record\": \"history_record.csv\",\n";
        if (pulse_setup.paraview_interval > 0)
          json << "  \"paraview\": \"paraview/coupled.pvd\",\n";
        json << "  \"history pulse\": \"history_pulse.csv\",\n  \"amplification\": \"amplification.csv\",\n"
             << "  \"wall clock [s]\": " << json_number(far_field::seconds_since(start)) << "\n}\n";
        dem::io::write_file_atomically(out + "/summary.json", json.str());
        std::cout << "coupled column: first resonance " << coupled_peak.first << " Hz, amplification "
                  << coupled_peak.second << " (all FE " << whole_peak.second << ", closed form "
                  << exact_peak.second << ")\nresults in " << out << "/\n";
      }
    if (plots && root)
      run_plot_script("plot_coupled_column.py", {out});
    return 0;
  }
} // namespace studies::coupled
