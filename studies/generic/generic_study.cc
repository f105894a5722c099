#include <dem/bonds/breakage_events.h>
#include <dem/contact/contact_laws.h>
#include <dem/generate/random_packing.h>
#include <dem/generate/relaxation.h>
#include <dem/io/atomic_file.h>
#include <dem/io/history_writer.h>
#include <dem/io/particle_csv.h>
#include <dem/io/snapshot_writer.h>
#include <dem/measure/force_chains.h>
#include <dem/measure/measurement_region.h>
#include <dem/simulation.h>
#include <studies/common/clump_entries.h>
#include <studies/common/json.h>
#include <studies/common/model_sections.h>
#include <studies/generic/generic_study.h>
#include <studies/generic/stages.h>
#include <studies/run_monitor.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

namespace studies
{

  namespace
  {
    std::string zero_vector(const int dim) { return dim == 2 ? "0, 0" : "0, 0, 0"; }
  } // namespace

  void declare_generic_study(Deck &deck, const StudySetup &setup)
  {
    const int   dim   = setup.dimension;
    const auto &names = setup.names;
    declare_model_sections(deck, dim, names.materials);

    for (const auto &wall : names.walls)
      {
        deck.enter("wall " + wall);
        deck.declare("type", dim == 2 ? "segment" : "facet",
                     Selection(dim == 2 ? "segment|box" : "facet|box|cylinder"), "",
                     "Shape. segment (2D): two points; facet (3D): 3 to 8 coplanar points, "
                     "counter-clockwise about the normal; box: 'lower; upper' corners, which "
                     "makes one wall per side named '<name> left|right|bottom|top' (and "
                     "'front|back' in 3D); cylinder (3D): lateral surface only.");
        deck.declare("points", "", points_pattern(dim, 0, 8), "m",
                     "Points separated by ';', each with one coordinate per axis.");
        deck.declare("material", "", Anything(), "", "Material name of the wall.");
        deck.declare("velocity", zero_vector(dim), vector_pattern(dim), "m/s", "Translation velocity.");
        deck.declare("spin", (dim == 2 ? "0" : "0, 0, 0"), vector_pattern(dim == 2 ? 1 : 3), "rad/s",
                     "Angular velocity about the centre.");
        deck.declare("centre", "", points_pattern(dim, 0, 1), "m",
                     "Centre of rotation; empty: the mean of the points.");
        deck.declare("radius", "0", Double(0, max_double), "m", "Cylinder radius.");
        deck.declare("height", "0", Double(0, max_double), "m", "Cylinder height along the axis.");
        deck.declare("axis", dim == 2 ? "0, 1" : "0, 0, 1", vector_pattern(dim), "-",
                     "Cylinder axis direction (from the base centre, the first point).");
        deck.declare("contact from", "inside", Selection("inside|outside"), "",
                     "Side of a cylinder the particles touch.");
        deck.leave();
      }

    declare_region_sections(deck, dim, names.regions, "");

    deck.enter("particles");
    deck.declare("source", "generate", Selection("generate|distribute|file"), "",
                 "generate: 'count' particles at random, non-overlapping, inside the region; "
                 "distribute: PFC's ball distribute, as many particles as give 'porosity' in "
                 "the region, overlapping, then relaxed before the run; file: read a CSV file "
                 "(see docs/particle_csv.md).");
    deck.declare("file", "", Anything(), "", "Particle CSV file, relative to the deck's folder.");
    deck.declare("count", "1000", Integer(0), "-", "Number of particles to generate.");
    deck.declare("porosity", "0.3", Double(0.01, 0.99), "-",
                 "Porosity of the region a distribution fills (overlaps not counted, as in PFC).");
    deck.declare("overlap limit", "0.5", Double(0, 2), "-",
                 "Largest overlap of two distributed particles, over the smaller radius (2: any).");
    deck.declare("relaxation tolerance", "0.01", Double(0, 1), "-",
                 "A distribution is relaxed (cycles with local damping 0.7, velocities reset "
                 "every 10 steps) until no overlap exceeds this fraction of a radius.");
    deck.declare("relaxation steps", "200000", Integer(1), "-",
                 "Cap on the steps of the relaxation; reaching it is reported, and the run goes on.");
    deck.declare("radius distribution", "uniform", Selection("uniform|gaussian|gradation"), "",
                 "uniform or gaussian: radii by number; gradation: a gradation curve by mass "
                 "(the two gradation entries).");
    deck.declare("gradation diameters", "", dealii::Patterns::List(Double(0, max_double)), "m",
                 "Sieve diameters of the gradation curve, increasing.");
    deck.declare("gradation passing", "", dealii::Patterns::List(Double(0, 1)), "-",
                 "Mass fraction finer than each sieve diameter, from 0 to 1.");
    deck.declare("minimum radius", "1e-3", Double(1e-12, max_double), "m", "Smallest radius.");
    deck.declare("maximum radius", "1e-3", Double(1e-12, max_double), "m", "Largest radius.");
    deck.declare("mean radius", "1e-3", Double(1e-12, max_double), "m", "Mean of the gaussian distribution.");
    deck.declare("radius standard deviation", "0", Double(0, max_double), "m",
                 "Standard deviation of the gaussian distribution.");
    deck.declare("region", "", points_pattern(dim, 0, 2), "m",
                 "Generation box as 'lower; upper' corners (each particle wholly inside).");
    deck.declare("material", "", Anything(), "",
                 "Material of generated particles, and of file particles without one.");
    deck.declare("velocity", zero_vector(dim), vector_pattern(dim), "m/s",
                 "Initial velocity of generated particles.");
    deck.declare("seed", "1", Integer(0), "-", "Random seed of the generation.");
    deck.declare("fix spin", "false", dealii::Patterns::Bool(), "",
                 "Hold each particle's spin at its initial value (PFC's ball fix spin): the "
                 "particles slide on their contacts and do not roll.");
    deck.leave();

    declare_clump_section(deck, dim);

    declare_stage_sections(deck, dim, names.stages);

    deck.enter("run");
    deck.declare("end time", "1", Double(0, max_double), "s",
                 "Simulated time to run; 0: no limit (another condition must end the run). "
                 "With stages, each stage's end condition is used instead of the three end "
                 "conditions of this section.");
    deck.declare("maximum steps", "0", Integer(0), "-", "Stop after this many steps; 0: no limit.");
    deck.declare("target unbalanced ratio", "0", Double(0, max_double), "-",
                 "Stop once the mean unbalanced-force ratio falls below this (PFC 'solve "
                 "ratio'); 0: not used.");
    deck.declare("output directory", "results/generic", Anything(), "",
                 "Where results go, relative to the working directory.");
    deck.declare("history interval", "100", Integer(1), "steps", "Steps between history rows.");
    deck.declare("snapshot interval", "0", Double(0, max_double), "s",
                 "Simulated time between particle snapshots; 0: first and last only.");
    deck.declare("trajectory ids", "", dealii::Patterns::Anything(), "",
                 "Particle ids whose trajectories are written to trajectories.csv: comma separated, "
                 "ranges as 'a-b' (e.g. '1-100, 205').");
    deck.declare("trajectory interval", "100", Integer(1), "steps", "Steps between trajectory rows.");
    deck.declare("progress interval", "2", Double(0, max_double), "s (wall clock)",
                 "Seconds between progress lines on the terminal; 0: none.");
    deck.leave();
  }

