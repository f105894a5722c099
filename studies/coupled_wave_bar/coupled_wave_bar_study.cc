#include <dem/io/atomic_file.h>
#include <studies/common/json.h>
#include <studies/common/lattice.h>
#include <studies/common/plot_script.h>
#include <studies/coupled_wave_bar/coupled_wave_bar_study.h>
#include <studies/coupled_wave_bar/wave_bar.h>
#include <studies/far_field/far_field_common.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

namespace studies::coupled
{
  using dealii::Patterns::Double;
  using far_field::max_double;

  void declare_wave_bar_study(Deck &deck)
  {
    declare_lattice(deck,
                    "Stiffness k of a contact: the lattice's 1D modulus (the far field gets lambda = mu, "
                    "lambda + 2 mu = k).");
    deck.declare("strip length", "6", Double(1e-9, max_double), "m", "Length of the strip.");
    deck.declare("strip height", "0.2", Double(1e-9, max_double), "m",
                 "Height of the strip (a whole number of elements and of disc diameters).");
    deck.declare("dem zone begin", "2", Double(0, max_double), "m",
                 "Where the DEM zone starts along the strip.");
    deck.declare("dem zone end", "4", Double(0, max_double), "m", "Where it ends.");
    deck.declare("pulse centre", "1.2", Double(0, max_double), "m", "Start of the pulse's centre.");
    deck.declare("pulse width", "0.2", Double(1e-9, max_double), "m",
                 "Standard deviation of the Gaussian pulse of strain.");
    deck.declare("pulse strain", "1e-3", Double(1e-12, 0.1), "-",
                 "Peak compressive strain of the pulse (compression only: the lattice's contacts do not "
                 "pull).");
    deck.declare("band widths", "1, 2, 4", dealii::Patterns::List(Double(0.5, 100)), "elements",
                 "Band widths of the sweep, in elements.");
    deck.declare("alpha min values", "0.01, 0.05, 0.1", dealii::Patterns::List(Double(1e-6, 0.49)), "-",
                 "Clamps of the band's weight in the sweep.");
    deck.declare("subcycle values", "1, 4, 16", dealii::Patterns::List(dealii::Patterns::Integer(1, 4096)),
                 "-",
                 "DEM steps per far-field step of the subcycling sweep (the two-element band, the middle "
                 "alpha_min, the far field's step that of m = 1; the first value is the reference), "
                 "followed by a run with as many as the stable steps' ratio asks.");
    deck.declare("paraview interval", "0.01", Double(0, max_double), "s",
                 "ParaView output of both sides of the default case of the sweep (the far field's fields "
                 "and the particles, one time series: paraview/coupled.pvd) every this many seconds; 0: "
                 "none.");
    far_field::declare_output(deck, "coupled wave bar");
  }

  namespace
  {
    WaveBarSetup read_setup(Deck &deck)
    {
      WaveBarSetup s;
      read_lattice(deck, s);
      s.length       = deck.get_double("strip length");
      s.height       = deck.get_double("strip height");
      s.dem_begin    = deck.get_double("dem zone begin");
      s.dem_end      = deck.get_double("dem zone end");
      s.pulse_centre = deck.get_double("pulse centre");
      s.pulse_width  = deck.get_double("pulse width");
      s.pulse_strain = deck.get_double("pulse strain");
      require_cells_and_discs(deck, "strip height", s.height, s);
      if (!whole_multiple(s.length, s.cell))
        deck.fail("strip length", "a whole number of elements");
      if (!(s.dem_end > s.dem_begin + 2 * s.cell) || !(s.dem_end < s.length))
        deck.fail("dem zone end", "beyond 'dem zone begin' by more than two elements and inside the strip");
      if (!(s.back_probe() > 0) || !(s.pulse_centre + 4 * s.pulse_width <= s.dem_begin + 1e-9))
        deck.fail("pulse centre", "at least four pulse widths from the strip's start and from the DEM zone");
      if (!(s.through_probe() < s.length))
        deck.fail("strip length", "beyond the DEM zone's end by more than 1 m (the transmitted probe)");
      return s;
    }

    std::string row(const double band, const double alpha, const WaveBarResult &r)
    {
      std::ostringstream o;
      o.precision(6);
      o << band << "," << alpha << "," << r.reflected_first << "," << r.reflected_second << "," << r.peak
        << "," << r.arrival << "," << r.ledger_drift << "," << r.coupling_dissipation << "\n";
      return o.str();
    }
  } // namespace

