#include <dem/io/atomic_file.h>
#include <dem/io/particle_vtu.h>
#include <dem/measure/force_chains.h>
#include <studies/common/bond_entries.h>
#include <studies/common/clump_entries.h>
#include <studies/common/csv_rows.h>
#include <studies/common/json.h>
#include <studies/common/model_sections.h>
#include <studies/common/plot_script.h>
#include <studies/common/study_state.h>
#include <studies/far_field/far_field_common.h>
#include <studies/run_monitor.h>
#include <studies/slope/dem_slope.h>
#include <studies/slope/slope_entries.h>
#include <studies/slope_sliding/slope_calibration.h>
#include <studies/tunnel/dem_tunnel.h>
#include <studies/tunnel/tunnel_study.h>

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

namespace studies
{
  namespace
  {
    using far_field::seconds_since;
    using namespace studies::tunnel;
    const std::string section_name = "tunnel excavation";
    /// A circle over the crown whose vertical stress fell below this share of
    /// its value at no release hangs on the arch.
    constexpr double arch_relief = 0.9;

    /// Groups of discs as their sizes, then their members, one after another.
    template <typename T>
    void put_groups(StateOut &o, const std::vector<std::vector<T>> &groups)
    {
      std::vector<std::size_t> sizes;
      std::vector<T>           members;
      for (const auto &g : groups)
        {
          sizes.push_back(g.size());
          members.insert(members.end(), g.begin(), g.end());
        }
      o << sizes << members;
    }
    template <typename T>
    std::vector<std::vector<T>> get_groups(StateIn &i)
    {
      std::vector<std::size_t> sizes;
      std::vector<T>           members;
      i >> sizes >> members;
      std::vector<std::vector<T>> groups;
      std::size_t                 at = 0;
      for (const auto n : sizes)
        {
          if (at + n > members.size())
            i.fail("groups of as many members as their sizes");
          groups.emplace_back(members.begin() + at, members.begin() + at + n);
          at += n;
        }
      return groups;
    }

    /// A stage's result in a state file, exactly.
    void put(StateOut &o, const Stage &s)
    {
      o << s.release << s.steps << s.ratio << (s.at_rest ? 1 : 0) << s.surface << s.subsurface
        << s.trough.maximum << s.trough.width << s.trough.centre << s.trough.rms << s.trough.iterations
        << (s.trough.converged ? 1 : 0) << (s.fitted ? 1 : 0) << s.trough_area << s.side_settlement
        << s.tunnel_loss << s.crown << s.invert << s.springline << s.lining_load << s.lining_contacts
        << s.lattice << s.circles.size();
      for (const auto &c : s.circles)
        o << c.name << c.centre[0] << c.centre[1] << c.radial << c.hoop << c.shear << c.porosity << c.rotation
          << c.n_particles;
    }
    Stage get_stage(StateIn &i)
    {
      Stage       s;
      int         at_rest = 0, converged = 0, fitted = 0;
      std::size_t n = 0;
      i >> s.release >> s.steps >> s.ratio >> at_rest >> s.surface >> s.subsurface >> s.trough.maximum >>
          s.trough.width >> s.trough.centre >> s.trough.rms >> s.trough.iterations >> converged >> fitted >>
          s.trough_area >> s.side_settlement >> s.tunnel_loss >> s.crown >> s.invert >> s.springline >>
          s.lining_load >> s.lining_contacts >> s.lattice >> n;
      s.at_rest          = at_rest;
      s.trough.converged = converged;
      s.fitted           = fitted;
      s.circles.resize(n);
      for (auto &c : s.circles)
        i >> c.name >> c.centre[0] >> c.centre[1] >> c.radial >> c.hoop >> c.shear >> c.porosity >>
            c.rotation >> c.n_particles;
      return s;
    }

    /// What a restart needs: the entries, the build, the in-situ stress,
    /// the excavation and its gauges, the stages done and the model after
    /// the last of them.
    struct TunnelState
    {
      std::vector<double>             entries;
      slope::BuiltSlope               built;
      std::size_t                     n_bonds    = 0;
      double                          build_time = 0;
      std::vector<slope::StressPoint> stress;
      Excavation                      excavation;
      Gauges                          gauges;
      std::vector<dem::Vector<2>>     start;  ///< every disc's position at the excavation
      std::vector<Stage>              stages; ///< the first at no release
      std::string                     model;
    };

    std::string write_state(const TunnelState &t)
    {
      StateOut o;
      o << std::string("tunnel-restart-2") << t.model << t.entries << t.build_time << t.n_bonds;
      const auto &b = t.built;
      o << b.n_distributed << b.n_cut << b.n_particles << b.mass_distributed << b.mass_cut << b.mass
        << b.relaxation_steps << b.deposit_steps << b.cut_steps << b.deposit_ratio << b.ratio << b.porosity
        << b.layer_base << b.layer_particles << b.n_coarse << t.stress.size();
      for (const auto &p : t.stress)
        o << p.y << p.sxx << p.syy << p.sxy << p.geostatic << p.n_particles;
      const auto &e = t.excavation;
      o << e.n_removed << e.mass_removed << e.supported << flat(e.force) << e.moment << e.lining_radius
        << e.lining_walls;
      const auto &g = t.gauges;
      put_groups(o, g.surface);
      put_groups(o, g.surface_start_y);
      o << flat(g.surface_start);
      put_groups(o, g.subsurface);
      put_groups(o, g.subsurface_start_y);
      o << flat(g.subsurface_start) << g.subsurface_y << g.boundary << flat(g.boundary_start)
        << g.boundary_angle << flat(t.start) << t.stages.size();
      for (const auto &s : t.stages)
        put(o, s);
      return o.str();
    }