  namespace
  {
    /// A particle of the file outside the deck's domain is an error (the run
    /// would stop at its first step); outside the box of the walls, a warning
    /// with the count.
    template <int dim>
    void report_outside(const std::vector<dem::io::ParticleRecord<dim>> &records, const std::string &file,
                        const std::vector<dem::Vector<dim>> &domain, const std::vector<dem::Wall<dim>> &walls)
    {
      const auto outside = [](const dem::Vector<dim> &x, const dem::Vector<dim> &lo,
                              const dem::Vector<dim> &hi) {
        return (x.array() < lo.array()).any() || (x.array() > hi.array()).any();
      };
      if (domain.size() == 2)
        for (const auto &r : records)
          if (outside(r.position, domain[0], domain[1]))
            throw DeckError("bad particle file " + file + ", line " + std::to_string(r.line) +
                            ": the particle lies outside the 'domain' of section 'simulation'");
      if (walls.empty())
        return;
      dem::Vector<dim> lo = dem::Vector<dim>::Constant(max_double), hi = -lo;
      for (const auto &w : walls)
        {
          lo = lo.cwiseMin(w.centre - dem::Vector<dim>::Constant(w.extent()));
          hi = hi.cwiseMax(w.centre + dem::Vector<dim>::Constant(w.extent()));
        }
      std::size_t count = 0, first = 0;
      for (const auto &r : records)
        if (outside(r.position, lo, hi) && count++ == 0)
          first = r.line;
      if (count > 0)
        std::cerr << "demfem: warning: " << count << " particle(s) of " << file
                  << " lie outside the box of the walls (the first at line " << first << ")\n";
    }

    template <int dim>
    struct WallBuilder;