  int run_wave_bar_study(Deck &deck)
  {
    const auto         start  = std::chrono::steady_clock::now();
    const WaveBarSetup setup  = read_setup(deck);
    const auto         bands  = deck.get_numbers("band widths");
    const auto         alphas = deck.get_numbers("alpha min values");
    if (bands.empty())
      deck.fail("band widths", "at least one width");
    if (alphas.empty())
      deck.fail("alpha min values", "at least one value");
    const bool        plots = deck.get_bool("plots");
    const std::string out   = far_field::output_folder(deck);
    const bool        root  = far_field::root();

    std::ostringstream rows;
    // The default case (2 elements, the middle alpha_min) for the histories.
    WaveBarResult     shown;
    double            largest_reflection = 0;
    const std::size_t n_runs             = bands.size() * alphas.size();
    std::size_t       done               = 0;
    // The default case: two elements and the middle alpha_min (else the first run).
    const bool   has_default       = std::any_of(bands.begin(), bands.end(),
                                                 [](double b) { return std::abs(b - 2) < 1e-9; });
    const double paraview_interval = deck.get_double("paraview interval");
    for (const double band : bands)
      for (const double alpha : alphas)
        {
          WaveBarSetup s  = setup;
          s.band_elements = band;
          s.alpha_min     = alpha;
          const bool show = has_default ? std::abs(band - 2) < 1e-9 && alpha == alphas[alphas.size() / 2]
                                        : done == 0;
          if (show)
            {
              s.paraview_interval  = paraview_interval;
              s.paraview_directory = out + "/paraview";
            }
          const WaveBarResult r = run_wave_bar(s, MPI_COMM_WORLD);
          rows << row(band, alpha, r);
          largest_reflection = std::max({largest_reflection, r.reflected_first, r.reflected_second});
          if (show)
            shown = r;
          ++done;
          if (root)
            {
              const double seconds =
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
              std::cout << "coupled wave bar: run " << done << " of " << n_runs << " (band " << band
                        << " elements, alpha_min " << alpha << "): reflected " << r.reflected_first << " / "
                        << r.reflected_second << "; " << seconds << " s, about "
                        << seconds / done * (n_runs - done) << " s left\n"
                        << std::flush;
            }
        }

    // The reference: the same strip all far field, at the coupled step.
    WaveBarSetup whole_setup  = setup;
    whole_setup.coupled       = false;
    whole_setup.time_step     = shown.time_step;
    const WaveBarResult whole = run_wave_bar(whole_setup, MPI_COMM_WORLD);
    std::ostringstream  table;
    table << "# demfem coupled wave bar: energy reflected at each band over the pulse's, the transmitted "
             "pulse, the ledger\n"
          << "band width [elements],alpha min [-],reflected first band [-],reflected second band [-],"
             "transmitted peak [m/s],arrival [s],ledger drift [-],coupling dissipation [-]\n"
          << "0,0," << whole.reflected_first << "," << whole.reflected_second << "," << whole.peak << ","
          << whole.arrival << ",0,0\n"
          << rows.str();

    // T-C5: the shown case with m DEM steps per far-field step, the far
    // field's step that of m = 1; then with as many as the stable steps ask.
    const auto         ms = deck.get_numbers("subcycle values");
    std::ostringstream subcycling;
    subcycling << "# demfem coupled wave bar: subcycling (band 2 elements, alpha min "
               << alphas[alphas.size() / 2] << "); L2 differences of the probe histories from the first "
               << "row's, over its transmitted pulse\n"
               << "DEM steps per far-field step [-],far-field step [s],DEM step [s],reflected first band [-],"
                  "reflected second band [-],transmitted peak [m/s],arrival [s],through L2 difference [-],"
                  "back L2 difference [-],ledger drift [-],coupling dissipation [-],wall clock [s]\n";
    WaveBarResult reference, automatic;
    double        largest_subcycling = 0;
    for (std::size_t i = 0; i <= ms.size(); ++i)
      {
        WaveBarSetup s        = setup;
        s.band_elements       = 2;
        s.alpha_min           = alphas[alphas.size() / 2];
        s.subcycles           = i < ms.size() ? static_cast<unsigned int>(ms[i]) : 0;
        s.time_step           = i < ms.size() && i > 0 ? reference.time_step : 0;
        const WaveBarResult r = run_wave_bar(s, MPI_COMM_WORLD);
        if (i == 0)
          reference = r;
        const double through = probe_difference(r, reference, false),
                     back    = probe_difference(r, reference, true);
        if (i < ms.size())
          largest_subcycling = std::max({largest_subcycling, through, back});
        else
          automatic = r;
        subcycling << r.subcycles << "," << r.time_step << "," << r.time_step / r.subcycles << ","
                   << r.reflected_first << "," << r.reflected_second << "," << r.peak << "," << r.arrival
                   << "," << through << "," << back << "," << r.ledger_drift << "," << r.coupling_dissipation
                   << "," << r.wall_clock << "\n";
        if (root)
          std::cout << "coupled wave bar: subcycling m = " << r.subcycles << " (far-field step "
                    << r.time_step << " s): L2 difference " << through << " / " << back
                    << " from m = " << reference.subcycles << ", " << r.wall_clock << " s\n"
                    << std::flush;
      }
    // The all-FE strip at the automatic run's step: how much of its
    // difference is the far field's own (dispersion at a larger step).
    WaveBarSetup s_whole  = whole_setup;
    s_whole.time_step     = automatic.time_step;
    const double fe_alone = probe_difference(run_wave_bar(s_whole, MPI_COMM_WORLD), whole, false);

    // T-C4: the ends fixed, the lattice prestressed (held by dead loads, so
    // that it stays linear where the motion pulls), ten transits; with one
    // substep and with the automatic number.
    WaveBarSetup closed                    = setup;
    closed.band_elements                   = 2;
    closed.alpha_min                       = alphas[alphas.size() / 2];
    closed.fixed_ends                      = true;
    closed.transits                        = 10;
    closed.prestrain                       = 2 * setup.pulse_strain;
    const WaveBarResult transits           = run_wave_bar(closed, MPI_COMM_WORLD);
    closed.subcycles                       = 0;
    const WaveBarResult transits_automatic = run_wave_bar(closed, MPI_COMM_WORLD);
    if (root)
      std::cout << "coupled wave bar: ten transits between fixed ends: ledger drift " << transits.ledger_drift
                << " (m = 1), " << transits_automatic.ledger_drift << " (m = " << transits_automatic.subcycles
                << ")\n"
                << std::flush;

    if (root)
      {
        dem::io::write_file_atomically(out + "/subcycling.csv", subcycling.str());
        std::ostringstream ledger;
        ledger
            << "# demfem coupled wave bar: the energy ledger over ten transits between fixed ends (m = 1), "
               "over the pulse's energy; the DEM's potential counts from its prestressed state\n"
            << "time [s],FE kinetic [-],FE strain [-],DEM kinetic [-],DEM potential [-],leapfrog term [-],"
               "coupling dissipation [-],balance change [-]\n";
        const coupling::EnergyLedger &l0 = transits.ledger.front();
        const double                  e  = transits.initial_energy;
        for (std::size_t k = 0; k < transits.ledger.size(); k += 10)
          {
            const coupling::EnergyLedger &l = transits.ledger[k];
            ledger << transits.time[k] << "," << l.fe_kinetic / e << "," << l.fe_strain / e << ","
                   << l.dem_kinetic / e << ","
                   << (l.dem_strain - l.dem_work - l0.dem_strain + l0.dem_work) / e << ","
                   << l.leapfrog_term / e << "," << l.coupling_dissipation / e << ","
                   << (l.balance() - l0.balance()) / e << "\n";
          }
        dem::io::write_file_atomically(out + "/ledger.csv", ledger.str());
        std::ostringstream history;
        history << "# demfem coupled wave bar: probe velocities of the shown case and of the all-FE strip\n"
                << "time [s],back velocity [m/s],through velocity [m/s],all-FE back velocity [m/s],"
                   "all-FE through velocity [m/s]\n";
        for (std::size_t k = 0; k < shown.time.size(); k += 5)
          {
            const std::size_t j = std::min(k, whole.time.size() - 1);
            history << shown.time[k] << "," << shown.back_velocity[k] << "," << shown.through_velocity[k]
                    << "," << whole.back_velocity[j] << "," << whole.through_velocity[j] << "\n";
          }
        dem::io::write_file_atomically(out + "/history.csv", history.str());
        dem::io::write_file_atomically(out + "/reflection.csv", table.str());
        std::ostringstream json;
        json << "{\n  \"study\": \"coupled wave bar\",\n  \"model\": \"coupled\",\n  \"dimension\": 2,\n"
             << "  \"wave speed [m/s]\": " << json_number(setup.wave_speed()) << ",\n"
             << "  \"elements per pulse wavelength\": "
             << json_number(2 * M_PI * setup.pulse_width / setup.cell) << ",\n"
             << "  \"particles\": " << shown.n_particles << ",\n"
             << "  \"time step [s]\": " << json_number(shown.time_step) << ",\n"
             << "  \"steps per run\": " << shown.n_steps << ",\n"
             << "  \"runs\": " << n_runs << ",\n"
             << "  \"largest reflected energy\": " << json_number(largest_reflection) << ",\n"
             << "  \"shown reflected first band\": " << json_number(shown.reflected_first) << ",\n"
             << "  \"shown reflected second band\": " << json_number(shown.reflected_second) << ",\n"
             << "  \"shown transmitted peak [m/s]\": " << json_number(shown.peak) << ",\n"
             << "  \"shown arrival [s]\": " << json_number(shown.arrival) << ",\n"
             << "  \"shown end time [s]\": " << json_number(shown.end_time) << ",\n"
             << "  \"shown ledger drift\": " << json_number(shown.ledger_drift) << ",\n"
             << "  \"shown coupling dissipation\": " << json_number(shown.coupling_dissipation) << ",\n"
             << "  \"shown largest non-affinity\": " << json_number(shown.non_affinity) << ",\n"
             << "  \"all-FE reflected\": " << json_number(whole.reflected_first + whole.reflected_second)
             << ",\n"
             << "  \"all-FE transmitted peak [m/s]\": " << json_number(whole.peak) << ",\n"
             << "  \"all-FE arrival [s]\": " << json_number(whole.arrival) << ",\n"
             << "  \"closed-form peak [m/s]\": " << json_number(whole.peak_exact) << ",\n"
             << "  \"closed-form arrival [s]\": " << json_number(whole.arrival_exact) << ",\n"
             << "  \"subcycling largest L2 difference\": " << json_number(largest_subcycling) << ",\n"
             << "  \"subcycling largest m\": " << json_number(ms.back()) << ",\n"
             << "  \"automatic subcycles\": " << automatic.subcycles << ",\n"
             << "  \"automatic far-field step [s]\": " << json_number(automatic.time_step) << ",\n"
             << "  \"automatic through L2 difference\": "
             << json_number(probe_difference(automatic, reference, false)) << ",\n"
             << "  \"automatic largest reflected energy\": "
             << json_number(std::max(automatic.reflected_first, automatic.reflected_second)) << ",\n"
             << "  \"automatic ledger drift\": " << json_number(automatic.ledger_drift) << ",\n"
             << "  \"all-FE through L2 difference at the automatic step\": " << json_number(fe_alone) << ",\n"
             << "  \"ten transits ledger drift\": " << json_number(transits.ledger_drift) << ",\n"
             << "  \"ten transits coupling dissipation\": " << json_number(transits.coupling_dissipation)
             << ",\n"
             << "  \"ten transits automatic subcycles\": " << transits_automatic.subcycles << ",\n"
             << "  \"ten transits automatic ledger drift\": " << json_number(transits_automatic.ledger_drift)
             << ",\n"
             << "  \"ten transits automatic coupling dissipation\": "
             << json_number(transits_automatic.coupling_dissipation) << ",\n"
             << (paraview_interval > 0 ? "  \"paraview\": \"paraview/coupled.pvd\",\n" : "")
             << "  \"ledger\": \"ledger.csv\",\n"
             << "  \"history\": \"history.csv\",\n  \"reflection\": \"reflection.csv\",\n"
             << "  \"subcycling\": \"subcycling.csv\",\n"
             << "  \"wall clock [s]\": "
             << json_number(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count())
             << "\n}\n";
        dem::io::write_file_atomically(out + "/summary.json", json.str());
        std::cout << "coupled wave bar: largest reflected energy " << largest_reflection
                  << " of the pulse\nresults in " << out << "/\n";
      }
    if (plots && root)
      run_plot_script("plot_coupled_wave_bar.py", {out});
    return 0;
  }
} // namespace studies::coupled