    TunnelState read_state(const std::string &file)
    {
      StateIn     i = open_state(file, "tunnel-restart-2");
      TunnelState t;
      auto       &b = t.built;
      std::size_t n = 0;
      i >> t.model >> t.entries >> t.build_time >> t.n_bonds >> b.n_distributed >> b.n_cut >> b.n_particles >>
          b.mass_distributed >> b.mass_cut >> b.mass >> b.relaxation_steps >> b.deposit_steps >>
          b.cut_steps >> b.deposit_ratio >> b.ratio >> b.porosity >> b.layer_base >> b.layer_particles >>
          b.n_coarse >> n;
      t.stress.resize(n);
      for (auto &p : t.stress)
        i >> p.y >> p.sxx >> p.syy >> p.sxy >> p.geostatic >> p.n_particles;
      auto               &e = t.excavation;
      std::vector<double> force, surface, subsurface, boundary;
      i >> e.n_removed >> e.mass_removed >> e.supported >> force >> e.moment >> e.lining_radius >>
          e.lining_walls;
      e.force           = vectors(force);
      auto &g           = t.gauges;
      g.surface         = get_groups<std::size_t>(i);
      g.surface_start_y = get_groups<double>(i);
      i >> surface;
      g.subsurface         = get_groups<std::size_t>(i);
      g.subsurface_start_y = get_groups<double>(i);
      std::vector<double> start;
      i >> subsurface >> g.subsurface_y >> g.boundary >> boundary >> g.boundary_angle >> start >> n;
      t.start            = vectors(start);
      g.surface_start    = vectors(surface);
      g.subsurface_start = vectors(subsurface);
      g.boundary_start   = vectors(boundary);
      for (std::size_t k = 0; k < n; ++k)
        t.stages.push_back(get_stage(i));
      return t;
    }

    /// "stage_03" for 3: the name of a stage's files.
    std::string stage_name(const std::size_t k)
    {
      char s[32];
      std::snprintf(s, sizeof s, "stage_%02zu", k);
      return s;
    }

    /// The history, the troughs and the circles of the stages so far.
    void write_stage_files(const std::string &out, const TunnelGround &ground, const TunnelState &t,
                           const double circle_radius, const double threshold)
    {
      const auto        &g     = t.gauges;
      const double       area  = M_PI * ground.radius() * ground.radius();
      const Stage       &first = t.stages.front();
      std::ostringstream h, trough, sub, circles;
      h.precision(9);
      trough.precision(9);
      sub.precision(9);
      circles.precision(9);
      h << "# demfem tunnel excavation: the end of each stage of the release (settlement down positive; the "
           "ground loss is the trough's area over the tunnel's)\n"
        << "stage,release [-],steps,unbalanced ratio,at rest,maximum settlement [m],trough width i "
           "[m],trough "
           "centre [m],K = i / z0 [-],fitted trough area [m^2/m],trough area [m^2/m],ground loss [%],tunnel "
           "loss [m^2/m],tunnel loss [%],side settlement [m],crown settlement [m],invert heave "
           "[m],springline "
           "convergence [m],loosened height over D [-],arch height over D [-],lining load [N/m],lining "
           "contacts,ground volume change [m^2/m],ground volume change from porosity [m^2/m]\n";
      trough << "# demfem tunnel excavation: surface settlement (down positive) at each gauge and the fitted "
                "Gaussian\nstage,release [-],x [m],settlement [m],fitted [m]\n";
      sub << "# demfem tunnel excavation: settlement of the subsurface line at y = " << g.subsurface_y
          << " m\nstage,release [-],x [m],settlement [m]\n";
      circles
          << "# demfem tunnel excavation: measurement circles of radius " << circle_radius
          << " m round the opening (stress in the polar frame of the axis, compression positive; rotation "
             "of the major principal stress from the vertical)\n"
          << "stage,release [-],circle,x [m],y [m],radial stress [Pa],hoop stress [Pa],shear stress "
             "[Pa],porosity [-],porosity change [-],rotation [deg],radial stress over no release [-],discs\n";
      for (std::size_t k = 0; k < t.stages.size(); ++k)
        {
          const Stage &s = t.stages[k];
          h << k << "," << s.release << "," << s.steps << "," << s.ratio << "," << (s.at_rest ? 1 : 0) << ","
            << (s.fitted ? s.trough.maximum : 0) << "," << (s.fitted ? s.trough.width : 0) << ","
            << (s.fitted ? s.trough.centre : 0) << ","
            << (s.fitted ? s.trough.width / ground.axis_depth() : 0) << ","
            << (s.fitted ? s.trough.volume() : 0) << "," << s.trough_area << "," << 100 * s.trough_area / area
            << "," << s.tunnel_loss << "," << 100 * s.tunnel_loss / area << "," << s.side_settlement << ","
            << s.crown << "," << s.invert << "," << s.springline << ","
            << loosened_height(ground, s, first, threshold, circle_radius) / ground.diameter << ","
            << arch_height(ground, s, first, arch_relief, circle_radius) / ground.diameter << ","
            << s.lining_load << "," << s.lining_contacts << "," << s.tunnel_loss - s.trough_area << ","
            << lattice_dilation(s, first, circle_radius) << "\n";
          for (std::size_t j = 0; j < g.surface.size(); ++j)
            {
              const double x = g.surface_start[j][0];
              trough << k << "," << s.release << "," << x << "," << s.surface[j] << ","
                     << (s.fitted ? s.trough.at(x) : 0) << "\n";
              sub << k << "," << s.release << "," << g.subsurface_start[j][0] << "," << s.subsurface[j]
                  << "\n";
            }
          for (std::size_t j = 0; j < s.circles.size(); ++j)
            {
              const auto &c = s.circles[j];
              circles << k << "," << s.release << "," << c.name << "," << c.centre[0] << "," << c.centre[1]
                      << "," << c.radial << "," << c.hoop << "," << c.shear << "," << c.porosity << ","
                      << c.porosity - first.circles[j].porosity << "," << c.rotation << ","
                      << c.radial / first.circles[j].radial << "," << c.n_particles << "\n";
            }
        }
      dem::io::write_file_atomically(out + "/history.csv", h.str());
      dem::io::write_file_atomically(out + "/trough.csv", trough.str());
      dem::io::write_file_atomically(out + "/subsurface.csv", sub.str());
      dem::io::write_file_atomically(out + "/circles.csv", circles.str());
    }