    template <>
    struct WallBuilder<2>
    {
      static void add(Deck &deck, const std::string &name, dem::Simulation<2> &sim,
                      const std::uint16_t material)
      {
        const auto type   = deck.get("type");
        const auto points = deck.get_points<2>("points");
        using Segment     = dem::WallShape<2>::Segment;
        if (type == "segment")
          {
            if (points.size() != 2)
              deck.fail("points", "two points 'x1, y1; x2, y2' for a segment");
            sim.walls.emplace_back(name, Segment{points[0], points[1]}, 0.5 * (points[0] + points[1]),
                                   material);
          }
        else // box
          {
            if (points.size() != 2 || !(points[1].array() > points[0].array()).all())
              deck.fail("points", "'lower; upper' corners of a box, upper > lower");
            const dem::Vector<2> lo = points[0], hi = points[1];
            const dem::Vector<2> c = 0.5 * (lo + hi);
            const dem::Vector<2> a(lo[0], hi[1]), b(hi[0], lo[1]);
            sim.walls.emplace_back(name + " left", Segment{lo, a}, c, material);
            sim.walls.emplace_back(name + " right", Segment{b, hi}, c, material);
            sim.walls.emplace_back(name + " bottom", Segment{lo, b}, c, material);
            sim.walls.emplace_back(name + " top", Segment{a, hi}, c, material);
          }
      }
    };

