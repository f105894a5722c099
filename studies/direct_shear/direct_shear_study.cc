#include <dem/generate/random_packing.h>
#include <dem/generate/relaxation.h>
#include <dem/io/atomic_file.h>
#include <dem/io/history_writer.h>
#include <dem/io/snapshot_writer.h>
#include <dem/measure/force_chains.h>
#include <dem/measure/measurement_region.h>
#include <dem/simulation.h>
#include <dem/walls/servo_controller.h>
#include <studies/common/json.h>
#include <studies/common/model_sections.h>
#include <studies/common/plot_script.h>
#include <studies/common/stage_loop.h>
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
  void declare_direct_shear_study(Deck &deck, const StudySetup &setup)
  {
    const int   dim       = setup.dimension;
    const auto &materials = setup.names.materials;
    const auto &regions   = setup.names.regions;
    declare_model_sections(deck, dim, materials);
    declare_region_sections(deck, dim, regions,
                            "from the centre of the specimen (mid-width, mid-height) at the end "
                            "of consolidation; the region stays there while the lower box moves. "
                            "Recorded in each test's history besides the default circles");
    deck.enter("direct shear");
    deck.declare("box width", "61.8e-3", Double(1e-9, max_double), "m",
                 "Inner width of the shear box (textbook: 61.8 mm).");
    deck.declare("specimen height", "20e-3", Double(1e-9, max_double), "m",
                 "Height of the specimen the particle count is computed for (20 mm).");
    deck.declare("generation height", "60e-3", Double(1e-9, max_double), "m",
                 "Height of the box the particles are first generated in without overlap "
                 "(method 2: 60 mm); the top and bottom walls then compress the specimen by "
                 "servo control. The boxes part at half this height.");
    deck.declare("specimen method", dim == 2 ? "servo compression" : "radius expansion",
                 dealii::Patterns::Selection("servo compression|radius expansion"), "",
                 "servo compression (the textbook's method 2): generate in the box of the "
                 "generation height, then servo the lid and the bottom towards each other; "
                 "radius expansion (method 1): generate at 0.7 of the radii in the specimen's "
                 "place, expand back in steps with relaxation, then servo the lid.");
    deck.declare("porosity", "0.16", Double(0.01, 0.99), "-",
                 "Porosity of the specimen at the specimen height: sets the particle count "
                 "N = (1 - n) W H / mean(pi r^2).");
    declare_specimen_entries(deck, "0.2e-3", "0.4e-3", "box walls");
    deck.declare("specimen from", "", Anything(), "",
                 "A specimen.checkpoint that an earlier run of this deck wrote after its "
                 "preparation: the tests start from it instead of preparing the specimen again "
                 "(the box and the materials must be those of the deck). Empty: prepare.");
    deck.declare("normal stresses", "100e3, 200e3, 300e3, 400e3",
                 dealii::Patterns::List(Double(0, max_double)), "Pa",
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
    declare_servo_entries(deck, "0.5");
    declare_lab_test_entries(deck, "results/direct_shear", "plot_direct_shear.py");
    deck.leave();
  }

  namespace
  {
    /// The walls of a shear box: the upper box stays, the lower box moves.
    struct ShearBox
    {
      std::size_t              lid, bottom;
      std::vector<std::size_t> upper, lower; // all walls of each box, lid and bottom included
    };

    /// What differs between the 2D box (segments) and the 3D cylindrical box.
    template <int dim>
    struct ShearGeometry;

    template <>
    struct ShearGeometry<2>
    {
      static constexpr const char *particles = "discs";

      /// Eight walls: lid, bottom, two sides of each box and two wing walls at
      /// the level `gap` where the boxes part. Width w, lid at `top`.
      static ShearBox build(dem::Simulation<2> &sim, const double w, const double top, const double gap,
                            const double wing, const std::uint16_t material)
      {
        using S = dem::WallShape<2>::Segment;
        using V = dem::Vector<2>;
        const V c(0.5 * w, gap);
        auto    add = [&](const std::string &name, const V &a, const V &b) {
          sim.walls.emplace_back(name, S{a, b}, c, material);
          return sim.walls.size() - 1;
        };
        ShearBox box;
        box.lid    = add("lid", V(-wing, top), V(w + wing, top));
        box.bottom = add("bottom", V(-wing, 0), V(w + wing, 0));
        box.upper  = {box.lid, add("upper left", V(0, gap), V(0, gap + 2 * top)),
                      add("upper right", V(w, gap), V(w, gap + 2 * top)),
                      add("upper wing", V(w, gap), V(w + wing, gap))};
        box.lower  = {box.bottom, add("lower left", V(0, -top), V(0, gap)),
                      add("lower right", V(w, -top), V(w, gap)), add("lower wing", V(-wing, gap), V(0, gap))};
        return box;
      }

      /// Height of a horizontal wall.
      static double level(const dem::Simulation<2> &s, const std::size_t w)
      {
        return std::get<dem::WallShape<2>::Segment>(s.walls[w].shape).a[1];
      }

      static double area(const double w) { return w; }

      /// A point on the vertical axis of the box at height z.
      static dem::Vector<2> axis_point(const double w, const double z) { return {0.5 * w, z}; }

      /// The generation box, and which centres are inside the specimen.
      static std::pair<dem::Vector<2>, dem::Vector<2>> region(const double w, const double h)
      {
        return {dem::Vector<2>(0, 0), dem::Vector<2>(w, h)};
      }
      static std::function<bool(const dem::Vector<2> &, double)> inside(double) { return {}; }

      /// Default measurement circles: on the axis and a quarter of the width
      /// either side, radius 0.4 of the height (at most an eighth of the width).
      static std::vector<dem::Vector<2>> circle_offsets(const double w)
      {
        return {dem::Vector<2>(-0.25 * w, 0), dem::Vector<2>(0, 0), dem::Vector<2>(0.25 * w, 0)};
      }
      static double circle_radius(const double w, const double h) { return std::min(0.4 * h, 0.125 * w); }
    };

    template <>
    struct ShearGeometry<3>
    {
      static constexpr const char *particles = "spheres";

      /// An annulus in the plane z about the vertical axis, outside radius r, as
      /// 16 planar quads whose inner edges lie outside the circle.
      static void add_annulus(dem::Simulation<3> &sim, const std::string &name, const double r,
                              const double width, const double z, const std::uint16_t material,
                              std::vector<std::size_t> &into)
      {
        const int    n  = 16;
        const double ri = r / std::cos(dem::pi / n), ro = ri + width;
        for (int k = 0; k < n; ++k)
          {
            const double         a = 2 * dem::pi * k / n, b = 2 * dem::pi * (k + 1) / n;
            const dem::Vector<3> p0(ri * std::cos(a), ri * std::sin(a), z),
                p1(ro * std::cos(a), ro * std::sin(a), z), p2(ro * std::cos(b), ro * std::sin(b), z),
                p3(ri * std::cos(b), ri * std::sin(b), z);
            sim.walls.emplace_back(name + " " + std::to_string(k),
                                   dem::walls::make_convex_facet({p0, p1, p2, p3}), dem::Vector<3>(0, 0, z),
                                   material);
            into.push_back(sim.walls.size() - 1);
          }
      }

      /// The cylindrical box of diameter w: upper ring and lower cup (cylinders,
      /// contact from inside), lid and bottom (square facets), and two annular
      /// wing walls at the level `gap`.
      static ShearBox build(dem::Simulation<3> &sim, const double w, const double top, const double gap,
                            const double wing, const std::uint16_t material)
      {
        const double r = 0.5 * w, e = r + wing;
        using V     = dem::Vector<3>;
        auto square = [&](const std::string &name, const double z) {
          sim.walls.emplace_back(name,
                                 dem::walls::make_convex_facet(
                                     {V(-e, -e, z), V(e, -e, z), V(e, e, z), V(-e, e, z)}),
                                 V(0, 0, z), material);
          return sim.walls.size() - 1;
        };
        auto ring = [&](const std::string &name, const double z0, const double height) {
          dem::walls::Cylinder c;
          c.base_centre         = V(0, 0, z0);
          c.axis                = V::UnitZ();
          c.radius              = r;
          c.height              = height;
          c.contact_from_inside = true;
          sim.walls.emplace_back(name, c, V(0, 0, z0 + 0.5 * height), material);
          return sim.walls.size() - 1;
        };
        ShearBox box;
        box.lid    = square("lid", top);
        box.bottom = square("bottom", 0);
        box.upper  = {box.lid, ring("upper ring", gap, 2 * top)};
        box.lower  = {box.bottom, ring("lower cup", -top, top + gap)};
        add_annulus(sim, "upper wing", r, wing, gap, material, box.upper);
        add_annulus(sim, "lower wing", r, wing, gap, material, box.lower);
        return box;
      }

      static double level(const dem::Simulation<3> &s, const std::size_t w)
      {
        return std::get<dem::walls::ConvexFacet>(s.walls[w].shape).vertices[0][2];
      }

      static double area(const double w) { return dem::pi * 0.25 * w * w; }

      static dem::Vector<3> axis_point(double, const double z) { return {0, 0, z}; }

      static std::pair<dem::Vector<3>, dem::Vector<3>> region(const double w, const double h)
      {
        return {dem::Vector<3>(-0.5 * w, -0.5 * w, 0), dem::Vector<3>(0.5 * w, 0.5 * w, h)};
      }
      static std::function<bool(const dem::Vector<3> &, double)> inside(const double w)
      {
        return [w](const dem::Vector<3> &x, const double r) { return std::hypot(x[0], x[1]) + r <= 0.5 * w; };
      }

      /// Default measurement spheres: nineteen on a hexagonal pattern in the
      /// mid-plane that fills the cross-section (the axis, six at w/5, six at
      /// sqrt(3) w/5 and six at 2 w/5 from it), radius w/10 (at most 0.45 of the
      /// height): neighbours touch and the outer six touch the ring. Equal
      /// spheres on a regular pattern sample the cross-section evenly, the
      /// softer zone along the ring included, so their mean is the
      /// cross-section's mean stress (spheres in the core alone read some 5 %
      /// high in the loose specimen).
      static std::vector<dem::Vector<3>> circle_offsets(const double w)
      {
        std::vector<dem::Vector<3>>     out      = {dem::Vector<3>::Zero()};
        const double                    s        = 0.2 * w;
        const std::pair<double, double> shells[] = {{s, 0.0}, {std::sqrt(3.0) * s, 0.5}, {2 * s, 0.0}};
        for (const auto &[distance, turn] : shells)
          for (int k = 0; k < 6; ++k)
            {
              const double angle = dem::pi * (k + turn) / 3;
              out.emplace_back(distance * std::cos(angle), distance * std::sin(angle), 0);
            }
        return out;
      }
      static double circle_radius(const double w, const double h) { return std::min(0.45 * h, 0.1 * w); }
    };

    std::string case_name(const double sigma)
    {
      std::ostringstream s;
      s << "sigma_" << std::setprecision(6) << sigma / 1e3 << "kPa";
      return s.str();
    }
  } // namespace

  template <int dim>
  int run_direct_shear_study(Deck &deck, const StudySetup &setup)
  {
    const auto &material_names = setup.names.materials;
    const auto &region_names   = setup.names.regions;
    using G                    = ShearGeometry<dim>;
    dem::SimulationSettings<dim>  settings;
    std::vector<dem::Vector<dim>> domain;
    read_simulation_section(deck, settings, domain, Energies::not_reported);
    std::vector<dem::Material> materials;
    const MaterialTable        table = read_material_sections(deck, material_names, materials);
    // Deck regions, their centres relative to the specimen's centre.
    const auto region_offsets = read_region_sections<dim>(deck, region_names);

    deck.enter("direct shear");
    const double          w = deck.get_double("box width"), h = deck.get_double("specimen height");
    const double          hg = deck.get_double("generation height"), porosity = deck.get_double("porosity");
    const bool            method_2 = deck.get("specimen method") == "servo compression";
    const SpecimenEntries entries  = read_specimen_entries(deck, table);
    const auto           &radii    = entries.radii;
    const auto particle_material = entries.particle_material, wall_material = entries.wall_material;
    const auto seed = entries.seed;
    if (method_2 && hg <= h)
      deck.fail("generation height", "a height above the specimen height");
    const std::string     specimen_from = deck.get("specimen from");
    const auto            sigmas        = deck.get_numbers("normal stresses");
    const double          sigma_prepare = deck.get_double("preparation stress");
    const double          mu_prepare    = deck.get_double("preparation friction");
    const double          mu_shear      = deck.get_double("shearing friction");
    const double          velocity      = deck.get_double("shear velocity");
    const double          displacement  = deck.get_double("shear displacement");
    const LabTestControls control       = read_lab_test_entries(deck);
    const std::string     out           = control.output;
    if (sigmas.empty())
      deck.fail("normal stresses", "at least one normal stress");
    deck.leave();

    // ---- specimen: as many particles as give the porosity at the specimen height
    // (mean of r^dim over the uniform distribution).
    const double a = radii.minimum, b = radii.maximum;
    const double mean_rd     = b > a ? (std::pow(b, dim + 1) - std::pow(a, dim + 1)) / ((dim + 1) * (b - a))
                                     : std::pow(a, dim);
    const double mean_volume = dem::Dimension<dim>::volume(1.0) * mean_rd;
    const double expected    = (1 - porosity) * G::area(w) * h / mean_volume;
    try
      {
        dem::check_particle_budget(expected);
      }
    catch (const dem::ParticleBudgetError &e)
      {
        throw DeckError("bad deck " + deck.file() + ", section 'direct shear': " + e.what() +
                        " ('box width', 'specimen height' and the radii)");
      }
    const auto n                          = static_cast<std::size_t>(std::llround(expected));
    materials[particle_material].friction = mu_prepare;
    dem::Simulation<dim> prep(settings);
    prep.materials = materials;
    // Method 2: generated in the tall box, then compressed by lid and bottom;
    // method 1: generated smaller in the specimen's place, then expanded.
    const double   top = method_2 ? hg : h;
    const ShearBox box = G::build(prep, w, top, 0.5 * top, displacement + 4 * radii.maximum, wall_material);
    const double   shrink         = method_2 ? 1.0 : 0.7;
    dem::RadiusDistribution small = radii;
    small.minimum *= shrink;
    small.maximum *= shrink;
    std::vector<dem::PlacedParticle<dim>> placed;
    const bool                            restored = !specimen_from.empty();
    try
      {
        const auto region = G::region(w, top);
        if (!restored)
          placed = dem::place_without_overlap<dim>(n, small, region.first, region.second, seed, 2000,
                                                   G::inside(w));
      }
    catch (const std::exception &e)
      {
        throw DeckError("bad deck " + deck.file() + ", section 'direct shear': " + e.what() +
                        " (raise 'generation height' or 'porosity')");
      }
    std::uint64_t id = 1;
    for (const auto &p : placed)
      prep.particles.add(p.centre, p.radius, materials[particle_material].density, particle_material, id++);
    set_domain(prep, domain);
    try
      {
        if (!restored)
          prep.initialize();
        else
          {
            const auto walls = prep.walls;
            prep.restore_checkpoint(specimen_from);
            bool same = prep.walls.size() == walls.size();
            for (std::size_t k = 0; same && k < walls.size(); ++k)
              same = prep.walls[k].name == walls[k].name;
            if (!same || prep.materials.size() != materials.size())
              throw std::runtime_error(specimen_from +
                                       " holds another box or other materials than the deck's");
          }
      }
    catch (const std::invalid_argument &e)
      {
        throw DeckError("bad deck " + deck.file() + ": " + e.what());
      }
    catch (const std::runtime_error &e)
      {
        if (!restored)
          throw;
        throw DeckError("bad deck " + deck.file() + ", section 'direct shear', key 'specimen from': " +
                        e.what() + " (expected a specimen.checkpoint written by a run of this deck)");
      }
    std::cout << "demfem direct shear, " << dim << "D: " << prep.particles.size() << " " << G::particles
              << " (porosity " << porosity << " at " << h * 1e3 << " mm), box " << w * 1e3
              << " mm wide, time step " << prep.time_step() << " s\n";

    const dem::Vector<dim> up   = dem::Vector<dim>::Unit(dim - 1);
    auto                   area = [w](const dem::Simulation<dim> &) { return G::area(w); };
    if (shrink < 1 && !restored)
      {
        // Radius expansion back to the deck's radii, in steps with relaxation.
        const int steps = 4;
        for (int k = 1; k <= steps; ++k)
          {
            const double factor = std::pow(1.0 / shrink, 1.0 / steps);
            for (std::size_t i = 0; i < prep.particles.size(); ++i)
              prep.particles.set_radius(i, prep.particles.radius[i] * factor,
                                        materials[particle_material].density);
            prep.request_rebuild();
            prep.run(2000);
          }
      }
    dem::ServoController<dim> lid_servo({box.lid}, -up, area, sigma_prepare, control.servo_max_velocity,
                                        control.servo_gain);
    dem::ServoController<dim> bottom_servo({box.bottom}, up, area, sigma_prepare, control.servo_max_velocity,
                                           control.servo_gain);
    lid_servo.set_integral_steps(control.servo_integral_steps);
    bottom_servo.set_integral_steps(control.servo_integral_steps);
    prep.add_hook(dem::HookPoint::end_of_step, [&](dem::Simulation<dim> &s) {
      lid_servo.update(s);
      if (method_2) // method 2 compresses from both ends
        bottom_servo.update(s);
    });
    RunLimits  no_limits;
    RunMonitor monitor(no_limits, control.progress_interval);
    auto       settled = [&](const dem::Simulation<dim> &s, const dem::ServoController<dim> &servo) {
      return s.unbalanced_ratio() < control.equilibrium_ratio && servo.relative_error() < 0.01;
    };
    Convergence bottom_share;
    const bool  prepared =
        restored ||
        run_until(
            prep, control.max_stage_steps,
            [&] { return settled(prep, lid_servo) && (!method_2 || bottom_servo.relative_error() < 0.01); },
            [] {}, monitor,
            [&] {
              std::ostringstream s;
              s << "preparation | lid " << lid_servo.measured_stress() / 1e3 << " kPa, bottom "
                << bottom_servo.measured_stress() / 1e3 << " kPa, target " << sigma_prepare / 1e3 << " kPa";
              return s.str();
            },
            [&, share = SettleShare()]() mutable {
              return std::min(share(prep.unbalanced_ratio(), control.equilibrium_ratio,
                                    lid_servo.relative_error(), 0.01),
                              method_2 ? bottom_share.share(bottom_servo.relative_error(), 0.01) : 1.0);
            });
    auto height = [&](const dem::Simulation<dim> &s) {
      return G::level(s, box.lid) - G::level(s, box.bottom);
    };
    double solid = 0;
    for (const double r : prep.particles.radius)
      solid += dem::Dimension<dim>::volume(r);
    const double prepared_height   = height(prep);
    const double prepared_porosity = 1 - solid / (G::area(w) * prepared_height);
    std::cout << "specimen prepared" << (prepared ? "" : " (stage cap reached)") << ": height "
              << prepared_height * 1e3 << " mm, porosity " << prepared_porosity << ", coordination number "
              << prep.coordination_number() << "\n";
    {
      dem::io::SnapshotWriter<dim> specimen(out, "specimen");
      specimen.write(prep.particles, prep.time(), prep.n_steps());
      dem::io::ContactSnapshotWriter<dim>(out, "specimen_contacts")
          .write(dem::force_chains(prep), prep.time(), prep.n_steps());
      write_gradation<dim>(out + "/gradation.csv", prep.particles.radius);
      if (!restored)
        prep.save_checkpoint(out + "/specimen.checkpoint");
    }

    // ---- one test per normal stress, each from the prepared specimen.
    struct Result
    {
      double      sigma, peak, residual, peak_displacement, max_servo_error, inertial_number;
      double      region_stress_after_consolidation;
      double      initial_stiffness;
      std::string status;
      /// Overlaps of the touching particle pairs over the smaller radius
      /// after consolidation and at the end: mean, largest.
      double overlap_mean_consolidated = 0, overlap_largest_consolidated = 0;
      double overlap_mean_end = 0, overlap_largest_end = 0;
    };
    std::vector<Result> results;
    int                 exit_code = 0;
    for (const double sigma : sigmas)
      {
        const std::string name                = case_name(sigma);
        const std::string dir                 = out + "/" + name;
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
        dem::ServoController<dim> servo({box.lid}, -up, area, sigma, control.servo_max_velocity,
                                        control.servo_gain);
        servo.set_integral_steps(control.servo_integral_steps);
        sim.add_hook(dem::HookPoint::end_of_step, [&](dem::Simulation<dim> &s) { servo.update(s); });

        std::cout << name << ": consolidation\n";
        Result r{sigma, 0, 0, 0, 0, 0, 0, 0, "completed"};
        // The default measurement circles (spheres) at mid-height; the history
        // reports their mean.
        const auto offsets = G::circle_offsets(w);
        auto       region  = [&] {
          const double                hh     = height(sim);
          const double                z      = G::level(sim, box.lid) - 0.5 * hh;
          const double                radius = G::circle_radius(w, hh);
          const double                share  = 1.0 / static_cast<double>(offsets.size());
          dem::RegionMeasurement<dim> mean;
          mean.porosity = 0;
          for (const auto &offset : offsets)
            {
              const auto m =
                  dem::MeasurementRegion<dim>("centre", G::axis_point(w, z) + offset, radius).measure(sim);
              mean.stress += share * m.stress;
              mean.porosity += share * m.porosity;
              mean.coordination_number += share * m.coordination_number;
            }
          return mean;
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
            if (!run_until(
                    sim, control.max_stage_steps, [&] { return settled(sim, servo); }, [] {}, monitor,
                    label("consolidation"),
                    [&, share = SettleShare()]() mutable {
                      return share(sim.unbalanced_ratio(), control.equilibrium_ratio, servo.relative_error(),
                                   0.01);
                    }))
              r.status = "consolidation did not reach equilibrium within the step cap";
            r.region_stress_after_consolidation = region().stress(dim - 1, dim - 1);
            const auto consolidated             = dem::particle_overlap_ratios(sim);
            r.overlap_mean_consolidated         = consolidated.mean;
            r.overlap_largest_consolidated      = consolidated.largest;

            // Shearing: the lower box moves at the shear velocity.
            for (const auto wall : box.lower)
              sim.walls[wall].velocity = velocity * dem::Vector<dim>::Unit(0);
            const double                             x0 = sim.walls[box.bottom].displacement[0];
            const double                             y0 = sim.walls[box.lid].displacement[dim - 1];
            std::vector<dem::MeasurementRegion<dim>> deck_regions;
            const dem::Vector<dim> specimen_centre = G::axis_point(w, G::level(sim, box.lid) -
                                                                          0.5 * height(sim));
            for (const auto &r0 : region_offsets)
              deck_regions.emplace_back(r0.name(), specimen_centre + r0.centre(), r0.radius());
            std::vector<std::pair<std::string, std::string>> columns = {{"time", "s"},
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
                                                                        {"circle coordination number", "-"},
                                                                        {"bottom normal stress", "Pa"}};
            for (const auto &region : deck_regions)
              for (const auto &[column, unit] :
                   std::vector<std::pair<std::string, std::string>>{{"normal stress", "Pa"},
                                                                    {"shear stress", "Pa"},
                                                                    {"porosity", "-"},
                                                                    {"coordination number", "-"}})
                columns.push_back({region.name() + " " + column, unit});
            dem::io::HistoryWriter history(
                dir + "/history.csv", columns,
                {"demfem direct shear test, " + std::to_string(dim) + "D, normal stress " +
                     json_number(sigma) + " Pa",
                 "vertical displacement of the lid: compression positive, dilation negative",
                 "bottom normal stress: the vertical load of the particles on the bottom wall / nominal area "
                 "(the lid's plus what the box walls carry)",
                 "shear stress: horizontal load of the particles on the upper box / nominal area "
                 "(2D: box width)",
                 dim == 2 ? "circle: mean of three measurement circles at mid-height, a quarter of "
                            "the width apart; stresses compression positive"
                          : "circle: mean of nineteen measurement spheres at mid-height on a "
                            "hexagonal pattern filling the cross-section, radius a tenth of the "
                            "diameter; stresses compression positive",
                 dim == 2 ? "2D: discs of unit thickness" : "3D: spheres"});
            dem::io::SnapshotWriter<dim>        snapshots(dir);
            dem::io::ContactSnapshotWriter<dim> chains(dir);
            auto                                snapshot = [&] {
              snapshots.write(sim.particles, sim.time(), sim.n_steps());
              chains.write(dem::force_chains(sim), sim.time(), sim.n_steps());
            };
            snapshot();
            const double        snapshot_step = control.snapshots_per_test > 0
                                                    ? displacement / static_cast<double>(control.snapshots_per_test)
                                                    : max_double;
            double              next_snapshot = snapshot_step;
            std::vector<double> dx_series, tau_series;
            auto                shear_stress = [&] {
              double f = 0;
              for (const auto wall : box.upper)
                f += sim.walls[wall].force[0];
              return f / G::area(w);
            };
            auto record = [&] {
              const double        dx  = sim.walls[box.bottom].displacement[0] - x0;
              const double        dy  = -(sim.walls[box.lid].displacement[dim - 1] - y0);
              const double        tau = shear_stress();
              const double        hh  = height(sim);
              const auto          m   = region();
              std::vector<double> row = {sim.time(),
                                         dx,
                                         dy,
                                         servo.measured_stress(),
                                         tau,
                                         tau / std::max(servo.measured_stress(), 1e-300),
                                         1 - solid / (G::area(w) * hh),
                                         sim.coordination_number(),
                                         sim.unbalanced_ratio(),
                                         m.stress(dim - 1, dim - 1),
                                         m.stress(0, dim - 1),
                                         m.porosity,
                                         m.coordination_number,
                                         -sim.walls[box.bottom].force[dim - 1] / G::area(w)};
              for (const auto &region : deck_regions)
                {
                  const auto q = region.measure(sim);
                  row.insert(row.end(), {q.stress(dim - 1, dim - 1), q.stress(0, dim - 1), q.porosity,
                                         q.coordination_number});
                }
              history.add_row(row);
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
                  if (sim.n_steps() % control.history_interval == 0)
                    record();
                  if (sim.walls[box.bottom].displacement[0] - x0 >= next_snapshot)
                    {
                      snapshot();
                      next_snapshot += snapshot_step;
                    }
                },
                monitor, label("shearing"),
                [&] { return (sim.walls[box.bottom].displacement[0] - x0) / displacement; });
            record();
            snapshot();
            history.flush();
            // Peak, and residual as the mean over the last 10 % of the displacement.
            const auto peak     = std::max_element(tau_series.begin(), tau_series.end());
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
            // Initial shear stiffness: slope of tau against dx up to a quarter of
            // the displacement at the peak (least squares).
            std::vector<double> x0s, t0s;
            for (std::size_t k = 0; k < dx_series.size(); ++k)
              if (dx_series[k] <= 0.25 * r.peak_displacement)
                {
                  x0s.push_back(dx_series[k]);
                  t0s.push_back(tau_series[k]);
                }
            r.initial_stiffness   = x0s.size() >= 3 ? fit_line(x0s, t0s).second
                                                    : std::numeric_limits<double>::quiet_NaN();
            const auto overlaps   = dem::particle_overlap_ratios(sim);
            r.overlap_mean_end    = overlaps.mean;
            r.overlap_largest_end = overlaps.largest;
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
        std::cout << name << ": peak shear stress " << r.peak / 1e3 << " kPa, residual " << r.residual / 1e3
                  << " kPa\n";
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
    const auto         peak_fit     = fit_line(s, peaks);
    const auto         residual_fit = fit_line(s, residuals);
    const double       deg          = 180.0 / dem::pi;
    std::ostringstream json;
    json << "{\n  \"study\": \"direct shear\",\n  \"dimension\": " << dim << ",\n"
         << "  \"particles\": " << n << ",\n"
         << "  \"specimen height [m]\": " << json_number(prepared_height) << ",\n"
         << "  \"specimen porosity\": " << json_number(prepared_porosity) << ",\n"
         << "  \"specimen method\": \"" << (method_2 ? "servo compression" : "radius expansion") << "\",\n"
         << "  \"specimen prepared to equilibrium\": "
         << (restored   ? "null"
             : prepared ? "true"
                        : "false")
         << ",\n"
         << "  \"specimen checkpoint\": "
         << json_string(restored ? specimen_from : out + "/specimen.checkpoint")
         << ",\n  \"specimen restored from the checkpoint\": " << (restored ? "true" : "false") << ",\n"
         << "  \"time step [s]\": " << json_number(prep.time_step()) << ",\n"
         << "  \"peak friction angle [deg]\": " << json_number(std::atan(peak_fit.second) * deg) << ",\n"
         << "  \"peak cohesion [Pa]\": " << json_number(peak_fit.first) << ",\n"
         << "  \"residual friction angle [deg]\": " << json_number(std::atan(residual_fit.second) * deg)
         << ",\n"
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
             << ", \"initial shear stiffness [Pa/m]\": " << json_number(r.initial_stiffness)
             << ", \"largest servo error during shearing\": " << json_number(r.max_servo_error)
             << ", \"inertial number\": " << json_number(r.inertial_number)
             << ", \"circle normal stress after consolidation [Pa]\": "
             << json_number(r.region_stress_after_consolidation) << ", \"stiffness number k_n / (sigma d)\": "
             << json_number(
                    stiffness_number(materials[particle_material], r.sigma, radii.minimum + radii.maximum))
             << ", \"mean overlap ratio after consolidation\": " << json_number(r.overlap_mean_consolidated)
             << ", \"largest overlap ratio after consolidation\": "
             << json_number(r.overlap_largest_consolidated)
             << ", \"mean overlap ratio at the end\": " << json_number(r.overlap_mean_end)
             << ", \"largest overlap ratio at the end\": " << json_number(r.overlap_largest_end)
             << ", \"history\": " << json_string(case_name(r.sigma) + "/history.csv")
             << ", \"status\": " << json_string(r.status) << "}" << (k + 1 < results.size() ? "," : "")
             << "\n";
      }
    json << "  ]\n}\n";
    dem::io::write_file_atomically(out + "/summary.json", json.str());
    std::cout << "peak friction angle " << std::atan(peak_fit.second) * deg << " deg, cohesion "
              << peak_fit.first / 1e3 << " kPa; residual " << std::atan(residual_fit.second) * deg << " deg, "
              << residual_fit.first / 1e3 << " kPa; " << monitor.elapsed() << " s wall clock\nresults in "
              << out << "/\n";

    if (control.plots)
      run_plot_script("plot_direct_shear.py", {out});
    return exit_code;
  }

  template int run_direct_shear_study<2>(Deck &, const StudySetup &);
  template int run_direct_shear_study<3>(Deck &, const StudySetup &);
} // namespace studies
