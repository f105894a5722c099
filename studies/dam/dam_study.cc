#include <dem/io/atomic_file.h>
#include <dem/io/particle_vtu.h>
#include <studies/common/csv_rows.h>
#include <studies/common/json.h>
#include <studies/common/model_sections.h>
#include <studies/common/plot_script.h>
#include <studies/common/study_state.h>
#include <studies/dam/dam_study.h>
#include <studies/dam/dem_dam.h>
#include <studies/dam/signal.h>
#include <studies/far_field/far_field_common.h>
#include <studies/run_monitor.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <tuple>

#ifndef DEMFEM_SOURCE_DIR
#define DEMFEM_SOURCE_DIR "."
#endif

namespace studies
{
  namespace
  {
    using far_field::seconds_since;
    using namespace studies::dam;

    /// "0.10" for 0.1: the name of a peak acceleration's folder.
    std::string pga_name(const double pga)
    {
      char s[32];
      std::snprintf(s, sizeof s, "pga_%.2fg", pga);
      return s;
    }

    /// What the processing of one shaking gave.
    struct Shaking
    {
      double                           pga = 0; ///< target [g]
      ShakeResult                      r;
      std::vector<double>              base_acceleration; ///< processed like the instruments' [m/s^2]
      std::vector<std::vector<double>> acceleration;      ///< per instrument [m/s^2]
      std::vector<double>              peaks;             ///< per instrument [m/s^2]
      double                           base_peak = 0;
      SpectralRatio                    transfer;
      double                           crest_settlement = 0, crest_horizontal = 0; ///< at the end [m]
    };

    /// An accelerometer: the velocity differentiated, then low-passed at the
    /// cut-off; the transfer function over [f0, f1] where the base's smoothed
    /// spectrum is above `floor` of its largest.
    Shaking process(const double pga, ShakeResult r, const double cutoff, const double f0, const double f1,
                    const double floor = 0.05)
    {
      Shaking s;
      s.pga               = pga;
      s.base_acceleration = low_pass(differentiate(r.base_velocity, r.dt), r.dt, cutoff);
      s.base_peak         = peak(s.base_acceleration);
      for (const auto &v : r.velocity_x)
        {
          s.acceleration.push_back(low_pass(differentiate(v, r.dt), r.dt, cutoff));
          s.peaks.push_back(peak(s.acceleration.back()));
        }
      s.transfer = spectral_ratio(s.acceleration.back(), s.base_acceleration, r.dt, f0, f1, 400, 20, floor);
      s.crest_settlement = -r.displacement_y.back().back();
      s.crest_horizontal = r.displacement_x.back().back();
      s.r                = std::move(r);
      return s;
    }

    std::string history_rows(const Shaking &s)
    {
      const auto        &r = s.r;
      std::ostringstream o;
      o.precision(9);
      o << "# demfem dam: the shaking at " << s.pga << " g; accelerations are the instruments' velocities "
        << "differentiated and low-passed, displacements relative to the base\n"
        << "time [s],record acceleration [m/s^2],base acceleration [m/s^2],base velocity [m/s],base "
           "displacement [m]";
      for (const auto &in : r.instruments)
        o << "," << in.name << " velocity [m/s]," << in.name << " acceleration [m/s^2]," << in.name
          << " dx [m]," << in.name << " dy [m]";
      o << ",kinetic [J/m],wall work [J/m],body work [J/m],slip [J/m],dashpot [J/m],damping [J/m],strain "
           "[J/m]\n";
      for (std::size_t k = 0; k < r.time.size(); ++k)
        {
          o << r.time[k] << "," << r.record_acceleration[k] << "," << s.base_acceleration[k] << ","
            << r.base_velocity[k] << "," << r.base_displacement[k];
          for (std::size_t i = 0; i < r.instruments.size(); ++i)
            o << "," << r.velocity_x[i][k] << "," << s.acceleration[i][k] << "," << r.displacement_x[i][k]
              << "," << r.displacement_y[i][k];
          const auto &e = r.energy[k];
          o << "," << e.kinetic << "," << e.wall_work << "," << e.body_work << "," << e.slip << ","
            << e.dashpot << "," << e.damping << "," << e.strain << "\n";
        }
      return o.str();
    }

    std::string transfer_rows(const SpectralRatio &t, const std::string &what)
    {
      std::ostringstream o;
      o.precision(9);
      o << "# demfem dam: " << what << "\nfrequency [Hz],crest over base [-]\n";
      for (std::size_t k = 0; k < t.frequency.size(); ++k)
        o << t.frequency[k] << "," << t.ratio[k] << "\n";
      return o.str();
    }

    /// The energy the shaking put in and where it went [J/m].
    struct EnergyBalance
    {
      double input = 0, kinetic = 0, strain = 0, slip = 0, dashpot = 0, damping = 0, body = 0, residual = 0;
    };
    EnergyBalance energy_balance(const ShakeResult &r)
    {
      const auto   &a = r.energy.front(), &b = r.energy.back();
      EnergyBalance e;
      e.input    = b.wall_work - a.wall_work;
      e.body     = b.body_work - a.body_work;
      e.kinetic  = b.kinetic - a.kinetic;
      e.strain   = b.strain - a.strain;
      e.slip     = b.slip - a.slip;
      e.dashpot  = b.dashpot - a.dashpot;
      e.damping  = b.damping - a.damping;
      e.residual = e.input + e.body - e.kinetic - e.strain - e.slip - e.dashpot - e.damping;
      return e;
    }