    template <>
    struct WallBuilder<3>
    {
      static void add(Deck &deck, const std::string &name, dem::Simulation<3> &sim,
                      const std::uint16_t material)
      {
        const auto type   = deck.get("type");
        const auto points = deck.get_points<3>("points");
        auto       facet  = [&](const std::vector<dem::Vector<3>> &p) {
          try
            {
              return dem::walls::make_convex_facet(p);
            }
          catch (const std::exception &e)
            {
              deck.fail("points", std::string("a planar convex polygon (") + e.what() + ")");
            }
        };
        if (type == "facet")
          {
            dem::Vector<3> c = dem::Vector<3>::Zero();
            for (const auto &p : points)
              c += p / static_cast<double>(points.size());
            sim.walls.emplace_back(name, facet(points), c, material);
          }
        else if (type == "box")
          {
            if (points.size() != 2 || !(points[1].array() > points[0].array()).all())
              deck.fail("points", "'lower; upper' corners of a box, upper > lower");
            const dem::Vector<3> l = points[0], h = points[1], c = 0.5 * (l + h);
            auto                 p = [&](int x, int y, int z) {
              return dem::Vector<3>(x ? h[0] : l[0], y ? h[1] : l[1], z ? h[2] : l[2]);
            };
            // Counter-clockwise about the inward normal.
            sim.walls.emplace_back(name + " left", facet({p(0, 0, 0), p(0, 0, 1), p(0, 1, 1), p(0, 1, 0)}), c,
                                   material);
            sim.walls.emplace_back(name + " right", facet({p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1)}),
                                   c, material);
            sim.walls.emplace_back(name + " front", facet({p(0, 0, 0), p(1, 0, 0), p(1, 0, 1), p(0, 0, 1)}),
                                   c, material);
            sim.walls.emplace_back(name + " back", facet({p(0, 1, 0), p(0, 1, 1), p(1, 1, 1), p(1, 1, 0)}), c,
                                   material);
            sim.walls.emplace_back(name + " bottom", facet({p(0, 0, 0), p(0, 1, 0), p(1, 1, 0), p(1, 0, 0)}),
                                   c, material);
            sim.walls.emplace_back(name + " top", facet({p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1)}), c,
                                   material);
          }
        else // cylinder
          {
            if (points.size() != 1)
              deck.fail("points", "one point, the centre of the cylinder's base");
            dem::walls::Cylinder cyl;
            cyl.base_centre = points[0];
            cyl.axis        = deck.get_vector<3>("axis");
            if (!(cyl.axis.norm() > 0))
              deck.fail("axis", "a non-zero direction");
            cyl.axis.normalize();
            cyl.radius = deck.get_double("radius");
            cyl.height = deck.get_double("height");
            if (!(cyl.radius > 0))
              deck.fail("radius", "a positive cylinder radius");
            if (!(cyl.height > 0))
              deck.fail("height", "a positive cylinder height");
            cyl.contact_from_inside = deck.get("contact from") == "inside";
            sim.walls.emplace_back(name, cyl, cyl.base_centre + 0.5 * cyl.height * cyl.axis, material);
          }
      }
    };

    template <int dim>
    dem::Rotation<dim> read_spin(Deck &deck, const std::string &key)
    {
      const auto v = deck.get_numbers(key);
      if (v.size() != static_cast<std::size_t>(dem::n_rotations<dim>))
        deck.fail(key, dim == 2 ? "one number (spin about z)" : "three numbers (a spin vector)");
      dem::Rotation<dim> w;
      for (int r = 0; r < dem::n_rotations<dim>; ++r)
        w[r] = v[r];
      return w;
    }

  } // namespace

  template <int dim>
  int run_generic_study(Deck &deck, const StudySetup &setup)
  {
    const auto &names = setup.names;
    // ---- settings and materials
    dem::SimulationSettings<dim>  settings;
    std::vector<dem::Vector<dim>> domain;
    read_simulation_section(deck, settings, domain, Energies::reported);
    dem::Simulation<dim> sim(settings);
    const MaterialTable  materials   = read_material_sections(deck, names.materials, sim.materials);
    auto                 material_of = [&](const std::string &key) { return materials.index(deck, key); };

    // ---- walls
    WallNames wall_names;
    for (const auto &name : names.walls)
      {
        deck.enter("wall " + name);
        const std::size_t first = sim.walls.size();
        WallBuilder<dim>::add(deck, name, sim, material_of("material"));
        for (std::size_t w = first; w < sim.walls.size(); ++w)
          {
            wall_names[name].push_back(w);
            wall_names[sim.walls[w].name] = {w};
          }
        const auto velocity = deck.get_vector<dim>("velocity");
        const auto spin     = read_spin<dim>(deck, "spin");
        const auto centre   = deck.get_points<dim>("centre");
        if (centre.size() > 1)
          deck.fail("centre", "one point or nothing");
        for (std::size_t w = first; w < sim.walls.size(); ++w)
          {
            sim.walls[w].velocity = velocity;
            sim.walls[w].spin     = spin;
            if (!centre.empty())
              sim.walls[w].centre = centre[0];
          }
        deck.leave();
      }

    // ---- particles
    struct
    {
      double      tolerance = -1; // < 0: no relaxation
      std::size_t max_steps = 0;
    } relaxation;
    const ClumpEntries<dim> clumps = read_clump_section<dim>(deck);
    deck.enter("particles");
    const auto source = deck.get("source");
    if (source == "file")
      {
        const std::string file = deck.get_path("file");
        if (file.empty())
          deck.fail("file", "the path of a particle CSV file");
        const std::string                         default_material = deck.get("material");
        std::vector<dem::io::ParticleRecord<dim>> records;
        try
          {
            records = dem::io::read_particle_csv<dim>(file);
          }
        catch (const std::exception &e)
          {
            throw DeckError(std::string("bad particle file: ") + e.what());
          }
        dem::io::RecordOverlap overlap;
        if (dem::io::find_overlap(records, settings.max_overlap_ratio, overlap))
          {
            std::ostringstream text;
            text << "bad particle file " << file << ", line " << records[overlap.second].line
                 << ": the particle overlaps the one at line " << records[overlap.first].line << " by "
                 << overlap.ratio << " of the smaller radius, more than the 'maximum overlap ratio' "
                 << settings.max_overlap_ratio << " of section 'simulation'";
            throw DeckError(text.str());
          }
        report_outside(records, file, domain, sim.walls);
        std::uint64_t next_id = 1;
        for (const auto &r : records)
          next_id = std::max(next_id, r.id + 1);
        for (const auto &r : records)
          {
            const std::string mname = r.material.empty() ? default_material : r.material;
            const auto        it    = materials.index_of.find(mname);
            if (it == materials.index_of.end())
              throw DeckError("bad particle file " + file + ": material '" + mname +
                              "' is not defined in the deck (section particles, key "
                              "'material' gives the default)");
            const auto i = sim.particles.add(r.position, r.radius, sim.materials[it->second].density,
                                             it->second, r.id ? r.id : next_id++);
            sim.particles.velocity[i] = r.velocity;
            sim.particles.spin[i]     = r.spin;
          }
      }
    else
      {
        dem::RadiusDistribution radii;
        radii.kind               = dem::RadiusDistribution::kind_from_string(deck.get("radius distribution"));
        radii.minimum            = deck.get_double("minimum radius");
        radii.maximum            = deck.get_double("maximum radius");
        radii.mean               = deck.get_double("mean radius");
        radii.standard_deviation = deck.get_double("radius standard deviation");
        radii.sieve_diameters    = deck.get_numbers("gradation diameters");
        radii.passing_fractions  = deck.get_numbers("gradation passing");
        radii.dimension          = dim;
        if (radii.maximum < radii.minimum)
          deck.fail("maximum radius", "a value not below 'minimum radius'");
        try
          {
            radii.check();
          }
        catch (const std::exception &e)
          {
            deck.fail(radii.kind == dem::RadiusDistribution::Kind::gradation ? "gradation passing"
                                                                             : "minimum radius",
                      std::string("a valid distribution (") + e.what() + ")");
          }
        const auto region = deck.get_points<dim>("region");
        if (region.size() != 2 || !(region[1].array() > region[0].array()).all())
          deck.fail("region", "'lower; upper' corners of the generation box, upper > lower");
        // Particles to become clumps are placed apart by the clumps' bounding
        // radius: the radii are scaled up for the placement and back after.
        double bounding = 1;
        if (clumps.enabled() && source == "generate")
          {
            bounding = clumps.shape->bounding_radius() / (0.5 * clumps.shape->equivalent_diameter());
            radii.minimum *= bounding;
            radii.maximum *= bounding;
            radii.mean *= bounding;
            radii.standard_deviation *= bounding;
            for (auto &d : radii.sieve_diameters)
              d *= bounding;
          }
        const auto                            material = material_of("material");
        const auto                            velocity = deck.get_vector<dim>("velocity");
        std::vector<dem::PlacedParticle<dim>> placed;
        const auto                            seed = static_cast<std::uint64_t>(deck.get_integer("seed"));
        try
          {
            if (source == "distribute")
              {
                placed = dem::distribute_with_overlap<dim>(deck.get_double("porosity"), radii, region[0],
                                                           region[1], seed, deck.get_double("overlap limit"));
                relaxation.tolerance = deck.get_double("relaxation tolerance");
                relaxation.max_steps = static_cast<std::size_t>(deck.get_integer("relaxation steps"));
              }
            else
              placed = dem::place_without_overlap<dim>(static_cast<std::size_t>(deck.get_integer("count")),
                                                       radii, region[0], region[1], seed);
          }
        catch (const std::exception &e)
          {
            throw DeckError("bad deck " + deck.file() + ", section 'particles': " + e.what());
          }
        std::uint64_t id = 1;
        for (const auto &p : placed)
          {
            const auto i = sim.particles.add(p.centre, p.radius / bounding, sim.materials[material].density,
                                             material, id++);
            sim.particles.velocity[i] = velocity;
          }
      }
    if (deck.get_bool("fix spin"))
      for (auto &f : sim.particles.fixity)
        for (int r = 0; r < dem::n_rotations<dim>; ++r)
          f |= dem::fixity::rotation(r);
    deck.leave();
    // The gradation is that of the grains: a clump counts with the radius of
    // the particle it replaces (its volume-equivalent radius).
    const std::vector<double> grain_radii = sim.particles.radius;
    if (clumps.enabled())
      sim.replace_balls_by_clumps(*clumps.shape, clumps.seed);

    // ---- run control
    const auto                    regions = read_region_sections<dim>(deck, names.regions);
    const std::vector<Stage<dim>> stages  = read_stages<dim>(deck, names.stages, materials, wall_names,
                                                            regions);
    const bool                    bonded  = std::any_of(stages.begin(), stages.end(),
                                                        [](const auto &s) { return s.bonds.has_value(); });
    deck.enter("run");
    RunLimits limits;
    limits.end_time                    = deck.get_double("end time");
    limits.max_steps                   = static_cast<std::size_t>(deck.get_integer("maximum steps"));
    limits.target_ratio                = deck.get_double("target unbalanced ratio");
    const std::string out              = deck.get("output directory");
    const auto        history_every    = static_cast<std::size_t>(deck.get_integer("history interval"));
    const double      snapshot_every   = deck.get_double("snapshot interval");
    const auto        trajectory_ids   = deck.get_ids("trajectory ids");
    const auto        trajectory_every = static_cast<std::size_t>(deck.get_integer("trajectory interval"));
    const double      progress_every   = deck.get_double("progress interval");
    if (stages.empty() && limits.end_time <= 0 && limits.max_steps == 0 && limits.target_ratio <= 0)
      deck.fail("end time", "a positive end time, or a maximum number of steps or a target "
                            "unbalanced ratio to end the run");
    deck.leave();

    set_domain(sim, domain);
    try
      {
        sim.initialize();
      }
    catch (const std::invalid_argument &e)
      {
        throw DeckError("bad deck " + deck.file() + ": " + e.what());
      }
    std::string relaxation_report;
    if (relaxation.tolerance >= 0)
      {
        const std::size_t steps = dem::relax_overlaps(
            sim, relaxation.tolerance, relaxation.max_steps,
            relaxation_progress("distribution", relaxation.tolerance, relaxation.max_steps, progress_every));
        std::ostringstream r;
        r << "distribution relaxed in " << steps << " steps, largest overlap "
          << dem::largest_overlap_ratio(sim) << " of a radius"
          << (steps >= relaxation.max_steps ? " (step cap reached)" : "");
        relaxation_report = r.str();
        std::cout << relaxation_report << "\n";
      }

    // ---- outputs
    if (!grain_radii.empty())
      write_gradation<dim>(out + "/gradation.csv", grain_radii);
    dem::io::write_file_atomically(out + "/deck.prm", [&] {
      std::ostringstream s;
      deck.prm().print_parameters(s, dealii::ParameterHandler::ShortPRM);
      return s.str();
    }());
    std::vector<std::pair<std::string, std::string>> columns = {{"time", "s"},
                                                                {"step", "-"},
                                                                {"stage", "-"},
                                                                {"time step", "s"},
                                                                {"kinetic energy", "J"},
                                                                {"strain energy", "J"},
                                                                {"slip dissipation", "J"},
                                                                {"dashpot dissipation", "J"},
                                                                {"damping dissipation", "J"},
                                                                {"body work", "J"},
                                                                {"wall work", "J"},
                                                                {"energy balance error", "J"},
                                                                {"unbalanced ratio", "-"},
                                                                {"coordination number", "-"},
                                                                {"touching contacts", "-"}};
    const char                                      *axis[3] = {"x", "y", "z"};
    for (const auto &w : sim.walls)
      for (int d = 0; d < dim; ++d)
        columns.push_back({w.name + " force " + axis[d], "N"});
    for (const auto &w : sim.walls)
      for (int d = 0; d < dim; ++d)
        columns.push_back({w.name + " displacement " + axis[d], "m"});
    // Measurement regions: stress, porosity, coordination number, fabric and
    // strain rate (upper triangles of the tensors), mass-weighted velocity.
    // Servo state of every wall a stage puts under servo: stress measured and
    // target (0 while the wall is not under servo).
    std::vector<std::size_t> servoed;
    for (const auto &stage : stages)
      for (const auto &servo : stage.servos)
        if (std::find(servoed.begin(), servoed.end(), servo.first) == servoed.end())
          servoed.push_back(servo.first);
    for (const auto w : servoed)
      {
        columns.push_back({sim.walls[w].name + " servo stress", "Pa"});
        columns.push_back({sim.walls[w].name + " servo target", "Pa"});
      }
    if (bonded)
      for (const char *c : {"intact bonds", "tension cracks", "shear cracks"})
        columns.push_back({c, "-"});
    for (const auto &region : regions)
      {
        const std::string &name = region.name();
        for (int a = 0; a < dim; ++a)
          for (int b = a; b < dim; ++b)
            columns.push_back({name + " stress " + axis[a] + axis[b], "Pa"});
        columns.push_back({name + " porosity", "-"});
        columns.push_back({name + " coordination number", "-"});
        for (int a = 0; a < dim; ++a)
          for (int b = a; b < dim; ++b)
            columns.push_back({name + " fabric " + axis[a] + axis[b], "-"});
        for (int a = 0; a < dim; ++a)
          for (int b = a; b < dim; ++b)
            columns.push_back({name + " strain rate " + axis[a] + axis[b], "1/s"});
        for (int a = 0; a < dim; ++a)
          columns.push_back({name + " velocity " + axis[a], "m/s"});
      }
    std::vector<std::string> comments = {
        "measurement regions: stresses and strain rates compression positive",
        "demfem history: generic study, " + std::to_string(dim) + "D, deck " + deck.file(),
        "energy balance error = kinetic + strain + dissipated - work of body forces and walls - "
        "initial energy, all counted from the first row",
        "wall forces: load of the particles on each wall; wall displacements: travel since the "
        "start"};
    if (!stages.empty())
      comments.push_back("stage: number of the loading stage in the deck's list (1, 2, ...)");
    if (dim == 2)
      comments.push_back("2D: discs of unit thickness; forces and energies per metre of "
                         "thickness");
    dem::io::HistoryWriter              history(out + "/history.csv", columns, comments);
    dem::io::SnapshotWriter<dim>        snapshots(out);
    dem::io::ContactSnapshotWriter<dim> chains(out);
    auto                                snapshot = [&] {
      snapshots.write(sim.particles, sim.time(), sim.n_steps());
      chains.write(dem::force_chains(sim), sim.time(), sim.n_steps());
    };
    std::unique_ptr<dem::io::TrajectoryWriter<dim>> trajectories;
    if (!trajectory_ids.empty())
      trajectories = std::make_unique<dem::io::TrajectoryWriter<dim>>(out + "/trajectories.csv",
                                                                      trajectory_ids);

    StageControl<dim> control;
    std::size_t       stage_number = 0; // 1, 2... during the stages; 0 without
    if (!stages.empty())
      sim.add_hook(dem::HookPoint::end_of_step, [&](dem::Simulation<dim> &s) { control.update(s); });

    const auto e0 = sim.energy();
    // The balance from here on (a relaxation before may have spent energy).
    const double initial_energy = e0.kinetic + e0.strain + e0.slip + e0.dashpot + e0.damping - e0.body_work -
                                  e0.wall_work;
    auto record = [&] {
      const auto          e   = sim.energy();
      std::vector<double> row = {sim.time(),
                                 static_cast<double>(sim.n_steps()),
                                 static_cast<double>(stage_number),
                                 sim.time_step(),
                                 e.kinetic,
                                 e.strain,
                                 e.slip,
                                 e.dashpot,
                                 e.damping,
                                 e.body_work,
                                 e.wall_work,
                                 e.kinetic + e.strain + e.slip + e.dashpot + e.damping - e.body_work -
                                     e.wall_work - initial_energy,
                                 sim.unbalanced_ratio(),
                                 sim.coordination_number(),
                                 static_cast<double>(sim.n_touching())};
      for (const auto &w : sim.walls)
        for (int d = 0; d < dim; ++d)
          row.push_back(w.force[d]);
      for (const auto &w : sim.walls)
        for (int d = 0; d < dim; ++d)
          row.push_back(w.displacement[d]);
      for (const auto w : servoed)
        {
          double stress = 0, target = 0;
          for (std::size_t k = 0; k < control.servo_walls().size(); ++k)
            if (control.servo_walls()[k] == w)
              {
                stress = control.servos()[k].measured_stress();
                target = control.servos()[k].target();
              }
          row.push_back(stress);
          row.push_back(target);
        }
      if (bonded)
        {
          row.push_back(static_cast<double>(sim.bonds().n_intact()));
          row.push_back(static_cast<double>(sim.n_broken_bonds(dem::BreakageMode::tension)));
          row.push_back(static_cast<double>(sim.n_broken_bonds(dem::BreakageMode::shear)));
        }
      for (const auto &region : regions)
        {
          const auto m = region.measure(sim);
          for (int a = 0; a < dim; ++a)
            for (int b = a; b < dim; ++b)
              row.push_back(m.stress(a, b));
          row.push_back(m.porosity);
          row.push_back(m.coordination_number);
          for (int a = 0; a < dim; ++a)
            for (int b = a; b < dim; ++b)
              row.push_back(m.fabric(a, b));
          for (int a = 0; a < dim; ++a)
            for (int b = a; b < dim; ++b)
              row.push_back(m.strain_rate(a, b));
          for (int a = 0; a < dim; ++a)
            row.push_back(m.velocity[a]);
        }
      history.add_row(row);
    };

    std::cout << "demfem generic study, " << dim << "D: " << sim.particles.size() << " particles, "
              << sim.walls.size() << " walls, contact law " << settings.contact_law << ", "
              << omp_get_max_threads() << " thread(s)\n"
              << "time step " << sim.time_step() << " s"
              << (settings.time_step > 0 ? " (fixed)"
                                         : " (" + std::to_string(settings.time_step_safety) + " x critical " +
                                               std::to_string(sim.critical_time_step()) + " s)")
              << ", verlet skin " << sim.skin() << " m\n"
              << "results in " << out << "/\n";

    record();
    snapshot();
    if (trajectories)
      trajectories->write(sim.particles, sim.time());
    double next_snapshot = snapshot_every > 0 ? snapshot_every : max_double;

    RunMonitor        monitor(stages.empty() ? limits : RunLimits{}, progress_every);
    const std::size_t timed_from = sim.n_steps(); // the wall clock counts from here, after the relaxation
    std::string       status     = "completed", message;
    int               exit_code  = 0;
    auto              after_step = [&] {
      if (sim.n_steps() % history_every == 0)
        record();
      if (trajectories && sim.n_steps() % trajectory_every == 0)
        trajectories->write(sim.particles, sim.time());
      if (sim.time() >= next_snapshot)
        {
          snapshot();
          next_snapshot += snapshot_every;
        }
    };
    struct StageResult
    {
      std::string name, reason;
      std::size_t steps;
      double      end_time, servo_error;
      std::size_t bonds_installed, particles_deleted;
      double      mass_deleted;
    };
    // The cracks so far (every broken bond, and glyphs for ParaView).
    auto write_cracks = [&] {
      if (bonded)
        dem::io::write_crack_files(out, sim.breakage_events());
    };
    std::vector<StageResult> stage_results;
    try
      {
        if (stages.empty())
          {
            while (!monitor.done(sim.time(), sim.n_steps(), sim.unbalanced_ratio()))
              {
                sim.step();
                after_step();
                monitor.progress(std::cout, sim.time(), sim.n_steps(), sim.unbalanced_ratio());
              }
            message = monitor.reason();
          }
        for (const auto &stage : stages)
          {
            ++stage_number;
            control.begin(sim, stage);
            const std::size_t first_step = sim.n_steps();
            std::cout << "stage " << stage_number << " '" << stage.name << "'";
            if (stage.bonds)
              std::cout << ": " << control.bonds_installed() << " " << stage.bonds->model
                        << " bonds installed";
            if (control.particles_deleted() > 0)
              std::cout << ": " << control.particles_deleted() << " particles deleted ("
                        << control.mass_deleted() << " kg), " << sim.particles.size() << " left";
            std::cout << "\n";
            std::string reason;
            monitor.begin_stage();
            while ((reason = control.finished(sim)).empty() || sim.n_steps() == first_step)
              {
                sim.step();
                after_step();
                if (monitor.due(sim.n_steps()))
                  {
                    std::ostringstream label;
                    label << "stage '" << stage.name << "'";
                    for (const auto &servo : control.servos())
                      label << " | servo " << servo.measured_stress() << " Pa (target " << servo.target()
                            << ")";
                    monitor.progress(std::cout, sim.time(), sim.n_steps(), sim.unbalanced_ratio(),
                                     label.str(), control.share(sim));
                  }
              }
            record();
            snapshot();
            write_cracks();
            stage_results.push_back({stage.name, reason, sim.n_steps() - first_step, sim.time(),
                                     control.servo_error(), control.bonds_installed(),
                                     control.particles_deleted(), control.mass_deleted()});
            std::cout << "stage '" << stage.name << "': " << reason << " after " << sim.n_steps() - first_step
                      << " steps, t = " << sim.time() << " s\n";
            message = "stage '" + stage.name + "' " + reason;
          }
      }
    catch (const dem::DivergenceError &e)
      {
        status    = "diverged";
        message   = e.what();
        exit_code = 2;
        std::cerr << "demfem: " << message << "\n";
      }
    // Whatever happened, what was computed is kept.
    record();
    snapshot();
    write_cracks();
    if (trajectories)
      {
        trajectories->write(sim.particles, sim.time());
        trajectories->flush();
      }
    history.flush();

    const auto         e             = sim.energy();
    const double       particle_mass = sim.total_mass();
    std::ostringstream json;
    json << "{\n"
         << "  \"study\": \"generic\",\n"
         << "  \"dimension\": " << dim << ",\n"
         << "  \"status\": \"" << status << "\",\n"
         << "  \"stop reason\": " << json_string(message) << ",\n"
         << "  \"particles\": " << sim.particles.size() << ",\n"
         << "  \"clumps\": " << sim.clumps.size() << ",\n"
         << (relaxation_report.empty() ? std::string() : "  \"relaxation\": \"" + relaxation_report + "\",\n")
         << "  \"walls\": " << sim.walls.size() << ",\n"
         << "  \"particle mass [kg]\": " << json_number(particle_mass) << ",\n"
         << "  \"steps\": " << sim.n_steps() << ",\n"
         << "  \"simulated time [s]\": " << json_number(sim.time()) << ",\n"
         << "  \"time step [s]\": " << json_number(sim.time_step()) << ",\n"
         << "  \"unbalanced ratio\": " << json_number(sim.unbalanced_ratio()) << ",\n"
         << "  \"coordination number\": " << json_number(sim.coordination_number()) << ",\n"
         << "  \"kinetic energy [J]\": " << json_number(e.kinetic) << ",\n"
         << "  \"strain energy [J]\": " << json_number(e.strain) << ",\n"
         << "  \"wall clock [s]\": " << json_number(monitor.elapsed()) << ",\n"
         << "  \"steps per second\": "
         << json_number((sim.n_steps() - timed_from) / std::max(monitor.elapsed(), 1e-9)) << ",\n";
    if (bonded)
      json << "  \"intact bonds\": " << sim.bonds().n_intact() << ",\n"
           << "  \"tension cracks\": " << sim.n_broken_bonds(dem::BreakageMode::tension) << ",\n"
           << "  \"shear cracks\": " << sim.n_broken_bonds(dem::BreakageMode::shear) << ",\n"
           << "  \"cracks\": \"cracks.csv\",\n"
           << "  \"crack glyphs\": \"cracks.vtp\",\n";
    json << "  \"stages\": [";
    for (std::size_t k = 0; k < stage_results.size(); ++k)
      {
        const auto &r = stage_results[k];
        json << (k ? ",\n" : "\n") << "    {\"name\": " << json_string(r.name)
             << ", \"end\": " << json_string(r.reason) << ", \"steps\": " << r.steps
             << ", \"end time [s]\": " << json_number(r.end_time)
             << ", \"largest servo error at the end\": " << json_number(r.servo_error)
             << ", \"bonds installed\": " << r.bonds_installed
             << ", \"particles deleted\": " << r.particles_deleted
             << ", \"mass deleted [kg]\": " << json_number(r.mass_deleted) << "}";
      }
    json << (stage_results.empty() ? "" : "\n  ") << "]\n}\n";
    dem::io::write_file_atomically(out + "/summary.json", json.str());
    std::cout << "done: " << (message.empty() ? status : message) << " after " << sim.n_steps()
              << " steps, t = " << sim.time() << " s, unbalanced ratio " << sim.unbalanced_ratio() << "\n";
    return exit_code;
  }

  template int run_generic_study<2>(Deck &, const StudySetup &);
  template int run_generic_study<3>(Deck &, const StudySetup &);
} // namespace studies