    /// The contacts within `reach` of the axis as segments with their normal force.
    void write_force_chains(const std::string &file, const dem::Simulation<2> &sim,
                            const TunnelGround &ground, const double reach)
    {
      const auto           chains = dem::force_chains(sim);
      const dem::Vector<2> axis(0, ground.axis_y());
      std::ostringstream   o;
      o.precision(7);
      o << "# demfem tunnel excavation: touching contacts within " << reach
        << " m of the axis (from the first centre to the second, or to a wall's contact point)\n"
        << "x1 [m],y1 [m],x2 [m],y2 [m],normal force [N]\n";
      for (std::size_t k = 0; k < chains.size(); ++k)
        if ((chains.from[k] - axis).norm() < reach)
          o << chains.from[k][0] << "," << chains.from[k][1] << "," << chains.to[k][0] << ","
            << chains.to[k][1] << "," << chains.normal_force[k] << "\n";
      dem::io::write_file_atomically(file, o.str());
    }
  } // namespace

  void declare_tunnel_excavation_study(Deck &deck, const StudySetup &setup)
  {
    declare_model_sections(deck, setup.dimension, setup.names.materials);
    deck.enter(section_name);
    deck.declare("diameter", "6", Double(1e-6, max_double), "m", "Diameter D of the tunnel.");
    deck.declare("cover", "6", Double(-max_double, max_double), "m",
                 "Cover C from the crown up to the level ground surface; above 0.");
    deck.declare("side distance", "4", Double(1, 1000), "diameters",
                 "From the axis to each side wall of the box: far enough that the sides do not change the "
                 "trough (the settlement there is reported).");
    deck.declare("depth below invert", "1.5", Double(0.5, 1000), "diameters",
                 "From the invert down to the rough, fixed base.");
    declare_specimen_entries(deck, "0.1", "0.15", "base and side walls and of the lining");
    declare_gradation_entries(deck);
    declare_distribution_entries(deck, "0.16", "of the deposit");
    slope::declare_dem_slope_settings(deck, "1.1", "the ground's height",
                                      "the settling of the deposit and of the cut ground");
    deck.declare("cobble diameter", "0", Double(0, max_double), "m",
                 "Discs of the ground under the cover layer of at least this diameter are cobbles, of "
                 "'cobble material' (a rolling resistance of their own for their angularity); 0: none.");
    deck.declare("cobble material", "", Anything(), "",
                 "The cobbles' material (empty: the particle material).");
    deck.declare("cobble shape", "disc", Selection("disc|clump"), "",
                 "disc: a cobble is a disc; clump: a rigid clump of 'cobble pebbles' (angular, elongated) "
                 "of its disc's area, centred on it and turned at random (docs/clumps.md).");
    deck.declare("cobble pebbles", "0, 0, 1; 0.9, 0.25, 0.7; -0.8, -0.15, 0.75", points_pattern(3, 0, 10000),
                 "m (any scale)",
                 "The cobbles' clump template, 'x, y, radius' per pebble separated by ';' (PFC clump "
                 "template; only the shape counts).");
    deck.enter("cover layer");
    deck.declare("thickness", "0", Double(0, max_double), "m",
                 "A layer at the top of the ground (a sand cover over the sandy-cobble ground), of its own "
                 "discs and material, deposited over the ground below; 0: one ground.");
    deck.declare("material", "", Anything(), "", "The layer's material (empty: the particle material).");
    declare_radius_entries(deck, "0.1", "0.15");
    declare_gradation_entries(deck);
    deck.leave();
    deck.declare("bonded", "false", dealii::Patterns::Bool(), "",
                 "Bond the built ground (a stiffer, cemented ground) with the bond entries.");
    declare_bond_entries(deck);
    deck.declare(
        "calibrate", "false", dealii::Patterns::Bool(), "",
        "Biaxial tests of the ground's discs (the gradation under the cover, all of the particle material) "
        "before the build: the peak and critical-state Mohr-Coulomb fits, E50 and Poisson's ratio in "
        "the summary, the strength and stiffness a continuum model of the same ground takes "
        "(calibration/).");
    slope::declare_calibration_entries(deck, "the ground's height");
    deck.declare("calibration porosity", "0.2", Double(0.01, 0.99), "-",
                 "Porosity the biaxial specimens are distributed at (then consolidated without friction).");
    deck.declare("release stages", "0.2, 0.4, 0.6, 0.8, 1", dealii::Patterns::List(Double(0, 1)), "-",
                 "The support of the removed discs' forces is released to these shares, increasing, each "
                 "stage cycled to rest (1: no support left).");
    deck.declare("stage equilibrium ratio", "1e-4", Double(1e-12, 1), "-",
                 "Unbalanced-force ratio that ends a stage of the release.");
    deck.declare("stage steps", "100000", Integer(100), "-",
                 "Cap on the steps of a stage: a stage that reaches it is not at rest (reported: the ground "
                 "is still moving, as where the opening collapses).");
    deck.declare(
        "lining", "none", Selection("none|rigid ring"), "",
        "none: the opening is left open; rigid ring: a ring of fixed walls inside the opening, 'lining "
        "gap' inside the discs' innermost edge, that the ground converges onto.");
    deck.declare("lining gap", "0.05", Double(0, max_double), "m",
                 "The gap between the lining and the discs' innermost edge at the excavation: the ground "
                 "loss it allows.");
    deck.declare(
        "gauge spacing", "2", Double(0.5, 1000), "mean diameters",
        "Width of the stretches of the surface (and of the subsurface line) with one settlement gauge "
        "each: the highest disc of the stretch.");
    deck.declare("subsurface depth", "0.5", Double(0, 1), "of the cover",
                 "Depth of the subsurface settlement line below the surface.");
    deck.declare("measurement radius", "2.5", Double(0.5, 1000), "mean diameters",
                 "Radius of the measurement circles round the opening and over the crown, and of the in-situ "
                 "stress profile's.");
    deck.declare("loosening threshold", "0.01", Double(1e-6, 1), "-",
                 "A circle over the crown whose porosity rose by more than this is in the loosened zone.");
    deck.declare("stress profile points", "8", Integer(1, 1000), "-",
                 "Measurement circles on the axis for the in-situ stress before the excavation.");
    deck.declare(
        "checkpoint interval", "0", Integer(0), "stages",
        "A checkpoint after every this many stages (0: none); 'restart = true' goes on from the last.");
    deck.declare("restart", "false", dealii::Patterns::Bool(), "",
                 "Go on from the last checkpoint in the output directory (where there is one), bit for bit.");
    deck.declare("output directory", "results/tunnel_excavation", Anything(), "", "Folder of the results.");
    deck.declare("plots", "true", dealii::Patterns::Bool(), "", "Draw the figures (scripts/plot_tunnel.py).");
    deck.leave();
  }