    std::string shaking_json(const Shaking &s, const DamSection &section, const std::string &indent)
    {
      const auto        &r = s.r;
      const auto         e = energy_balance(r);
      std::ostringstream j;
      j << indent << "\"target peak acceleration [g]\": " << json_number(s.pga) << ",\n"
        << indent << "\"base peak acceleration [m/s^2]\": " << json_number(s.base_peak) << ",\n"
        << indent << "\"crest peak acceleration [m/s^2]\": " << json_number(s.peaks.back()) << ",\n"
        << indent << "\"crest over base peak acceleration\": " << json_number(s.peaks.back() / s.base_peak)
        << ",\n"
        << indent << "\"amplification profile\": [";
      for (std::size_t k = 0; k < s.peaks.size(); ++k)
        j << (k ? ", " : "") << "{\"height [m]\": " << json_number(r.instruments[k].centre[1])
          << ", \"peak acceleration [m/s^2]\": " << json_number(s.peaks[k])
          << ", \"over base\": " << json_number(s.peaks[k] / s.base_peak) << "}";
      j << "],\n"
        << indent << "\"crest settlement [m]\": " << json_number(s.crest_settlement) << ",\n"
        << indent
        << "\"crest settlement [% of height]\": " << json_number(100 * s.crest_settlement / section.height)
        << ",\n"
        << indent << "\"crest horizontal displacement [m]\": " << json_number(s.crest_horizontal) << ",\n"
        << indent << "\"sliding discs\": " << r.sliding.size() << ",\n"
        << indent << "\"sliding mass [kg/m]\": " << json_number(r.sliding_mass) << ",\n"
        << indent << "\"sliding area [m^2]\": " << json_number(r.sliding_area) << ",\n";
      if (!r.sliding.empty())
        j << indent << "\"sliding mass started between x [m]\": [" << json_number(r.slide_x_min) << ", "
          << json_number(r.slide_x_max) << "],\n"
          << indent << "\"sliding mass started between y [m]\": [" << json_number(r.slide_y_min) << ", "
          << json_number(r.slide_y_max) << "],\n";
      j << indent << "\"ravelled discs\": " << r.n_ravelled << ",\n"
        << indent << "\"ravelled mass [kg/m]\": " << json_number(r.ravelled_mass) << ",\n"
        << indent << "\"discs outside the walls\": " << r.outside_box << ",\n"
        << indent << "\"mass before [kg/m]\": " << json_number(r.mass_before) << ",\n"
        << indent << "\"mass after [kg/m]\": " << json_number(r.mass_after) << ",\n"
        << indent << "\"transfer function peak [Hz]\": " << json_number(s.transfer.peak_frequency) << ",\n"
        << indent << "\"input work of the base [J/m]\": " << json_number(e.input) << ",\n"
        << indent << "\"work of gravity [J/m]\": " << json_number(e.body) << ",\n"
        << indent << "\"kinetic energy change [J/m]\": " << json_number(e.kinetic) << ",\n"
        << indent << "\"strain energy change [J/m]\": " << json_number(e.strain) << ",\n"
        << indent << "\"friction [J/m]\": " << json_number(e.slip) << ",\n"
        << indent << "\"dashpots [J/m]\": " << json_number(e.dashpot) << ",\n"
        << indent << "\"local damping [J/m]\": " << json_number(e.damping) << ",\n"
        << indent << "\"energy residual [J/m]\": " << json_number(e.residual) << ",\n"
        << indent << "\"steps\": " << r.steps << ",\n"
        << indent << "\"wall clock [s]\": " << json_number(r.wall_clock);
      return j.str();
    }

    /// A shaking's result in a state file, exactly.
    void put(StateOut &o, const ShakeResult &r)
    {
      o << r.dt << r.time << r.base_velocity << r.base_displacement << r.record_acceleration
        << r.instruments.size();
      for (const auto &in : r.instruments)
        o << in.name << in.centre[0] << in.centre[1] << in.discs;
      o << r.velocity_x << r.displacement_x << r.displacement_y << r.energy.size();
      for (const auto &e : r.energy)
        o << energies(e);
      o << flat(r.start_positions) << flat(r.displacement) << r.sliding << r.sliding_mass << r.sliding_area
        << r.slide_x_min << r.slide_x_max << r.slide_y_min << r.slide_y_max << r.n_ravelled << r.ravelled_mass
        << r.mass_before << r.mass_after << r.outside_box << r.steps << r.wall_clock
        << flat(r.instrument_start) << r.t0 << r.damping_before << r.base_start << r.next_step << r.every;
    }
    ShakeResult get_shake(StateIn &i)
    {
      ShakeResult r;
      std::size_t n = 0;
      i >> r.dt >> r.time >> r.base_velocity >> r.base_displacement >> r.record_acceleration >> n;
      r.instruments.resize(n);
      for (auto &in : r.instruments)
        i >> in.name >> in.centre[0] >> in.centre[1] >> in.discs;
      i >> r.velocity_x >> r.displacement_x >> r.displacement_y >> n;
      for (std::size_t k = 0; k < n; ++k)
        {
          std::vector<double> e;
          i >> e;
          r.energy.push_back(energy_account(e, i));
        }
      std::vector<double> start, moved, instruments;
      i >> start >> moved >> r.sliding >> r.sliding_mass >> r.sliding_area >> r.slide_x_min >>
          r.slide_x_max >> r.slide_y_min >> r.slide_y_max >> r.n_ravelled >> r.ravelled_mass >>
          r.mass_before >> r.mass_after >> r.outside_box >> r.steps >> r.wall_clock >> instruments >> r.t0 >>
          r.damping_before >> r.base_start >> r.next_step >> r.every;
      r.start_positions  = vectors(start);
      r.displacement     = vectors(moved);
      r.instrument_start = vectors(instruments);
      return r;
    }

