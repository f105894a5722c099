#include <dem/io/atomic_file.h>
#include <dem/io/particle_vtu.h>
#include <studies/common/json.h>
#include <studies/common/model_sections.h>
#include <studies/common/plot_script.h>
#include <studies/common/progress.h>
#include <studies/far_field/far_field_common.h>
#include <studies/slope/dem_slope.h>
#include <studies/slope/slope_entries.h>
#include <studies/slope_sliding/slope_calibration.h>
#include <studies/tunnel/trapdoor.h>
#include <studies/tunnel/trapdoor_study.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

namespace studies
{
  namespace
  {
    using far_field::seconds_since;
    using namespace studies::tunnel;

    /// "h_over_b_2.0" for 2: the name of a layer's files.
    std::string layer_name(const double ratio)
    {
      char s[32];
      std::snprintf(s, sizeof s, "h_over_b_%.1f", ratio);
      return s;
    }

    /// What one layer's trapdoor measured, with Terzaghi's value beside it.
    struct Layer
    {
      double            ratio = 0, height = 0;
      slope::BuiltSlope built;
      double            unit_weight = 0; ///< of the layer, its mass over its area times g [N/m^3]
      TrapdoorResult    r;
      double            k = 0, terzaghi = 0;
      double            wall_clock = 0;
    };
  } // namespace

  void declare_trapdoor_study(Deck &deck, const StudySetup &setup)
  {
    declare_model_sections(deck, setup.dimension, setup.names.materials);
    deck.enter("trapdoor");
    deck.declare("half width", "1", Double(1e-6, max_double), "m", "Half width B of the trapdoor.");
    deck.declare("side distance", "3", Double(1, 1000), "half widths",
                 "From each edge of the trapdoor to the side wall of the box.");
    deck.declare("heights over half width", "1, 2, 4", dealii::Patterns::List(Double(0.1, 1000)), "-",
                 "Heights H / B of the layers, each built and tested on its own.");
    declare_specimen_entries(deck, "0.04", "0.06", "base (beside and of the trapdoor) and the side walls");
    declare_distribution_entries(deck, "0.16", "of the deposit");
    slope::declare_dem_slope_settings(deck, "1.15", "the layer's height", "each settling");
    deck.declare("trapdoor velocity", "0.05", Double(1e-9, max_double), "m/s",
                 "Velocity of the trapdoor going down: slow enough that the layer follows quasi-statically.");
    deck.declare("trapdoor travel", "3", Double(1e-3, 1000), "mean diameters",
                 "How far the trapdoor goes down.");
    deck.declare("record interval", "0.02", Double(1e-6, 1000), "mean diameters",
                 "Travel between records of the load (the mean over the steps between them).");
    deck.declare("arching k", "one", Selection("one|measured|krynine|jaky|rankine active"), "",
                 "The lateral stress ratio K of Terzaghi's formula: one (what Terzaghi measured over the "
                 "trapdoor), the layer's own sxx / syy over the trapdoor at rest (a circle at half its "
                 "height), Krynine's (1 - sin^2 phi) / (1 + sin^2 phi), Jaky's 1 - sin phi, or Rankine's "
                 "active.");
    deck.declare("friction angle", "0", Double(0, 89), "deg",
                 "phi of Terzaghi's formula (0: from biaxial tests of the layer's discs and material).");
    deck.declare("friction angle of", "peak", Selection("peak|critical state"), "",
                 "Which Mohr-Coulomb fit of the biaxial tests gives phi.");
    slope::declare_calibration_entries(deck, "the tallest layer's height");
    deck.declare("calibration porosity", "0.2", Double(0.01, 0.99), "-",
                 "Porosity the biaxial specimens are distributed at (then consolidated without friction).");
    deck.declare("output directory", "results/trapdoor", Anything(), "", "Folder of the results.");
    deck.declare("plots", "true", dealii::Patterns::Bool(), "",
                 "Draw the figures (scripts/plot_trapdoor.py).");
    deck.leave();
  }