  int run_tunnel_excavation_study_2d(Deck &deck, const StudySetup &setup)
  {
    const auto                 start = std::chrono::steady_clock::now();
    dem::SimulationSettings<2> settings;
    const double               g = read_standing_simulation(deck, settings, "the ground");
    settings.reorder_interval    = 0; // the gauges and the support follow discs by index
    std::vector<dem::Material> materials;
    const MaterialTable        table = read_material_sections(deck, setup.names.materials, materials);
    deck.enter(section_name);
    TunnelGround ground;
    ground.diameter     = deck.get_double("diameter");
    ground.cover        = deck.get_double("cover");
    ground.side         = deck.get_double("side distance") * ground.diameter;
    ground.below_invert = deck.get_double("depth below invert") * ground.diameter;
    try
      {
        ground.check();
      }
    catch (const std::invalid_argument &e)
      {
        const std::string what = e.what();
        deck.fail(what.substr(0, what.find(':')), what.substr(what.find(':') + 2));
      }
    const SpecimenEntries     spec     = read_specimen_entries(deck, table);
    const DistributionEntries dist     = read_distribution_entries(deck);
    const auto                graded   = read_gradation_entries(deck, spec.radii, 2);
    const double              diameter = graded.second;
    slope::DemSlopeSettings   build    = slope::read_dem_slope_settings(deck, spec, graded.first, dist, g);
    build.coarse_diameter              = deck.get_double("cobble diameter");
    build.coarse_material              = deck.get("cobble material").empty() ? spec.particle_material
                                                                             : table.index(deck, "cobble material");
    const bool clumps                  = deck.get("cobble shape") == "clump";
    if (clumps && !(build.coarse_diameter > 0))
      deck.fail("cobble diameter", "a diameter above 0 ('cobble shape = clump' asks for cobbles)");
    if (build.coarse_diameter > 2 * build.radii.maximum)
      deck.fail("cobble diameter", "a diameter the gradation reaches: its largest discs are " +
                                       std::to_string(2 * build.radii.maximum) + " m across, none a cobble" +
                                       (clumps ? " to make a clump of ('cobble shape = clump')" : ""));
    if (clumps)
      {
        build.coarse_shape = read_clump_template<2>(deck, "cobble pebbles");
        build.coarse_seed  = build.seed;
      }
    deck.enter("cover layer");
    const double cover_layer = deck.get_double("thickness");
    if (cover_layer > 0)
      {
        if (!(cover_layer < ground.cover))
          deck.fail("thickness", "a layer thinner than the cover (" + std::to_string(ground.cover) +
                                     " m): the tunnel lies in the ground below it");
        slope::DepositLayer layer;
        layer.thickness = cover_layer;
        layer.radii     = read_gradation_entries(deck, read_radius_entries(deck), 2).first;
        layer.material  = deck.get("material").empty() ? spec.particle_material
                                                       : table.index(deck, "material");
        build.layers.push_back(layer);
      }
    deck.leave();
    if (ground.diameter < 6 * diameter)
      deck.fail("diameter", "a tunnel at least six mean diameters across (" + std::to_string(6 * diameter) +
                                " m): an opening of a few discs has no boundary to measure");
    if (ground.cover < diameter)
      deck.fail("cover", "a cover of at least one mean diameter (" + std::to_string(diameter) + " m)");
    const bool                 calibrated  = deck.get_bool("calibrate");
    const double               density     = materials.at(spec.particle_material).density;
    slope::CalibrationSettings calibration = slope::read_calibration_entries(
        deck, build.radii, diameter, deck.get_double("calibration porosity"), build.seed, density,
        density * g * (1 - build.porosity) * 0.5 * ground.height());
    calibration.frictions = {materials.at(spec.particle_material).friction};
    const bool  bonded    = deck.get_bool("bonded");
    BondEntries bonds;
    if (bonded)
      bonds = read_bond_entries(deck, spec.seed);
    const auto releases = deck.get_numbers("release stages");
    if (releases.empty())
      deck.fail("release stages", "at least one share of the support to release");
    for (std::size_t k = 0; k < releases.size(); ++k)
      if (!(releases[k] > (k ? releases[k - 1] : 0)))
        deck.fail("release stages", "shares above 0, increasing, at most 1");
    const double      stage_ratio = deck.get_double("stage equilibrium ratio");
    const auto        stage_steps = static_cast<std::size_t>(deck.get_integer("stage steps"));
    const bool        lined       = deck.get("lining") == "rigid ring";
    const double      lining_gap  = lined ? deck.get_double("lining gap") : -1;
    const double      stretch     = deck.get_double("gauge spacing") * diameter;
    const double      sub_depth   = deck.get_double("subsurface depth") * ground.cover;
    const double      radius      = deck.get_double("measurement radius") * diameter;
    const double      threshold   = deck.get_double("loosening threshold");
    const int         points      = static_cast<int>(deck.get_integer("stress profile points"));
    const auto        every       = static_cast<std::size_t>(deck.get_integer("checkpoint interval"));
    const bool        restart     = deck.get_bool("restart");
    const std::string out         = deck.get("output directory");
    const bool        plots       = deck.get_bool("plots");
    if (2 * radius > ground.cover)
      deck.fail("measurement radius", "circles that fit in the cover (a diameter of at most the cover, " +
                                          std::to_string(ground.cover) + " m)");
    if (2 * stretch > ground.side)
      deck.fail("gauge spacing", "stretches of at most half the side distance (several gauges a side)");
    if (out.empty())
      deck.fail("output directory", "a folder name");
    // What a restart must find as it was.
    std::vector<double> entries{ground.diameter,
                                ground.cover,
                                ground.side,
                                ground.below_invert,
                                build.radii.minimum,
                                build.radii.maximum,
                                static_cast<double>(build.seed),
                                build.porosity,
                                build.fill_height,
                                build.equilibrium_ratio,
                                build.coarse_diameter,
                                static_cast<double>(build.coarse_material),
                                clumps ? build.coarse_shape->volume() : 0.0,
                                cover_layer,
                                calibrated ? 1.0 : 0.0,
                                bonded ? 1.0 : 0.0,
                                stage_ratio,
                                static_cast<double>(stage_steps),
                                lining_gap,
                                stretch,
                                sub_depth,
                                radius,
                                g};
    for (const auto &layer : build.layers)
      {
        entries.insert(entries.end(),
                       {layer.radii.minimum, layer.radii.maximum, static_cast<double>(layer.material)});
        entries.insert(entries.end(), layer.radii.sieve_diameters.begin(), layer.radii.sieve_diameters.end());
        entries.insert(entries.end(), layer.radii.passing_fractions.begin(),
                       layer.radii.passing_fractions.end());
      }
    for (const auto &list : {releases, build.radii.sieve_diameters, build.radii.passing_fractions})
      {
        entries.push_back(static_cast<double>(list.size()));
        entries.insert(entries.end(), list.begin(), list.end());
      }
    deck.leave();
    std::filesystem::create_directories(plots ? std::filesystem::path(out) / "plots"
                                              : std::filesystem::path(out));
    auto diverged = [&](const std::string &stage, const std::string &message) {
      return write_diverged_summary(out, "tunnel excavation", stage, message, seconds_since(start));
    };
    auto bad = [&](const std::runtime_error &e) {
      return DeckError("bad deck " + deck.file() + ", section '" + section_name + "': " + e.what());
    };
    auto say = [](const std::string &line) {
      std::cout << "tunnel excavation: " << line << "\n" << std::flush;
    };

    // A restart: the state after the last checkpointed stage, written by a run of the same entries.
    const std::string          state_file = out + "/restart.state";
    std::optional<TunnelState> restarted;
    if (restart && std::filesystem::exists(state_file))
      {
        try
          {
            restarted = read_state(state_file);
            if (restarted->entries != entries)
              throw std::runtime_error(state_file + " was written by a run of other entries");
            if (!std::filesystem::exists(out + "/" + restarted->model))
              throw std::runtime_error("the checkpoint " + out + "/" + restarted->model + " is missing");
          }
        catch (const std::runtime_error &e)
          {
            throw DeckError("bad deck " + deck.file() + ", section '" + section_name +
                            "', key 'restart': " + e.what());
          }
        say("restart from " + restarted->model + " (" + std::to_string(restarted->stages.size() - 1) +
            " stages done)");
      }

    // The ground's strength and stiffness from its own biaxial tests (read
    // back on a restart).
    slope::CalibrationRow row;
    if (calibrated)
      {
        try
          {
            row = restarted
                      ? slope::read_calibration(out + "/calibration", calibration.frictions).front()
                      : slope::calibrate(out + "/calibration", settings.contact_law, settings.local_damping,
                                         materials.at(spec.particle_material), calibration)
                            .front();
          }
        catch (const std::runtime_error &e)
          {
            throw DeckError("bad deck " + deck.file() + ", section '" + section_name +
                            "', key 'calibration pressures': " + e.what());
          }
        std::ostringstream m;
        m << "biaxial tests: peak phi " << row.peak_angle << " deg, c " << row.peak_cohesion
          << " Pa; critical-state phi " << row.critical_angle << " deg; E50 " << row.e50 << " Pa, nu "
          << row.poisson;
        say(m.str());
      }

    dem::Simulation<2> sim(settings);
    sim.materials = materials;
    TunnelState state;
    state.entries = entries;
    double factor = 1; // of the support, read by its hook at every step
    if (restarted)
      {
        state = *restarted;
        sim.restore_checkpoint(out + "/" + state.model);
      }
    else
      {
        // The ground: deposited under gravity in the box, cut to the level surface, at rest.
        try
          {
            say("building the ground");
            state.built = slope::build_dem_slope(sim, ground.profile(), spec.particle_material,
                                                 spec.wall_material, build, [&](const std::string &line) {
                                                   std::ostringstream m;
                                                   m << line << " (" << std::fixed << std::setprecision(0)
                                                     << seconds_since(start) << " s)";
                                                   say(m.str());
                                                 });
            if (bonded)
              {
                dem::BondSelection<2> selection;
                selection.gap_ratio = bonds.gap_ratio;
                state.n_bonds       = bonds.model == "parallel"
                                          ? sim.install_parallel_bonds(bonds.parallel, selection)
                                          : sim.install_contact_bonds(bonds.contact, selection);
                slope::settle(sim, build.equilibrium_ratio, build.max_settle_steps, "the bonded ground", "",
                              section_name, say);
              }
          }
        catch (const dem::DivergenceError &e)
          {
            return diverged("build", e.what());
          }
        catch (const std::runtime_error &e)
          {
            throw bad(e);
          }
        state.build_time          = seconds_since(start);
        const auto  &b            = state.built;
        const double bulk_density = b.mass / ground.profile().area();
        state.stress = slope::stress_column(sim, 0, 0, ground.height(), bulk_density, g, points, radius);
        dem::io::write_particle_vtu(out + "/ground.vtu", sim.particles);
        std::ostringstream m;
        m << "built: " << b.n_particles << " discs (" << b.n_cut << " cut), porosity " << b.porosity
          << (bonded ? ", " + std::to_string(state.n_bonds) + " bonds" : std::string()) << " ("
          << state.build_time << " s)";
        say(m.str());
        // The excavation: the discs in the outline replaced by their forces.
        try
          {
            state.excavation = excavate(sim, ground, lining_gap, spec.wall_material);
            state.gauges     = make_gauges(sim, ground, stretch, sub_depth);
            state.start      = sim.particles.position;
          }
        catch (const std::invalid_argument &e)
          {
            deck.enter(section_name);
            deck.fail("lining gap", std::string("a gap that leaves a lining (") + e.what() + ")");
          }
        catch (const std::runtime_error &e)
          {
            throw bad(e);
          }
        std::ostringstream x;
        x << "excavated: " << state.excavation.n_removed << " discs removed ("
          << state.excavation.mass_removed << " kg/m), " << state.excavation.supported.size()
          << " discs carry their support"
          << (lined ? ", lining of radius " + std::to_string(state.excavation.lining_radius) + " m"
                    : std::string());
        say(x.str());
      }
    dem::io::write_file_atomically(
        out + "/stress_profile.csv",
        slope::stress_profile_rows(state.stress,
                                   "demfem tunnel excavation: the in-situ stress on "
                                   "the axis before the excavation (compression "
                                   "positive), the overburden of the bulk density, K "
                                   "= sxx / syy",
                                   "overburden"));
    add_support(sim, state.excavation, factor);
    std::vector<std::string>          names;
    const std::vector<dem::Vector<2>> centres = circle_centres(ground, radius, names);
    const std::vector<dem::Vector<2>> lattice = lattice_centres(ground, radius);

    // The stages: 0 at full support (the excavated ground at rest), then each release.
    std::vector<double> shares{0};
    shares.insert(shares.end(), releases.begin(), releases.end());
    const auto        stages_start = std::chrono::steady_clock::now();
    const std::size_t first        = state.stages.size();
    for (std::size_t k = first; k < shares.size(); ++k)
      {
        factor        = 1 - shares[k];
        auto last     = std::chrono::steady_clock::now();
        auto progress = [&](const std::size_t steps, const double ratio) {
          if (seconds_since(last) < 10)
            return;
          last               = std::chrono::steady_clock::now();
          const double spent = seconds_since(stages_start);
          const double done  = (k - first) + static_cast<double>(steps) / stage_steps;
          const double left  = spent * (shares.size() - first - done) / std::max(done, 1e-9);
          char         line[240];
          std::snprintf(line, sizeof line,
                        "release %.0f %% (stage %zu of %zu) | step %zu, ratio %.2e | at most %s left",
                        100 * shares[k], k, shares.size() - 1, steps, ratio, clock_time(left).c_str());
          say(line);
          report_progress(
              {"excavation", done / (shares.size() - first), left, sim.n_steps(), sim.time(), ratio});
        };
        std::size_t steps = 0;
        try
          {
            steps = slope::cycle_to_rest(sim, stage_ratio, 100, stage_steps, progress);
          }
        catch (const dem::DivergenceError &e)
          {
            if (!state.stages.empty())
              write_stage_files(out, ground, state, radius, threshold);
            return diverged(stage_name(k), e.what());
          }
        Stage s = measure_stage(sim, ground, state.gauges, state.excavation, centres, names, radius, lattice);
        s.release = shares[k];
        s.steps   = steps;
        s.ratio   = sim.unbalanced_ratio();
        s.at_rest = s.ratio <= stage_ratio;
        state.stages.push_back(s);
        write_stage_files(out, ground, state, radius, threshold);
        dem::io::write_particle_vtu(out + "/" + stage_name(k) + ".vtu", sim.particles);
        if (k == 0 || k + 1 == shares.size())
          write_force_chains(out + "/force_chains_" + stage_name(k) + ".csv", sim, ground,
                             2 * ground.diameter);
        if (k + 1 == shares.size())
          {
            std::vector<dem::Vector<2>> moved(state.start.size());
            for (std::size_t i = 0; i < moved.size(); ++i)
              moved[i] = sim.particles.position[i] - state.start[i];
            dem::io::write_file_atomically(
                out + "/displacement.csv",
                displacement_rows("demfem tunnel excavation: every disc's position "
                                  "at the excavation and its displacement at the "
                                  "end of the release",
                                  state.start, sim.particles.radius, moved));
          }
        std::ostringstream line;
        line << stage_name(k) << ": release " << 100 * s.release << " %, " << steps << " steps"
             << (s.at_rest ? "" : " (not at rest)") << ", maximum settlement "
             << *std::max_element(s.surface.begin(), s.surface.end()) << " m, ground loss "
             << 100 * s.trough_area / (M_PI * ground.radius() * ground.radius()) << " %, crown " << s.crown
             << " m";
        say(line.str());
        if (every > 0 && k % every == 0 && k + 1 < shares.size())
          {
            const std::string model = "restart_" + stage_name(k) + ".model";
            const std::string old   = state.model;
            sim.save_checkpoint(out + "/" + model);
            state.model = model;
            dem::io::write_file_atomically(state_file, write_state(state));
            if (!old.empty() && old != model)
              std::filesystem::remove(out + "/" + old);
          }
      }

    // The summary.
    const auto        &b     = state.built;
    const double       area  = M_PI * ground.radius() * ground.radius();
    const Stage       &zero  = state.stages.front();
    const Stage       &final = state.stages.back();
    std::ostringstream json;
    json << "{\n  \"study\": \"tunnel excavation\",\n  \"status\": \"done\",\n  \"model\": \"dem\",\n"
         << "  \"dimension\": 2,\n"
         << "  \"diameter [m]\": " << json_number(ground.diameter) << ",\n"
         << "  \"cover [m]\": " << json_number(ground.cover) << ",\n"
         << "  \"cover over diameter\": " << json_number(ground.cover / ground.diameter) << ",\n"
         << "  \"axis depth [m]\": " << json_number(ground.axis_depth()) << ",\n"
         << "  \"ground width [m]\": " << json_number(2 * ground.side) << ",\n"
         << "  \"ground height [m]\": " << json_number(ground.height()) << ",\n"
         << "  \"diameter over mean disc diameter\": " << json_number(ground.diameter / diameter) << ",\n"
         << "  \"discs distributed\": " << b.n_distributed << ",\n"
         << "  \"discs cut\": " << b.n_cut << ",\n"
         << "  \"discs\": " << b.n_particles << ",\n"
         << "  \"mass [kg/m]\": " << json_number(b.mass) << ",\n"
         << "  \"porosity\": " << json_number(b.porosity) << ",\n"
         << "  \"cobbles\": " << b.n_coarse << ",\n"
         << "  \"cobble diameter [m]\": " << json_number(build.coarse_diameter) << ",\n"
         << "  \"cobbles as clumps\": " << (clumps ? "true" : "false") << ",\n"
         << "  \"clumps\": " << sim.clumps.size() << ",\n"
         << "  \"cover layer thickness [m]\": " << json_number(cover_layer) << ",\n"
         << "  \"cover layer discs\": " << (b.layer_particles.empty() ? 0 : b.layer_particles[0]) << ",\n"
         << "  \"cover layer base below the surface [m]\": "
         << json_number(b.layer_base.empty() ? 0 : ground.height() - b.layer_base[0]) << ",\n"
         << "  \"bonds\": " << state.n_bonds << ",\n";
    if (calibrated)
      json << "  \"calibration\": {" << slope::calibration_row_json(row)
           << ", \"pressures [Pa]\": " << json_numbers(calibration.pressures) << "},\n";
    json << "  \"bulk unit weight [N/m^3]\": " << json_number(b.mass * g / ground.profile().area()) << ",\n"
         << "  \"build wall clock [s]\": " << json_number(state.build_time) << ",\n"
         << "  \"in-situ stress on the axis\": [";
    for (std::size_t k = 0; k < state.stress.size(); ++k)
      {
        const auto &p = state.stress[k];
        json << (k ? ", " : "") << "{\"y [m]\": " << json_number(p.y)
             << ", \"syy [Pa]\": " << json_number(p.syy) << ", \"sxx [Pa]\": " << json_number(p.sxx)
             << ", \"K\": " << json_number(p.syy != 0 ? p.sxx / p.syy : 0)
             << ", \"overburden [Pa]\": " << json_number(p.geostatic) << "}";
      }
    const auto &e = state.excavation;
    json << "],\n"
         << "  \"discs excavated\": " << e.n_removed << ",\n"
         << "  \"mass excavated [kg/m]\": " << json_number(e.mass_removed) << ",\n"
         << "  \"mass after [kg/m]\": " << json_number(sim.total_mass()) << ",\n"
         << "  \"discs after\": " << sim.particles.size() << ",\n"
         << "  \"supported discs\": " << e.supported.size() << ",\n"
         << "  \"lining radius [m]\": " << json_number(e.lining_radius) << ",\n"
         << "  \"surface gauges\": " << state.gauges.surface.size() << ",\n"
         << "  \"restarted from a checkpoint\": " << (restarted ? "true" : "false") << ",\n"
         << "  \"stages\": [";
    for (std::size_t k = 0; k < state.stages.size(); ++k)
      {
        const Stage &s = state.stages[k];
        json << (k ? "," : "") << "\n    {\"release\": " << json_number(s.release)
             << ", \"steps\": " << s.steps << ", \"at rest\": " << (s.at_rest ? "true" : "false")
             << ", \"maximum settlement [m]\": "
             << json_number(*std::max_element(s.surface.begin(), s.surface.end()))
             << ", \"fitted maximum settlement [m]\": " << json_number(s.fitted ? s.trough.maximum : 0)
             << ", \"trough width i [m]\": " << json_number(s.fitted ? s.trough.width : 0)
             << ", \"trough width parameter K\": "
             << json_number(s.fitted ? s.trough.width / ground.axis_depth() : 0)
             << ", \"inflection point [m]\": " << json_number(s.fitted ? s.trough.centre + s.trough.width : 0)
             << ", \"trough centre [m]\": " << json_number(s.fitted ? s.trough.centre : 0)
             << ", \"trough misfit [m]\": " << json_number(s.fitted ? s.trough.rms : 0)
             << ", \"trough area [m^2/m]\": " << json_number(s.trough_area)
             << ", \"ground loss [%]\": " << json_number(100 * s.trough_area / area)
             << ", \"tunnel loss [m^2/m]\": " << json_number(s.tunnel_loss)
             << ", \"tunnel loss [%]\": " << json_number(100 * s.tunnel_loss / area)
             << ", \"ground volume change [m^2/m]\": " << json_number(s.tunnel_loss - s.trough_area)
             << ", \"ground volume change from porosity [m^2/m]\": "
             << json_number(lattice_dilation(s, zero, radius))
             << ", \"side settlement [m]\": " << json_number(s.side_settlement)
             << ", \"crown settlement [m]\": " << json_number(s.crown)
             << ", \"invert heave [m]\": " << json_number(s.invert)
             << ", \"springline convergence [m]\": " << json_number(s.springline)
             << ", \"loosened height over diameter\": "
             << json_number(loosened_height(ground, s, zero, threshold, radius) / ground.diameter)
             << ", \"arch height over diameter\": "
             << json_number(arch_height(ground, s, zero, arch_relief, radius) / ground.diameter)
             << ", \"crown hoop stress [Pa]\": " << json_number(s.circles[0].hoop)
             << ", \"crown radial stress [Pa]\": " << json_number(s.circles[0].radial)
             << ", \"springline hoop stress [Pa]\": " << json_number(s.circles[1].hoop)
             << ", \"springline radial stress [Pa]\": " << json_number(s.circles[1].radial)
             << ", \"lining load [N/m]\": " << json_number(s.lining_load) << "}";
      }
    json << "\n  ],\n"
         << "  \"final ground loss [%]\": " << json_number(100 * final.trough_area / area) << ",\n"
         << "  \"final maximum settlement [m]\": "
         << json_number(*std::max_element(final.surface.begin(), final.surface.end())) << ",\n"
         << "  \"wall clock [s]\": " << json_number(seconds_since(start)) << "\n}\n";
    dem::io::write_file_atomically(out + "/summary.json", json.str());
    // The run is done: its checkpoints go.
    std::error_code ignored;
    std::filesystem::remove(state_file, ignored);
    if (!state.model.empty())
      std::filesystem::remove(out + "/" + state.model, ignored);
    std::cout << "results in " << out << "/\n";
    if (plots)
      run_plot_script("plot_tunnel.py", {out});
    return 0;
  }
} // namespace studies