    /// What a restart of the study needs: the entries it was run with, the
    /// build, the down-hole test, the shakings done (the sweep first, where
    /// there is one) and the one under way with its model's file.
    struct DamState
    {
      std::vector<double>      entries;
      BuiltDam                 built;
      double                   build_time = 0;
      std::optional<PulseTest> pulse;
      std::vector<ShakeResult> done;
      ShakeResult              current;
      std::string              model;
    };

    std::string write_state(const DamState &d)
    {
      StateOut o;
      o << std::string("dam-restart-1") << d.model << d.entries << d.build_time;
      const auto &b = d.built;
      o << b.n_distributed << b.n_trimmed << b.n_particles << b.mass_trimmed << b.mass << b.steps << b.ratio
        << b.porosity << b.bulk_density << b.lifts.size();
      for (const auto &l : b.lifts)
        o << l.n_particles << l.top << l.compacted << l.steps;
      o << (d.pulse ? 1 : 0);
      if (d.pulse)
        {
          o << d.pulse->frequency << d.pulse->heights << d.pulse->arrivals << d.pulse->shear_wave_velocity
            << d.pulse->fit_error << d.pulse->unreached;
          put(o, d.pulse->r);
        }
      o << d.done.size();
      for (const auto &r : d.done)
        put(o, r);
      put(o, d.current);
      return o.str();
    }

    DamState read_state(const std::string &file)
    {
      StateIn     i = open_state(file, "dam-restart-1");
      DamState    d;
      auto       &b = d.built;
      std::size_t n = 0;
      i >> d.model >> d.entries >> d.build_time >> b.n_distributed >> b.n_trimmed >> b.n_particles >>
          b.mass_trimmed >> b.mass >> b.steps >> b.ratio >> b.porosity >> b.bulk_density >> n;
      b.lifts.resize(n);
      for (auto &l : b.lifts)
        i >> l.n_particles >> l.top >> l.compacted >> l.steps;
      int has_pulse = 0;
      i >> has_pulse;
      if (has_pulse)
        {
          PulseTest p;
          i >> p.frequency >> p.heights >> p.arrivals >> p.shear_wave_velocity >> p.fit_error >> p.unreached;
          p.r     = get_shake(i);
          d.pulse = std::move(p);
        }
      i >> n;
      for (std::size_t k = 0; k < n; ++k)
        d.done.push_back(get_shake(i));
      d.current = get_shake(i);
      return d;
    }
  } // namespace

  void declare_dam_study(Deck &deck, const StudySetup &setup)
  {
    declare_model_sections(deck, setup.dimension, setup.names.materials);
    deck.enter("dam");
    deck.declare("height", "10", Double(1e-6, max_double), "m", "Height of the dam over its foundation.");
    deck.declare("crest width", "4", Double(1e-6, max_double), "m", "Width of the crest.");
    deck.declare("upstream slope", "1.5", Double(0, max_double), "H per V",
                 "Upstream face: horizontal per vertical (1.5 for 1:1.5); at least 0.5.");
    deck.declare("downstream slope", "1.5", Double(0, max_double), "H per V",
                 "Downstream face: horizontal per vertical; at least 0.5.");
    deck.declare("foundation length", "2", Double(0, max_double), "m",
                 "Length of the level foundation (the rigid base wall) beyond each toe.");
    declare_specimen_entries(deck, "0.1", "0.15", "base wall (the rigid foundation) and the side walls");
    declare_gradation_entries(deck);
    declare_distribution_entries(deck, "0.16", "of each lift");
    deck.declare("lifts", "4", Integer(1, 1000), "-", "Layers the dam is built in.");
    deck.declare("fill height", "1.15", Double(1, 10), "-",
                 "Height of the lifts together over the dam's height: they must cover the section before the "
                 "trim.");
    deck.declare("compaction pressure", "0", Double(0, max_double), "Pa",
                 "Pressure of the plate that compacts each settled lift (0: none).");
    deck.declare("lift equilibrium ratio", "1e-4", Double(1e-12, 1), "-",
                 "Unbalanced-force ratio that ends the settling of each lift (and its compaction).");
    deck.declare("equilibrium ratio", "1e-5", Double(1e-12, 1), "-",
                 "Unbalanced-force ratio that ends the settling of the trimmed dam: low enough that the dam "
                 "stands still without the local damping of the build.");
    deck.declare("settling steps", "500000", Integer(1), "-", "Cap on the steps of each settling.");
    deck.declare("instrument radius", "3", Double(0.5, 1000), "mean diameters",
                 "Radius of the measurement circles: instruments (the discs in them at the start of the "
                 "shaking) and the stress profile.");
    deck.declare(
        "instrument heights", "0.25, 0.5, 0.75, 1", dealii::Patterns::List(Double(0, 1)), "of the height",
        "Elevations of the instruments on the axis; the last is the crest's (clamped to the circle's "
        "radius below the crest).");
    deck.declare("stress profile points", "8", Integer(1, 1000), "-",
                 "Measurement circles on the axis for the initial stress state.");
    deck.declare("record file", "", Anything(), "",
                 "Acceleration record of the base (CSV: time, acceleration), relative to the deck's folder; "
                 "empty: the El Centro 1940 NS record in studies/data/ground_motions/.");
    deck.declare("record column", "", Anything(), "", "Column of the acceleration (empty: the second).");
    deck.declare("record unit", "g", Selection("g|m/s^2"), "", "Unit of the record's accelerations.");
    deck.declare("record duration", "0", Double(0, max_double), "s",
                 "The first this much of the record (0: all of it), before the baseline correction.");
    deck.declare("baseline", "linear", Selection("linear|none"), "",
                 "Baseline correction of the scaled record: the base ends at rest where it started.");
    deck.declare("peak accelerations", "0.1, 0.2, 0.3, 0.4", dealii::Patterns::List(Double(1e-6, 10)), "g",
                 "Peak base accelerations, each shaking the same built dam (empty: none).");
    deck.declare("time after the record", "1", Double(0, max_double), "s",
                 "Model time after the record's end: the dam comes to rest.");
    deck.declare("shaking damping", "0", Double(0, 1), "-",
                 "Local damping while shaking (0: the dynamics; the contact dashpots dissipate).");
    deck.declare("sample interval", "0.005", Double(1e-9, max_double), "s",
                 "Between samples of the histories.");
    deck.declare("filter cut-off", "25", Double(1, max_double), "Hz",
                 "Cut-off of the zero-phase low-pass filter of the accelerometers (below the Nyquist "
                 "frequency of the sample interval).");
    deck.declare("moved threshold", "1", Double(1e-9, max_double), "mean diameters",
                 "A disc that moved more than this relative to the base is of the sliding mass.");
    deck.declare("sweep frequencies", "", dealii::Patterns::List(Double(1e-6, max_double)), "Hz",
                 "A sine sweep 'f0, f1' of the base for the dam's own frequency (empty: none).");
    deck.declare("sweep duration", "10", Double(1e-6, max_double), "s", "Duration of the sweep.");
    deck.declare("sweep peak", "0.02", Double(1e-9, 10), "g", "Amplitude of the sweep.");
    deck.declare("pulse frequency", "0", Double(0, max_double), "Hz",
                 "The down-hole test of the dam's shear-wave velocity: one period of a sine of base "
                 "acceleration of this frequency (0: none); its wavelength should be a fraction of the "
                 "height and many diameters.");
    deck.declare("pulse heights", "0.1, 0.2, 0.3, 0.4, 0.5", dealii::Patterns::List(Double(0, 1)),
                 "of the height",
                 "Instruments of the down-hole test on the axis: in the lower part, where the up-going pulse "
                 "arrives before its reflection from the crest.");
    deck.declare("pulse peak", "0.01", Double(1e-9, 10), "g", "Amplitude of the pulse.");
    deck.declare("time after the pulse", "0.5", Double(1e-9, max_double), "s",
                 "Model time after the pulse: the wave must reach the crest.");
    deck.declare("checkpoint interval", "0", Double(0, max_double), "s",
                 "A checkpoint every this much model time of the sweep and of each shaking (0: none); "
                 "'restart = true' goes on from the last.");
    deck.declare("restart", "false", dealii::Patterns::Bool(), "",
                 "Go on from the last checkpoint in the output directory (where there is one), bit for bit.");
    deck.declare("output directory", "results/dam", Anything(), "", "Folder of the results.");
    deck.declare("plots", "true", dealii::Patterns::Bool(), "", "Draw the figures (scripts/plot_dam.py).");
    deck.leave();
  }