  int run_trapdoor_study_2d(Deck &deck, const StudySetup &setup)
  {
    const auto                 start = std::chrono::steady_clock::now();
    dem::SimulationSettings<2> settings;
    const double               g = read_standing_simulation(deck, settings, "the layer");
    std::vector<dem::Material> materials;
    const MaterialTable        table = read_material_sections(deck, setup.names.materials, materials);
    deck.enter("trapdoor");
    const double              B        = deck.get_double("half width");
    const double              side     = deck.get_double("side distance") * B;
    const auto                ratios   = deck.get_numbers("heights over half width");
    const SpecimenEntries     spec     = read_specimen_entries(deck, table);
    const DistributionEntries dist     = read_distribution_entries(deck);
    slope::DemSlopeSettings   build    = slope::read_dem_slope_settings(deck, spec, spec.radii, dist, g);
    const double              diameter = build.radii.minimum + build.radii.maximum;
    if (B < 3 * diameter)
      deck.fail("half width", "a trapdoor at least six mean diameters wide (a half width of " +
                                  std::to_string(3 * diameter) + " m or more)");
    if (ratios.empty())
      deck.fail("heights over half width", "at least one layer");
    for (std::size_t k = 0; k < ratios.size(); ++k)
      {
        if (ratios[k] * B < 4 * diameter)
          deck.fail("heights over half width", "layers at least four mean diameters high");
        for (std::size_t j = 0; j < k; ++j)
          if (layer_name(ratios[j]) == layer_name(ratios[k]))
            deck.fail("heights over half width", "ratios that differ in the first decimal");
      }
    TrapdoorSettings door;
    door.half_width        = B;
    door.velocity          = deck.get_double("trapdoor velocity");
    door.displacement      = deck.get_double("trapdoor travel") * diameter;
    door.interval          = deck.get_double("record interval") * diameter;
    door.equilibrium_ratio = build.equilibrium_ratio;
    door.max_settle_steps  = build.max_settle_steps;
    if (door.interval > door.displacement)
      deck.fail("record interval", "an interval within the travel");
    const std::string          k_name      = deck.get("arching k");
    double                     phi         = deck.get_double("friction angle");
    const bool                 critical    = deck.get("friction angle of") == "critical state";
    const double               density     = materials.at(spec.particle_material).density;
    const double               tallest     = *std::max_element(ratios.begin(), ratios.end()) * B;
    slope::CalibrationSettings calibration = slope::read_calibration_entries(
        deck, build.radii, diameter, deck.get_double("calibration porosity"), build.seed, density,
        density * g * (1 - build.porosity) * 0.5 * tallest);
    calibration.frictions   = {materials.at(spec.particle_material).friction};
    const std::string out   = deck.get("output directory");
    const bool        plots = deck.get_bool("plots");
    if (out.empty())
      deck.fail("output directory", "a folder name");
    deck.leave();
    std::filesystem::create_directories(plots ? std::filesystem::path(out) / "plots"
                                              : std::filesystem::path(out));
    auto say = [](const std::string &line) { std::cout << "trapdoor: " << line << "\n" << std::flush; };

    // phi from the material's own biaxial tests.
    slope::CalibrationRow row;
    const bool            calibrated = phi == 0;
    if (calibrated)
      {
        try
          {
            row = slope::calibrate(out + "/calibration", settings.contact_law, settings.local_damping,
                                   materials.at(spec.particle_material), calibration)
                      .front();
          }
        catch (const std::runtime_error &e)
          {
            throw DeckError("bad deck " + deck.file() +
                            ", section 'trapdoor', key 'calibration pressures': " + e.what());
          }
        phi = critical ? row.critical_angle : row.peak_angle;
        std::ostringstream m;
        m << "biaxial tests: peak phi " << row.peak_angle << " deg (c " << row.peak_cohesion
          << " Pa), critical-state phi " << row.critical_angle << " deg; Terzaghi's formula takes " << phi
          << " deg";
        say(m.str());
      }

    std::vector<Layer> layers;
    for (const double ratio : ratios)
      {
        Layer l;
        l.ratio                        = ratio;
        l.height                       = ratio * B;
        const auto         layer_start = std::chrono::steady_clock::now();
        dem::Simulation<2> sim(settings);
        sim.materials = materials;
        const slope::SlopeProfile profile({{-B - side, l.height}, {B + side, l.height}}, 0);
        try
          {
            l.built = slope::build_dem_slope(sim, profile, spec.particle_material, spec.wall_material, build,
                                             say);
            l.unit_weight = l.built.mass * g / profile.area();
            // The clock starts at the first report: lower_trapdoor() settles the layer first.
            std::optional<StageClock> clock;
            l.r = lower_trapdoor(sim, l.height, door, [&](const double travel) {
              const double share = travel / door.displacement;
              if (!clock)
                clock.emplace(share);
              const std::string done = clock->report({layer_name(ratio) + ": lowering the trapdoor", share,
                                                      -1, sim.n_steps(), sim.time(), sim.unbalanced_ratio()});
              char              line[200];
              std::snprintf(line, sizeof line, "H / B = %.1f: travel %.4f of %.4f m | %s", ratio, travel,
                            door.displacement, done.c_str());
              say(line);
            });
          }
        catch (const dem::DivergenceError &e)
          {
            return write_diverged_summary(out, "trapdoor", layer_name(ratio), e.what(), seconds_since(start));
          }
        catch (const std::runtime_error &e)
          {
            throw DeckError("bad deck " + deck.file() + ", section 'trapdoor': " + e.what());
          }
        l.k          = k_name == "measured" ? l.r.k_at_rest : arching_k(k_name, phi);
        l.terzaghi   = terzaghi_arching_stress(l.unit_weight, B, l.height, l.k, phi);
        l.wall_clock = seconds_since(layer_start);
        std::ostringstream h;
        h.precision(9);
        h << "# demfem trapdoor: H / B = " << ratio
          << ", the mean vertical stress on the trapdoor and on the base "
          << "within B beside it since the last record; gamma H = " << l.unit_weight * l.height
          << " Pa, Terzaghi's " << l.terzaghi << " Pa (K = " << l.k << ", phi = " << phi << " deg)\n"
          << "travel [m],trapdoor stress [Pa],beside stress [Pa],trapdoor over gamma H [-],trapdoor over "
             "Terzaghi [-]\n";
        for (std::size_t k = 0; k < l.r.displacement.size(); ++k)
          h << l.r.displacement[k] << "," << l.r.door[k] << "," << l.r.beside[k] << ","
            << l.r.door[k] / (l.unit_weight * l.height) << "," << l.r.door[k] / l.terzaghi << "\n";
        dem::io::write_file_atomically(out + "/" + layer_name(ratio) + ".csv", h.str());
        dem::io::write_particle_vtu(out + "/" + layer_name(ratio) + ".vtu", sim.particles);
        std::ostringstream m;
        m << "H / B = " << ratio << ": " << l.built.n_particles << " discs; at rest " << l.r.at_rest
          << " Pa (gamma H = " << l.unit_weight * l.height << "), least " << l.r.minimum << " Pa at "
          << l.r.at_minimum << " m, Terzaghi " << l.terzaghi << " Pa (" << l.wall_clock << " s)";
        say(m.str());
        layers.push_back(l);
      }

    std::ostringstream json;
    json << "{\n  \"study\": \"trapdoor\",\n  \"status\": \"done\",\n  \"model\": \"dem\",\n  \"dimension\": "
            "2,\n"
         << "  \"half width [m]\": " << json_number(B) << ",\n"
         << "  \"side distance [m]\": " << json_number(side) << ",\n"
         << "  \"half width over mean diameter\": " << json_number(B / diameter) << ",\n"
         << "  \"trapdoor travel [m]\": " << json_number(door.displacement) << ",\n"
         << "  \"friction angle from\": \""
         << (calibrated ? (critical ? "critical state" : "peak") : "the deck") << "\",\n";
    if (calibrated)
      json << "  \"biaxial peak friction angle [deg]\": " << json_number(row.peak_angle) << ",\n"
           << "  \"biaxial peak cohesion [Pa]\": " << json_number(row.peak_cohesion) << ",\n"
           << "  \"biaxial critical state friction angle [deg]\": " << json_number(row.critical_angle)
           << ",\n";
    json << "  \"friction angle [deg]\": " << json_number(phi) << ",\n"
         << "  \"arching k\": \"" << k_name << "\",\n"
         << "  \"layers\": [";
    for (std::size_t k = 0; k < layers.size(); ++k)
      {
        const auto  &l  = layers[k];
        const double gh = l.unit_weight * l.height;
        json << (k ? "," : "") << "\n    {\"height over half width\": " << json_number(l.ratio)
             << ", \"height [m]\": " << json_number(l.height) << ", \"discs\": " << l.built.n_particles
             << ", \"porosity\": " << json_number(l.built.porosity)
             << ", \"unit weight [N/m^3]\": " << json_number(l.unit_weight)
             << ", \"stress at rest [Pa]\": " << json_number(l.r.at_rest)
             << ", \"stress at rest over gamma H\": " << json_number(l.r.at_rest / gh)
             << ", \"k at rest\": " << json_number(l.r.k_at_rest) << ", \"k\": " << json_number(l.k)
             << ", \"least stress [Pa]\": " << json_number(l.r.minimum)
             << ", \"least stress over gamma H\": " << json_number(l.r.minimum / gh)
             << ", \"travel at the least stress [m]\": " << json_number(l.r.at_minimum)
             << ", \"final stress [Pa]\": " << json_number(l.r.final)
             << ", \"terzaghi stress [Pa]\": " << json_number(l.terzaghi)
             << ", \"terzaghi over gamma H\": " << json_number(l.terzaghi / gh)
             << ", \"least over terzaghi\": " << json_number(l.r.minimum / l.terzaghi)
             << ", \"final over terzaghi\": " << json_number(l.r.final / l.terzaghi)
             << ", \"steps\": " << l.r.steps << ", \"wall clock [s]\": " << json_number(l.wall_clock) << "}";
      }
    json << "\n  ],\n  \"wall clock [s]\": " << json_number(seconds_since(start)) << "\n}\n";
    dem::io::write_file_atomically(out + "/summary.json", json.str());
    std::cout << "results in " << out << "/\n";
    if (plots)
      run_plot_script("plot_trapdoor.py", {out});
    return 0;
  }
} // namespace studies