  int run_dam_study_2d(Deck &deck, const StudySetup &setup)
  {
    const auto                 start = std::chrono::steady_clock::now();
    dem::SimulationSettings<2> settings;
    const double               g = read_standing_simulation(deck, settings, "the dam");
    std::vector<dem::Material> materials;
    const MaterialTable        table = read_material_sections(deck, setup.names.materials, materials);
    deck.enter("dam");
    DamSection section;
    section.height            = deck.get_double("height");
    section.crest_width       = deck.get_double("crest width");
    section.upstream_slope    = deck.get_double("upstream slope");
    section.downstream_slope  = deck.get_double("downstream slope");
    section.foundation_length = deck.get_double("foundation length");
    for (const auto &[key, value] : {std::pair{"upstream slope", section.upstream_slope},
                                     std::pair{"downstream slope", section.downstream_slope}})
      if (value < 0.5)
        deck.fail(key,
                  "a face of at least 0.5 horizontal per vertical (at most 63.4 degrees): a steeper face "
                  "cannot be built of rockfill");
    const SpecimenEntries     spec = read_specimen_entries(deck, table);
    const DistributionEntries dist = read_distribution_entries(deck);
    DemDamSettings            build;
    double                    diameter = 0;
    std::tie(build.radii, diameter)    = read_gradation_entries(deck, spec.radii, 2);
    build.seed                         = spec.seed;
    build.porosity                     = dist.porosity;
    build.overlap_limit                = dist.overlap_limit;
    build.relaxation_tolerance         = dist.relaxation_tolerance;
    build.relaxation_steps             = dist.relaxation_steps;
    build.lifts                        = static_cast<int>(deck.get_integer("lifts"));
    build.fill_height                  = deck.get_double("fill height");
    build.compaction_pressure          = deck.get_double("compaction pressure");
    build.gravity                      = g;
    build.lift_ratio                   = deck.get_double("lift equilibrium ratio");
    build.equilibrium_ratio            = deck.get_double("equilibrium ratio");
    build.max_settle_steps             = static_cast<std::size_t>(deck.get_integer("settling steps"));
    if (section.height < 4 * build.radii.maximum)
      deck.fail("height", "a dam at least two largest diameters high");
    ShakeSettings shaking;
    shaking.radius = deck.get_double("instrument radius") * diameter;
    if (2 * shaking.radius > section.height)
      deck.fail("instrument radius", "a circle that fits in the dam's height (at most half of it)");
    for (const double h : deck.get_numbers("instrument heights"))
      shaking.heights.push_back(h * section.height);
    if (shaking.heights.empty())
      deck.fail("instrument heights", "at least one elevation (the crest's last)");
    const int   profile_points = static_cast<int>(deck.get_integer("stress profile points"));
    std::string record_file    = deck.get_path("record file");
    if (record_file.empty())
      record_file = std::string(DEMFEM_SOURCE_DIR) + "/studies/data/ground_motions/elcentro_1940_ns.csv";
    dem::AccelerationRecord record;
    try
      {
        record = dem::read_acceleration_record(record_file, deck.get("record unit"),
                                               deck.get("record column"));
      }
    catch (const std::exception &e)
      {
        const std::string what = e.what();
        deck.fail(!deck.get("record column").empty() && what.find("column") != std::string::npos
                      ? "record column"
                      : "record file",
                  "a readable acceleration record (" + what + ")");
      }
    const double record_duration = deck.get_double("record duration");
    if (record_duration > 0)
      {
        std::size_t n = 0;
        while (n < record.time.size() &&
               record.time[n] - record.time.front() <= record_duration * (1 + 1e-12))
          ++n;
        if (n < 2)
          deck.fail("record duration", "at least two samples of the record");
        record.time.resize(n);
        record.acceleration.resize(n);
      }
    const auto baseline = deck.get("baseline") == "none" ? dem::GroundMotion::Baseline::none
                                                         : dem::GroundMotion::Baseline::linear;
    const auto pgas     = deck.get_numbers("peak accelerations");
    // Each peak acceleration has a folder of its own (pga_0.10g/ ...).
    for (std::size_t k = 0; k < pgas.size(); ++k)
      for (std::size_t j = 0; j < k; ++j)
        if (pga_name(pgas[j]) == pga_name(pgas[k]))
          deck.fail("peak accelerations",
                    "peak accelerations that differ in the second decimal (" + pga_name(pgas[k]) + " twice)");
    shaking.after           = deck.get_double("time after the record");
    shaking.local_damping   = deck.get_double("shaking damping");
    shaking.sample_interval = deck.get_double("sample interval");
    const double cutoff     = deck.get_double("filter cut-off");
    if (!(cutoff * 2 * shaking.sample_interval < 1))
      deck.fail("filter cut-off", "below the Nyquist frequency of the sample interval, " +
                                      std::to_string(0.5 / shaking.sample_interval) + " Hz");
    shaking.moved_threshold = deck.get_double("moved threshold") * diameter;
    const auto sweep        = deck.get_numbers("sweep frequencies");
    if (!sweep.empty() && (sweep.size() != 2 || !(sweep[1] > sweep[0])))
      deck.fail("sweep frequencies", "two frequencies 'f0, f1' with f1 > f0");
    if (!sweep.empty() && !(sweep[1] < cutoff))
      deck.fail("sweep frequencies", "frequencies below the 'filter cut-off'");
    const double        sweep_duration  = deck.get_double("sweep duration");
    const double        sweep_peak      = deck.get_double("sweep peak");
    const double        pulse_frequency = deck.get_double("pulse frequency");
    const double        pulse_peak      = deck.get_double("pulse peak");
    const double        pulse_after     = deck.get_double("time after the pulse");
    std::vector<double> pulse_heights;
    for (const double h : deck.get_numbers("pulse heights"))
      pulse_heights.push_back(h * section.height);
    if (pulse_frequency > 0 && pulse_heights.size() < 2)
      deck.fail("pulse heights", "at least two elevations (a line through the base and them)");
    if (pgas.empty() && sweep.empty() && pulse_frequency == 0)
      deck.fail("peak accelerations", "at least one, or a sweep, or a pulse (else nothing is run)");
    const double checkpoint_interval = deck.get_double("checkpoint interval");
    if (checkpoint_interval > 0 && checkpoint_interval < shaking.sample_interval)
      deck.fail("checkpoint interval", "0 or at least the sample interval");
    const bool        restart = deck.get_bool("restart");
    const std::string out     = deck.get("output directory");
    const bool        plots   = deck.get_bool("plots");
    // What a restart must find as it was.
    std::vector<double> entries{section.height,
                                section.crest_width,
                                section.upstream_slope,
                                section.downstream_slope,
                                section.foundation_length,
                                build.radii.minimum,
                                build.radii.maximum,
                                static_cast<double>(build.seed),
                                static_cast<double>(build.lifts),
                                build.porosity,
                                build.fill_height,
                                build.compaction_pressure,
                                build.lift_ratio,
                                build.equilibrium_ratio,
                                shaking.radius,
                                shaking.after,
                                shaking.local_damping,
                                shaking.sample_interval,
                                shaking.moved_threshold,
                                cutoff,
                                record_duration,
                                sweep_duration,
                                sweep_peak,
                                pulse_frequency,
                                pulse_peak,
                                pulse_after};
    for (const auto &list : std::vector<std::vector<double>>{pgas, sweep, shaking.heights, pulse_heights})
      {
        entries.push_back(static_cast<double>(list.size()));
        entries.insert(entries.end(), list.begin(), list.end());
      }
    // The record itself (as read, before the scaling and the correction), its
    // correction and gravity.
    entries.push_back(baseline == dem::GroundMotion::Baseline::linear ? 1 : 0);
    entries.push_back(g);
    for (const auto &list : {record.time, record.acceleration})
      {
        entries.push_back(static_cast<double>(list.size()));
        entries.insert(entries.end(), list.begin(), list.end());
      }
    if (out.empty())
      deck.fail("output directory", "a folder name");
    deck.leave();
    std::filesystem::create_directories(plots ? std::filesystem::path(out) / "plots"
                                              : std::filesystem::path(out));

    // A run that diverges stops with a summary that says so.
    auto diverged = [&](const std::string &stage, const std::string &message) {
      return write_diverged_summary(out, "dam", stage, message, seconds_since(start));
    };
    auto bad = [&](const std::runtime_error &e) {
      return DeckError("bad deck " + deck.file() + ", section 'dam': " + e.what());
    };

    // A restart: the state of the last checkpoint, written by a run of the same entries.
    const std::string       state_file  = out + "/restart.state";
    const std::string       built_model = out + "/built.model";
    std::optional<DamState> restarted;
    if (restart && std::filesystem::exists(state_file))
      {
        try
          {
            restarted = read_state(state_file);
            if (restarted->entries != entries)
              throw std::runtime_error(state_file + " was written by a run of other entries");
            for (const auto &f : {built_model, out + "/" + restarted->model})
              if (!std::filesystem::exists(f))
                throw std::runtime_error("the checkpoint " + f + " is missing");
          }
        catch (const std::runtime_error &e)
          {
            throw DeckError("bad deck " + deck.file() + ", section 'dam', key 'restart': " + e.what());
          }
        std::cout << "dam: restart from " << restarted->model << " (" << restarted->done.size()
                  << " shakings done)\n"
                  << std::flush;
      }
    DamState state;
    state.entries = entries;

    // The build (on a restart, the built model).
    dem::Simulation<2> sim(settings);
    sim.materials = materials;
    BuiltDam built;
    if (restarted)
      {
        sim.restore_checkpoint(built_model);
        built       = restarted->built;
        state.done  = restarted->done;
        state.pulse = restarted->pulse;
      }
    else
      try
        {
          built = build_dem_dam(sim, section, spec.particle_material, spec.wall_material, build,
                                [&](const std::string &line) {
                                  std::cout << "dam: " << line << " (" << std::fixed << std::setprecision(0)
                                            << seconds_since(start) << " s)\n"
                                            << std::defaultfloat << std::setprecision(6) << std::flush;
                                });
        }
      catch (const dem::DivergenceError &e)
        {
          return diverged("build", e.what());
        }
      catch (const std::runtime_error &e)
        {
          throw bad(e);
        }
    const double build_time = restarted ? restarted->build_time : seconds_since(start);
    state.built             = built;
    state.build_time        = build_time;
    std::cout << "dam: built: " << built.n_particles << " discs (" << built.n_trimmed
              << " trimmed), porosity " << built.porosity << ", H / d50 = " << section.height / diameter
              << " (" << build_time << " s)\n"
              << std::flush;
    if (!restarted)
      {
        dem::io::write_particle_vtu(out + "/dam.vtu", sim.particles);
        sim.save_checkpoint(built_model);
      }
    shaking.porosity = built.porosity;
    {
      // The samples are whole steps apart: the filter's Nyquist frequency is theirs.
      const double spacing = std::max(1.0, std::round(shaking.sample_interval / sim.time_step())) *
                             sim.time_step();
      if (!(cutoff * 2 * spacing < 1))
        throw DeckError("bad deck " + deck.file() +
                        ", section 'dam', key 'filter cut-off': expected below the "
                        "Nyquist frequency " +
                        std::to_string(0.5 / spacing) + " Hz of the samples, " + std::to_string(spacing) +
                        " s apart (whole time steps)");
    }

    // The initial stress on the axis.
    const auto stress = axis_stress_profile(sim, section, built.bulk_density, g, profile_points,
                                            shaking.radius);
    dem::io::write_file_atomically(
        out + "/stress_profile.csv",
        slope::stress_profile_rows(stress,
                                   "demfem dam: stress on the axis after the build "
                                   "(compression positive), the geostatic vertical "
                                   "stress gamma (H - y), K = sxx / syy",
                                   "geostatic"));

    // The down-hole test: the dam's shear-wave velocity from a pulse's travel time.
    std::optional<PulseTest> pulse = state.pulse;
    if (pulse_frequency > 0)
      {
        try
          {
            if (!pulse)
              {
                auto settings    = shaking;
                settings.after   = pulse_after;
                settings.heights = pulse_heights;
                pulse = pulse_test(sim, section, pulse_frequency, pulse_peak * dem::standard_gravity,
                                   settings);
              }
          }
        catch (const dem::DivergenceError &e)
          {
            return diverged("pulse test", e.what());
          }
        catch (const std::runtime_error &e)
          {
            throw bad(e);
          }
        std::ostringstream o;
        o.precision(9);
        o << "# demfem dam: the down-hole test, arrival of a quarter of the base's peak velocity; V_s = "
          << pulse->shear_wave_velocity << " m/s\nheight [m],arrival [s]\n";
        for (std::size_t k = 0; k < pulse->heights.size(); ++k)
          o << pulse->heights[k] << "," << pulse->arrivals[k] << "\n";
        dem::io::write_file_atomically(out + "/pulse_arrivals.csv", o.str());
        dem::io::write_file_atomically(out + "/pulse_history.csv",
                                       history_rows(
                                           process(pulse_peak, pulse->r, cutoff, 0.2, 0.8 * cutoff)));
        if (!pulse->unreached.empty())
          throw DeckError("bad deck " + deck.file() +
                          ", section 'dam', key 'time after the pulse': the pulse did "
                          "not reach the " +
                          pulse->unreached +
                          " with a quarter of the base's peak velocity (see "
                          "pulse_history.csv); a longer time, or a lower 'pulse frequency'");
        std::cout << "dam: pulse test: V_s = " << pulse->shear_wave_velocity << " +- " << pulse->fit_error
                  << " m/s, shear-beam period " << section.shear_beam_period(pulse->shear_wave_velocity)
                  << " s\n"
                  << std::flush;
      }

    state.pulse = pulse;
    // The shakings in order (the sweep first, where there is one): each from
    // the built dam, or on a restart from its checkpoint, or, done before
    // the checkpoint, as it was (its files are written).
    std::size_t phase            = 0;
    const auto  every_checkpoint = static_cast<std::size_t>(
        std::lround(checkpoint_interval / shaking.sample_interval));
    auto checkpoint = [&](const ShakeResult &r) {
      // Each shaking starts from the built model's step count: the name holds the shaking too.
      const std::string model = "restart_" + std::to_string(phase + 1) + "_" + std::to_string(sim.n_steps()) +
                                ".model";
      const std::string last = state.model;
      sim.save_checkpoint(out + "/" + model);
      state.current = r;
      state.model   = model;
      dem::io::write_file_atomically(state_file, write_state(state));
      if (!last.empty() && last != model)
        std::filesystem::remove(out + "/" + last);
      std::cout << "dam: checkpoint at t = " << r.time.back() << " s of shaking " << phase + 1 << " ("
                << model << ")\n"
                << std::flush;
    };
    // True where the shaking `phase` was done before a restart.
    auto reused     = [&] { return restarted && phase < restarted->done.size(); };
    auto shake_once = [&](const dem::GroundMotion &motion, const std::string &label) {
      if (reused())
        return restarted->done[phase];
      const bool resumed = restarted && phase == restarted->done.size();
      sim.restore_checkpoint(resumed ? out + "/" + restarted->model : built_model);
      // The time left from the share of the shaking this run did: the clock
      // starts at the first report (a resumed shaking starts part done).
      std::optional<StageClock> clock;
      auto                      progress = [&](const double t, const double T, const double) {
        const double share = std::clamp(t / T, 0.0, 1.0);
        if (!clock)
          clock.emplace(share);
        static auto last = std::chrono::steady_clock::now();
        if (seconds_since(last) >= 10)
          {
            last = std::chrono::steady_clock::now();
            std::cout << "dam: " << label << " | t = " << std::fixed << std::setprecision(2) << t << " of "
                      << T << " s | " << std::defaultfloat << std::setprecision(6)
                      << clock->report(
                                                  {"dam: " + label, share, -1, sim.n_steps(), sim.time(), sim.unbalanced_ratio()})
                      << std::endl;
          }
      };
      auto r = shake(sim, section, motion, shaking, progress, checkpoint, every_checkpoint,
                     resumed ? &restarted->current : nullptr);
      state.done.push_back(r);
      return r;
    };

    // The sine sweep: the dam's own frequency from the crest over the base.
    std::optional<Shaking> swept;
    if (!sweep.empty())
      {
        try
          {
            const dem::GroundMotion motion(dem::sine_sweep(sweep[0], sweep[1], sweep_duration),
                                           sweep_peak * dem::standard_gravity);
            swept = process(sweep_peak, shake_once(motion, "sine sweep"), cutoff, sweep[0], sweep[1]);
          }
        catch (const dem::DivergenceError &e)
          {
            return diverged("sine sweep", e.what());
          }
        catch (const std::runtime_error &e)
          {
            throw bad(e);
          }
        ++phase;
        dem::io::write_file_atomically(out + "/sweep_transfer.csv",
                                       transfer_rows(swept->transfer, "the sine sweep's crest over base "
                                                                      "amplitude spectra"));
        dem::io::write_file_atomically(out + "/sweep_history.csv", history_rows(*swept));
        std::cout << "dam: sine sweep: fundamental frequency " << swept->transfer.fundamental
                  << " Hz (period " << 1 / swept->transfer.fundamental << " s)\n"
                  << std::flush;
      }

    // The earthquake at each peak acceleration, from the same built dam.
    std::vector<Shaking> shakings;
    {
      const dem::GroundMotion unit(record, 0, baseline);
      const dem::GroundMotion raw(record, 0, dem::GroundMotion::Baseline::none);
      std::ostringstream      o;
      o.precision(9);
      o << "# demfem dam: the record scaled to 1 g peak, as recorded and baseline corrected\n"
        << "time [s],acceleration [g],corrected acceleration [g],corrected velocity [m/s per g],corrected "
           "displacement [m per g],uncorrected velocity [m/s per g],uncorrected displacement [m per g]\n";
      const double s = 1 / unit.peak_acceleration();
      for (std::size_t k = 0; k < unit.times().size(); ++k)
        o << unit.times()[k] << "," << raw.accelerations()[k] * s << "," << unit.accelerations()[k] * s << ","
          << unit.velocities()[k] * s * dem::standard_gravity << ","
          << unit.displacements()[k] * s * dem::standard_gravity << ","
          << raw.velocities()[k] * s * dem::standard_gravity << ","
          << raw.displacements()[k] * s * dem::standard_gravity << "\n";
      dem::io::write_file_atomically(out + "/record.csv", o.str());
    }
    for (const double pga : pgas)
      {
        const std::string folder = out + "/" + pga_name(pga);
        std::filesystem::create_directories(folder);
        try
          {
            const dem::GroundMotion motion(record, pga * dem::standard_gravity, baseline);
            std::ostringstream      label;
            label << "shaking at " << pga << " g";
            // A record has little energy above some Hz: the ratio there is of noise.
            shakings.push_back(process(pga, shake_once(motion, label.str()), cutoff, 0.2, 0.5 * cutoff, 0.1));
          }
        catch (const dem::DivergenceError &e)
          {
            return diverged(pga_name(pga), e.what());
          }
        catch (const std::runtime_error &e)
          {
            throw bad(e);
          }
        const Shaking &s = shakings.back();
        if (reused())
          {
            ++phase;
            continue;
          }
        ++phase;
        dem::io::write_file_atomically(folder + "/history.csv", history_rows(s));
        dem::io::write_file_atomically(
            folder + "/displacement.csv",
            displacement_rows("demfem dam: every disc's start and displacement relative to the base "
                              "after the shaking",
                              s.r.start_positions, sim.particles.radius, s.r.displacement));
        dem::io::write_file_atomically(folder + "/transfer.csv",
                                       transfer_rows(s.transfer, "the record's crest over base amplitude "
                                                                 "spectra"));
        dem::io::write_particle_vtu(folder + "/after.vtu", sim.particles);
        dem::io::write_file_atomically(folder + "/summary.json",
                                       "{\n  \"study\": \"dam\",\n  \"status\": \"done\",\n" +
                                           shaking_json(s, section, "  ") + "\n}\n");
        std::cout << "dam: " << pga << " g: crest " << s.peaks.back() / s.base_peak
                  << " x the base's peak acceleration, settlement "
                  << 100 * s.crest_settlement / section.height << " % of the height, horizontal "
                  << s.crest_horizontal << " m, " << s.r.sliding.size() << " discs moved (" << s.r.wall_clock
                  << " s)\n"
                  << std::flush;
      }

    // The summary.
    std::ostringstream json;
    json << "{\n  \"study\": \"dam\",\n  \"status\": \"done\",\n  \"model\": \"dem\",\n  \"dimension\": 2,\n"
         << "  \"height [m]\": " << json_number(section.height) << ",\n"
         << "  \"crest width [m]\": " << json_number(section.crest_width) << ",\n"
         << "  \"upstream slope [H per V]\": " << json_number(section.upstream_slope) << ",\n"
         << "  \"downstream slope [H per V]\": " << json_number(section.downstream_slope) << ",\n"
         << "  \"discs\": " << built.n_particles << ",\n"
         << "  \"discs trimmed\": " << built.n_trimmed << ",\n"
         << "  \"discs distributed\": " << built.n_distributed << ",\n"
         << "  \"mass trimmed [kg/m]\": " << json_number(built.mass_trimmed) << ",\n"
         << "  \"mass [kg/m]\": " << json_number(built.mass) << ",\n"
         << "  \"porosity\": " << json_number(built.porosity) << ",\n"
         << "  \"bulk density [kg/m^3]\": " << json_number(built.bulk_density) << ",\n"
         << "  \"height over d50\": " << json_number(section.height / diameter) << ",\n"
         << "  \"lifts\": [";
    for (std::size_t k = 0; k < built.lifts.size(); ++k)
      json << (k ? ", " : "") << "{\"discs in the lift\": " << built.lifts[k].n_particles
           << ", \"top [m]\": " << json_number(built.lifts[k].top)
           << ", \"compacted top [m]\": " << json_number(built.lifts[k].compacted) << "}";
    json << "],\n  \"build steps\": " << built.steps << ",\n"
         << "  \"build wall clock [s]\": " << json_number(build_time) << ",\n"
         << "  \"initial stress on the axis\": [";
    for (std::size_t k = 0; k < stress.size(); ++k)
      json << (k ? ", " : "") << "{\"y [m]\": " << json_number(stress[k].y)
           << ", \"syy [Pa]\": " << json_number(stress[k].syy)
           << ", \"sxx [Pa]\": " << json_number(stress[k].sxx)
           << ", \"K\": " << json_number(stress[k].syy != 0 ? stress[k].sxx / stress[k].syy : 0)
           << ", \"geostatic [Pa]\": " << json_number(stress[k].geostatic) << "}";
    json << "],\n";
    if (pulse)
      json << "  \"pulse frequency [Hz]\": " << json_number(pulse->frequency) << ",\n"
           << "  \"shear wave velocity [m/s]\": " << json_number(pulse->shear_wave_velocity) << ",\n"
           << "  \"shear wave velocity error [m/s]\": " << json_number(pulse->fit_error) << ",\n"
           << "  \"shear modulus [Pa]\": "
           << json_number(built.bulk_density * pulse->shear_wave_velocity * pulse->shear_wave_velocity)
           << ",\n"
           << "  \"shear-beam period [s]\": "
           << json_number(section.shear_beam_period(pulse->shear_wave_velocity)) << ",\n";
    if (swept)
      {
        json << "  \"sweep fundamental frequency [Hz]\": " << json_number(swept->transfer.fundamental)
             << ",\n"
             << "  \"sweep fundamental period [s]\": " << json_number(1 / swept->transfer.fundamental)
             << ",\n"
             << "  \"sweep highest peak [Hz]\": " << json_number(swept->transfer.peak_frequency) << ",\n"
             << "  \"sweep peak ratio\": " << json_number(swept->transfer.peak_ratio) << ",\n";
        if (pulse)
          json << "  \"sweep over shear-beam period\": "
               << json_number(1 / swept->transfer.fundamental /
                              section.shear_beam_period(pulse->shear_wave_velocity))
               << ",\n";
      }
    json << "  \"restarted from a checkpoint\": " << (restarted ? "true" : "false") << ",\n"
         << "  \"record\": " << json_string(record_file) << ",\n"
         << "  \"shakings\": [";
    for (std::size_t k = 0; k < shakings.size(); ++k)
      json << (k ? "," : "") << "\n    {\n" << shaking_json(shakings[k], section, "      ") << "\n    }";
    json << (shakings.empty() ? "" : "\n  ") << "],\n"
         << "  \"wall clock [s]\": " << json_number(seconds_since(start)) << "\n}\n";
    dem::io::write_file_atomically(out + "/summary.json", json.str());
    // The run is done: its checkpoints go.
    std::error_code ignored;
    std::filesystem::remove(state_file, ignored);
    std::filesystem::remove(built_model, ignored);
    for (const auto &e : std::filesystem::directory_iterator(out, ignored))
      if (e.path().filename().string().rfind("restart_", 0) == 0 && e.path().extension() == ".model")
        std::filesystem::remove(e.path(), ignored);
    std::cout << "results in " << out << "/\n";
    if (plots)
      run_plot_script("plot_dam.py", {out});
    return 0;
  }
} // namespace studies
