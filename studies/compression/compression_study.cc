#include <dem/bonds/breakage_events.h>
#include <dem/contact/contact_laws.h>
#include <dem/crushing/crushing_criterion.h>
#include <dem/generate/agglomerate.h>
#include <dem/generate/random_packing.h>
#include <dem/generate/relaxation.h>
#include <dem/io/atomic_file.h>
#include <dem/io/history_writer.h>
#include <dem/io/snapshot_writer.h>
#include <dem/measure/agglomerate_fragments.h>
#include <dem/measure/breakage_monitor.h>
#include <dem/measure/force_chains.h>
#include <dem/measure/measurement_region.h>
#include <dem/simulation.h>
#include <dem/walls/servo_controller.h>
#include <studies/common/json.h>
#include <studies/common/model_sections.h>
#include <studies/common/plot_script.h>
#include <studies/common/stage_loop.h>
#include <studies/common/study_state.h>
#include <studies/compression/compression_results.h>
#include <studies/compression/compression_study.h>
#include <studies/compression/crushing_entries.h>
#include <studies/compression/membrane.h>
#include <studies/run_monitor.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

namespace studies
{
  std::string compression_section(const int dim) { return dim == 2 ? "biaxial" : "triaxial"; }

  std::string compression_case_name(const double confining)
  {
    std::ostringstream s;
    s << "confining_" << std::setprecision(6) << confining / 1e3 << "kPa";
    return s.str();
  }

  void declare_compression_study(Deck &deck, const StudySetup &setup)
  {
    const int   dim       = setup.dimension;
    const auto &materials = setup.names.materials;
    const auto &regions   = setup.names.regions;
    declare_model_sections(deck, dim, materials);
    declare_region_sections(deck, dim, regions,
                            "from the centre of the specimen at the end of consolidation; the "
                            "region stays there while the specimen is compressed");
    deck.enter(compression_section(dim));
    deck.declare("specimen width", "40e-3", Double(1e-9, max_double), "m",
                 "Width of the specimen between the side walls (x).");
    if (dim == 2)
      {
        deck.declare("packing", "random", Selection("random|hexagonal"), "",
                     "random: PFC's ball distribute at the porosity, relaxed; hexagonal: a regular "
                     "packing of discs of the maximum radius in rows along x, touching (no "
                     "rearrangement: a response that is a smooth function of the micro-parameters, "
                     "for calibration tests and closed forms).");
        deck.declare("confinement", "walls", Selection("walls|membrane"), "",
                     "walls: rigid side walls under servo control; membrane: after consolidation "
                     "(between walls) the side walls give way to two chains of bonded discs loaded "
                     "by the confining pressure, which bend and bulge with the specimen so that "
                     "shear bands form freely.");
        deck.declare("membrane particle radius", "0", Double(0, max_double), "m",
                     "Radius of the membrane discs (adjusted a little so that touching discs span "
                     "the height); 0: half the minimum radius.");
        deck.declare("membrane stiffness ratio", "1", Double(1e-6, max_double), "-",
                     "Normal and shear stiffness of the membrane discs over the particle material's "
                     "(their contacts with the grains: springs in series).");
        deck.declare("membrane link stiffness ratio", "1", Double(1e-9, max_double), "-",
                     "Stiffness of the ties between neighbouring membrane discs (contact bonds that "
                     "resist separation and shear, not compression: the chains shorten with the "
                     "specimen, their discs overlapping, and carry hardly any axial load), over the "
                     "particle material's normal stiffness.");
      }
    if (dim == 3)
      {
        deck.declare("specimen shape", "cube", Selection("cube|cylinder"), "",
                     "cube: a box specimen between six walls, the four side walls under servo "
                     "control (true triaxial); cylinder: a cylindrical specimen of diameter "
                     "'specimen width' between the platens, confined by a cylindrical wall whose "
                     "radius a radial servo adjusts to hold the confining pressure.");
        deck.declare("intermediate stress", "confining", Selection("confining|b value|plane strain"), "",
                     "What the front and back walls (y) of the cube do during the axial loading: "
                     "confining: hold the confining pressure like the left and right walls (x); "
                     "b value: hold sigma_y = sigma_x + b (sigma_z - sigma_x), b the 'intermediate "
                     "stress ratio' (true triaxial); plane strain: stand still (zero strain along y). "
                     "With b value or plane strain the friction angle and Poisson's ratio take "
                     "sigma_x and the x strain as the lateral ones.");
        deck.declare("intermediate stress ratio", "0.5", Double(0, 1), "-",
                     "b = (sigma_2 - sigma_3) / (sigma_1 - sigma_3) of the true triaxial test "
                     "('intermediate stress = b value').");
        deck.declare("specimen depth", "40e-3", Double(1e-9, max_double), "m",
                     "Depth of the cubical specimen between the front and back walls (y); a "
                     "cylinder takes its width.");
      }
    deck.declare("specimen height", "80e-3", Double(1e-9, max_double), "m",
                 std::string("Height of the specimen between the platens (") + (dim == 2 ? "y" : "z") + ").");
    declare_distribution_entries(deck, "0.2", "the specimen (consolidation then compacts it)");
    declare_specimen_entries(deck, "0.4e-3", "0.6e-3", "walls and platens");
    deck.declare("confining pressures", "100e3, 200e3, 300e3, 400e3",
                 dealii::Patterns::List(Double(0, max_double)), "Pa",
                 "Confining pressures, one test each from the same distributed specimen.");
    deck.declare("consolidation friction", "0", Double(0, max_double), "-",
                 "Particle friction while all walls compress the specimen to the confining "
                 "pressure: 0 gives a dense specimen, the shearing friction or more a loose one.");
    deck.declare("shearing friction", "0.5", Double(0, max_double), "-",
                 "Particle friction during the axial compression.");
    deck.declare("axial strain rate", "0.5", Double(0, max_double), "1/s",
                 "Rate at which the platens shorten the specimen (each moves at half of "
                 "rate x height; quasi-static: see the inertial number in summary.json).");
    deck.declare("axial strain", "0.15", Double(0, 0.9), "-",
                 "Axial strain (h0 - h) / h0 at the end of each test.");
    deck.declare("loading", "monotonic", Selection("monotonic|cyclic stress|cyclic strain"), "",
                 "monotonic: the platens shorten the specimen at the axial strain rate to the axial "
                 "strain; cyclic stress: the platens under servo control, the deviator stress "
                 "cycling between 'minimum deviator' and 'maximum deviator' (after a ramp to the "
                 "minimum over a quarter period); cyclic strain: the platens cycling the axial "
                 "strain between -'strain amplitude' and +'strain amplitude' about the consolidated "
                 "state. The side walls hold the confining pressure throughout.");
    deck.declare("cycles", "10", Integer(1), "-", "Number of cycles of a cyclic loading.");
    deck.declare("cycle period", "0.05", Double(1e-9, max_double), "s",
                 "Duration of one cycle (quasi-static when long against the time a wave takes to "
                 "cross the specimen).");
    deck.declare("waveform", "sine", Selection("sine|triangle"), "",
                 "Shape of the cycles: sine, or triangle (constant rate up and down).");
    deck.declare("minimum deviator", "0", Double(-max_double, max_double), "Pa",
                 "Least deviator stress of the stress-controlled cycles; below zero (extension): "
                 "two-way cycles, the deviator a wave about the mean of the two deviators that "
                 "starts there and rises first.");
    deck.declare("maximum deviator", "100e3", Double(0, max_double), "Pa",
                 "Largest deviator stress of the stress-controlled cycles.");
    deck.declare("strain amplitude", "1e-3", Double(0, 0.5), "-",
                 "Axial strain amplitude of the strain-controlled cycles.");
    deck.declare("cyclic confinement", "confining pressure", Selection("confining pressure|constant volume"),
                 "",
                 "What the side walls do during cyclic loading. confining pressure: hold it (drained); "
                 "constant volume: move so that the specimen's volume stays that of the consolidated "
                 "state, the lateral stress measured (the DEM way to an undrained test of a saturated "
                 "specimen: the change of the lateral stress is the pore pressure's, and the mean stress "
                 "the mean effective stress). The platens' servo of stress-controlled cycles then holds "
                 "the axial stress at the lateral stress plus the deviator. Side walls only (no "
                 "membrane, no cylinder; a cube with 'intermediate stress = confining').");
    deck.declare("liquefaction mean stress ratio", "0.05", Double(0, 1), "-",
                 "Constant-volume cycles stop once the mean effective stress falls to this share of "
                 "the confining pressure (liquefaction: the stress ratio goes to zero)...");
    deck.declare("liquefaction strain", "0.025", Double(0, 0.5), "-",
                 "... or once the axial strain reaches this amplitude (either way) from the "
                 "consolidated state; the summary gives the cycles to the first of the two.");
    deck.declare("critical state share", "0.4", Double(0.01, 1), "-",
                 "The critical state is the mean stress state over this last share of the axial "
                 "strain (the specimen should deform at constant volume there).");
    deck.declare("modulus strain", "1e-3", Double(1e-9, 1), "-",
                 "The axial strain of the secant modulus 'secant modulus at the modulus strain' "
                 "(E at a strain, besides E50): (q(eps) - q0) / eps from the start of the axial loading.");
    // The side walls' servo: the largest PFC gain (the walls' contacts are much
    // stiffer than the specimen behind them) with an integral term.
    declare_servo_entries(deck, "0.5", "200", "1");
    deck.declare("checkpoint interval", "0", Integer(0), "steps",
                 "Steps between checkpoints while a test loads the specimen (0: none): "
                 "restart.state in the output directory and the model checkpoint it names, "
                 "written atomically; the state also records each test when it is done.");
    deck.declare("restart", "false", dealii::Patterns::Bool(), "",
                 "Continue a run that stopped: the tests restart.state records as done are "
                 "kept, the test under way continues from its last checkpoint bit for bit, the "
                 "others run. Without a restart.state the run starts afresh.");
    declare_lab_test_entries(deck, "results/" + compression_section(dim), "plot_compression.py");
    compression::declare_crushing_entries(deck, dim);
    deck.leave();
  }

  namespace
  {
    /// A hexagonal packing of touching discs of radius r in [0, size]: rows
    /// along x, each row R/2 off the one below, as many rows and discs per
    /// row as fit (2D; 3D gives none).
    template <int dim>
    std::vector<dem::PlacedParticle<dim>> hexagonal_packing(const double r, const dem::Vector<dim> &size)
    {
      std::vector<dem::PlacedParticle<dim>> placed;
      if constexpr (dim == 2)
        {
          const double rise = std::sqrt(3.0) * r;
          for (std::size_t row = 0; r + row * rise + r <= size[1]; ++row)
            for (double x = row % 2 ? 2 * r : r; x + r <= size[0]; x += 2 * r)
              placed.push_back({dem::Vector<dim>(x, r + row * rise), r});
        }
      return placed;
    }

    /**
     * The walls around the specimen. A box: 2 dim walls, walls[2 a] below and
     * walls[2 a + 1] above the specimen along axis a; the last axis is the
     * platens'. A cylinder (3D): the platens walls[4] and walls[5] and one
     * confining cylinder about the vertical axis whose radius a radial servo
     * changes (walls[0..3] all name it); its lateral "axes" are one, radial.
     */
    template <int dim>
    struct SpecimenBox
    {
      std::array<std::size_t, 2 * dim> walls{};
      dem::Vector<dim>                 lower, upper; // the faces' initial coordinates
      bool                             cylinder = false;
      /// 2D: the membrane that replaced the side walls during the axial loading.
      const compression::Membrane *membrane = nullptr;

      static constexpr int axial = dim - 1;

      /// Lateral axes with their own strain and stress (a cylinder: one).
      int lateral_axes() const { return cylinder ? 1 : axial; }

      double radius(const dem::Simulation<dim> &s) const
      {
        if constexpr (dim == 3)
          if (cylinder)
            return std::get<dem::walls::Cylinder>(s.walls[walls[0]].shape).radius;
        return 0.5 * (upper[0] - lower[0]);
      }
      /// Position of the face of wall `k` along its axis.
      double face(const dem::Simulation<dim> &s, const int k) const
      {
        const int a = k / 2;
        if constexpr (dim == 2)
          if (membrane && a == 0)
            return membrane->inner_edge(s, k == 1);
        if (cylinder && a != axial)
          return 0.5 * (lower[a] + upper[a]) + (k % 2 == 0 ? -1.0 : 1.0) * radius(s);
        return (k % 2 == 0 ? lower[a] : upper[a]) + s.walls[walls[k]].displacement[a];
      }
      double length(const dem::Simulation<dim> &s, const int a) const
      {
        if constexpr (dim == 2)
          if (membrane && a == 0) // the mean width
            return membrane->area(s) / length(s, 1);
        return face(s, 2 * a + 1) - face(s, 2 * a);
      }
      /// Area of the faces normal to axis a (2D: a length, unit thickness); a
      /// cylinder's lateral area for its lateral axes.
      double area(const dem::Simulation<dim> &s, const int a) const
      {
        if (cylinder)
          {
            const double r = radius(s);
            return a == axial ? dem::pi * r * r : 2 * dem::pi * r * length(s, axial);
          }
        double out = 1;
        for (int b = 0; b < dim; ++b)
          if (b != a)
            out *= length(s, b);
        return out;
      }
      double volume(const dem::Simulation<dim> &s) const
      {
        if constexpr (dim == 2)
          if (membrane)
            return membrane->area(s);
        if (cylinder)
          return area(s, axial) * length(s, axial);
        double out = 1;
        for (int a = 0; a < dim; ++a)
          out *= length(s, a);
        return out;
      }
      /// Mean compressive stress of the two walls normal to axis a; a
      /// cylinder's radial stress for its lateral axes.
      double stress(const dem::Simulation<dim> &s, const int a) const
      {
        if (cylinder && a != axial)
          return s.walls[walls[0]].radial_load / area(s, a);
        if constexpr (dim == 2)
          if (membrane && a == 0)
            return membrane->lateral_load(s) / length(s, 1);
        const double load = 0.5 * (s.walls[walls[2 * a + 1]].force[a] - s.walls[walls[2 * a]].force[a]);
        return load / area(s, a);
      }
      /// Mean stress of the lateral axes (the side walls').
      double lateral_stress(const dem::Simulation<dim> &s) const
      {
        double l = 0;
        for (int a = 0; a < axial; ++a)
          l += stress(s, a) / axial;
        return l;
      }
      /// Mean stress of all axes.
      double mean_stress(const dem::Simulation<dim> &s) const
      {
        return (lateral_stress(s) * axial + stress(s, axial)) / dim;
      }
      dem::Vector<dim> centre(const dem::Simulation<dim> &s) const
      {
        dem::Vector<dim> c;
        for (int a = 0; a < dim; ++a)
          c[a] = 0.5 * (face(s, 2 * a) + face(s, 2 * a + 1));
        return c;
      }
      /// Whether a particle (centre x, radius r) lies in the cylinder's cross-section.
      bool inside(const dem::Vector<dim> &x, const double r) const
      {
        if (!cylinder)
          return true;
        const double dx = x[0] - 0.5 * (lower[0] + upper[0]), dy = x[1] - 0.5 * (lower[1] + upper[1]);
        return std::hypot(dx, dy) + r <= 0.5 * (upper[0] - lower[0]);
      }
    };

    /// Walls on the faces of the box [lo, hi], each reaching `reach` of the
    /// box's size beyond its edges so that the corners stay closed while the
    /// walls move. With `cylinder` (3D), the platens and a confining cylinder
    /// of diameter hi[0] - lo[0] about the box's vertical axis, reaching as far
    /// beyond the platens.
    template <int dim>
    SpecimenBox<dim> build_box(dem::Simulation<dim> &sim, const dem::Vector<dim> &lo,
                               const dem::Vector<dim> &hi, const double reach, const std::uint16_t material,
                               const bool cylinder = false)
    {
      static const char *names2[] = {"left", "right", "bottom", "top"};
      static const char *names3[] = {"left", "right", "front", "back", "bottom", "top"};
      SpecimenBox<dim>   box;
      box.lower                   = lo;
      box.upper                   = hi;
      box.cylinder                = cylinder;
      const dem::Vector<dim> size = hi - lo;
      const dem::Vector<dim> c    = 0.5 * (lo + hi);
      for (int k = 0; k < 2 * dim; ++k)
        {
          const int    a    = k / 2;
          const double x    = k % 2 == 0 ? lo[a] : hi[a];
          const char  *name = dim == 2 ? names2[k] : names3[k];
          if constexpr (dim == 2)
            {
              const int      b = 1 - a;
              dem::Vector<2> p, q;
              p[a] = q[a] = x;
              p[b]        = lo[b] - reach * size[b];
              q[b]        = hi[b] + reach * size[b];
              sim.walls.emplace_back(name, dem::WallShape<2>::Segment{p, q}, c, material);
            }
          else
            {
              if (cylinder && a != SpecimenBox<dim>::axial)
                {
                  if (k == 0)
                    sim.walls.emplace_back("cylinder",
                                           dem::walls::Cylinder{dem::Vector<3>(c[0], c[1],
                                                                               lo[2] - reach * size[2]),
                                                                dem::Vector<3>::Unit(2), 0.5 * size[0],
                                                                (1 + 2 * reach) * size[2], true},
                                           c, material);
                  box.walls[k] = sim.walls.size() - 1;
                  continue;
                }
              // Corners counter-clockwise about the inward normal: the axes
              // (a + 1, a + 2) span the face with e_b x e_c = e_a.
              const int b = (a + 1) % 3, cc = (a + 2) % 3;
              auto      corner = [&](const int i, const int j) {
                dem::Vector<3> p;
                p[a]  = x;
                p[b]  = i ? hi[b] + reach * size[b] : lo[b] - reach * size[b];
                p[cc] = j ? hi[cc] + reach * size[cc] : lo[cc] - reach * size[cc];
                return p;
              };
              std::vector<dem::Vector<3>> points = {corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)};
              if (k % 2 == 1)
                std::reverse(points.begin(), points.end());
              sim.walls.emplace_back(name, dem::walls::make_convex_facet(points), c, material);
            }
          box.walls[k] = sim.walls.size() - 1;
        }
      return box;
    }

    /// The per-cycle results of a test as CSV.
    void write_cycles(const std::string &file, const std::vector<compression::CycleResult> &cycles,
                      const std::string &section, const double sigma, const std::string &loading)
    {
      std::ostringstream s;
      s << "# demfem " << section << " test, confining pressure " << json_number(sigma) << " Pa, " << loading
        << ": one row per cycle; strains from the start of the cycles, compression positive\n"
        << "cycle,accumulated axial strain [-],accumulated volumetric strain [-],maximum deviator [Pa],"
           "minimum deviator [Pa],axial strain range [-],secant modulus [Pa],damping ratio [-],largest axial "
           "strain [-],least axial strain [-],mean stress at the end [Pa],least mean stress [Pa]\n"
        << std::setprecision(10);
      for (const auto &c : cycles)
        s << c.cycle << "," << c.accumulated_axial_strain << "," << c.accumulated_volumetric_strain << ","
          << c.deviator_maximum << "," << c.deviator_minimum << "," << c.axial_strain_range << ","
          << c.secant_modulus << "," << c.damping_ratio << "," << c.axial_strain_maximum << ","
          << c.axial_strain_minimum << "," << c.mean_stress_end << "," << c.mean_stress_minimum << "\n";
      dem::io::write_file_atomically(file, s.str());
    }

    /// A number with all the digits of a double (for checks to round-off).
    std::string all_digits(const double x)
    {
      if (!std::isfinite(x))
        return "null";
      std::ostringstream s;
      s << std::setprecision(17) << x;
      return s.str();
    }

    std::string case_name(const double sigma) { return compression_case_name(sigma); }

    /// One test's numbers for the summary.
    struct Result
    {
      double                                confining = 0;
      compression::TestResults              macro;
      std::vector<compression::CycleResult> cycles;
      double                                consolidated_porosity = 0, consolidated_coordination = 0;
      double                                max_servo_error = 0, inertial_number = 0, wall_clock = 0;
      /// The time step at the start of the loading (a restart keeps it).
      double time_step = 0;
      /// Mean (sigma_y - sigma_x) / (sigma_z - sigma_x) over the critical state (3D cube).
      double intermediate_ratio = std::numeric_limits<double>::quiet_NaN();
      /// 2D membrane: particles of the specimen outside the membrane at the end.
      double escaped = 0;
      /// Crushable grains: grains crushed, Hardin's Br, Einav's B and the
      /// broken-bond fraction at the end, the particles' mass at the start of
      /// the loading and at the end [kg], the particles at the end.
      double crushed = 0, relative_breakage = 0, breakage_index = 0, broken_bonds = 0;
      double mass_start = 0, mass_end = 0, particles_end = 0;
      /// Constant-volume cycles: the largest relative change of the volume,
      /// and the cycles to liquefaction (NaN where it did not liquefy).
      double volume_error = 0;
      /// Overlaps of the touching particle pairs over the smaller radius at
      /// the end of consolidation and at the end of the test: mean, largest.
      double      overlap_mean_consolidated = 0, overlap_largest_consolidated = 0;
      double      overlap_mean_end = 0, overlap_largest_end = 0;
      double      liquefaction_cycles    = std::numeric_limits<double>::quiet_NaN();
      std::string liquefaction_criterion = "none"; ///< "mean effective stress", "axial strain"
      std::string status                 = "completed";
    };

    // ---- the state of a run, for checkpoints and restarts.
    void write(StateOut &o, const Result &r)
    {
      const auto &m = r.macro;
      o << r.confining << m.peak_deviator << m.axial_strain_at_peak << m.peak_friction_angle
        << m.peak_axial_stress << m.peak_lateral_stress << m.critical_deviator << m.critical_friction_angle
        << m.critical_axial_stress << m.critical_lateral_stress << m.secant_modulus_50 << m.poisson_ratio_50
        << m.dilatancy_angle << m.final_volumetric_strain << m.largest_volumetric_strain
        << r.consolidated_porosity << r.consolidated_coordination << r.max_servo_error << r.inertial_number
        << r.wall_clock << r.status << r.intermediate_ratio << r.escaped << r.crushed << r.relative_breakage
        << r.breakage_index << r.broken_bonds << r.mass_start << r.mass_end << r.particles_end << r.time_step
        << r.volume_error << r.liquefaction_cycles << r.overlap_mean_consolidated
        << r.overlap_largest_consolidated << r.overlap_mean_end << r.overlap_largest_end
        << r.liquefaction_criterion << r.cycles.size();
      for (const auto &c : r.cycles)
        o << c.cycle << c.accumulated_axial_strain << c.accumulated_volumetric_strain << c.deviator_maximum
          << c.deviator_minimum << c.axial_strain_range << c.secant_modulus << c.damping_ratio
          << c.axial_strain_maximum << c.axial_strain_minimum << c.mean_stress_end << c.mean_stress_minimum;
    }

    void read(StateIn &in, Result &r)
    {
      auto &m = r.macro;
      in >> r.confining >> m.peak_deviator >> m.axial_strain_at_peak >> m.peak_friction_angle >>
          m.peak_axial_stress >> m.peak_lateral_stress >> m.critical_deviator >> m.critical_friction_angle >>
          m.critical_axial_stress >> m.critical_lateral_stress >> m.secant_modulus_50 >> m.poisson_ratio_50 >>
          m.dilatancy_angle >> m.final_volumetric_strain >> m.largest_volumetric_strain >>
          r.consolidated_porosity >> r.consolidated_coordination >> r.max_servo_error >> r.inertial_number >>
          r.wall_clock >> r.status >> r.intermediate_ratio >> r.escaped >> r.crushed >> r.relative_breakage >>
          r.breakage_index >> r.broken_bonds >> r.mass_start >> r.mass_end >> r.particles_end >>
          r.time_step >> r.volume_error >> r.liquefaction_cycles >> r.overlap_mean_consolidated >>
          r.overlap_largest_consolidated >> r.overlap_mean_end >> r.overlap_largest_end >>
          r.liquefaction_criterion;
      std::size_t n = 0;
      in >> n;
      r.cycles.resize(n);
      for (auto &c : r.cycles)
        in >> c.cycle >> c.accumulated_axial_strain >> c.accumulated_volumetric_strain >>
            c.deviator_maximum >> c.deviator_minimum >> c.axial_strain_range >> c.secant_modulus >>
            c.damping_ratio >> c.axial_strain_maximum >> c.axial_strain_minimum >> c.mean_stress_end >>
            c.mean_stress_minimum;
    }

    /// A test under way at a checkpoint: what its loading loop carries.
    template <int dim>
    struct Running
    {
      std::size_t                      test = 0;
      std::string                      model; ///< the model checkpoint file
      std::uint64_t                    loading_start_step = 0;
      double                           t0 = 0, h0 = 0, v0 = 0, next_snapshot = 0;
      std::vector<double>              l0, face0;
      int                              cycle_now = 0;
      Result                           r;
      std::vector<double>              servo_states;    ///< measured, velocity, drift of each servo
      std::vector<double>              rotation, start; ///< by id, flattened
      std::vector<double>              region_centres;  ///< the deck regions', flattened
      std::vector<std::vector<double>> rows;            ///< the history so far (the curves are read off it)
      std::vector<std::string>         snapshot_files, chain_files;
      std::vector<double>              snapshot_times, chain_times;
      std::vector<std::uint64_t>       snapshot_steps, snapshot_sizes, chain_sizes;
      /// Crushable grains: the gradation curves so far (gradation.csv's rows)
      /// and the share of the loading at which the next one is due.
      std::string gradation_rows;
      double      next_gradation = 0;
    };

    template <int dim>
    struct RunState
    {
      std::string                 relaxation;
      std::vector<Result>         done;
      std::optional<Running<dim>> running;
    };

    constexpr const char *state_magic = "demfem-compression-state-3";

    template <int dim>
    std::string state_text(const RunState<dim> &st)
    {
      StateOut o;
      o << std::string(state_magic) << dim << st.relaxation << st.done.size();
      for (const auto &r : st.done)
        write(o, r);
      o << static_cast<int>(st.running.has_value());
      if (st.running)
        {
          const auto &u = *st.running;
          o << u.test << u.model << u.loading_start_step << u.t0 << u.h0 << u.v0 << u.next_snapshot << u.l0
            << u.face0 << u.cycle_now;
          write(o, u.r);
          o << u.servo_states << u.rotation << u.start << u.region_centres << u.rows.size();
          for (const auto &row : u.rows)
            o << row;
          o << u.snapshot_files << u.snapshot_times << u.snapshot_steps << u.snapshot_sizes << u.chain_files
            << u.chain_times << u.chain_sizes << u.gradation_rows << u.next_gradation;
        }
      return o.str();
    }

    template <int dim>
    RunState<dim> read_state(const std::string &file)
    {
      std::ifstream      f(file, std::ios::binary);
      std::ostringstream text;
      text << f.rdbuf();
      StateIn       in(text.str(), file);
      RunState<dim> st;
      std::string   magic;
      int           d = 0;
      in >> magic;
      if (magic != state_magic)
        in.fail(std::string("'") + state_magic + "'");
      in >> d;
      if (d != dim)
        in.fail("a state of a " + std::to_string(dim) + "D run");
      std::size_t n = 0;
      in >> st.relaxation >> n;
      st.done.resize(n);
      for (auto &r : st.done)
        read(in, r);
      int running = 0;
      in >> running;
      if (running)
        {
          Running<dim> u;
          in >> u.test >> u.model >> u.loading_start_step >> u.t0 >> u.h0 >> u.v0 >> u.next_snapshot >>
              u.l0 >> u.face0 >> u.cycle_now;
          read(in, u.r);
          std::size_t rows = 0;
          in >> u.servo_states >> u.rotation >> u.start >> u.region_centres >> rows;
          u.rows.resize(rows);
          for (auto &row : u.rows)
            in >> row;
          in >> u.snapshot_files >> u.snapshot_times >> u.snapshot_steps >> u.snapshot_sizes >>
              u.chain_files >> u.chain_times >> u.chain_sizes >> u.gradation_rows >> u.next_gradation;
          st.running = std::move(u);
        }
      return st;
    }
  } // namespace

  template <int dim>
  int run_compression_study(Deck &deck, const StudySetup &setup)
  {
    const auto                   &material_names = setup.names.materials;
    const auto                   &region_names   = setup.names.regions;
    constexpr int                 axial          = SpecimenBox<dim>::axial;
    dem::SimulationSettings<dim>  settings;
    std::vector<dem::Vector<dim>> domain;
    read_simulation_section(deck, settings, domain, Energies::not_reported);
    std::vector<dem::Material> materials;
    const MaterialTable        table          = read_material_sections(deck, material_names, materials);
    const auto                 region_offsets = read_region_sections<dim>(deck, region_names);

    const std::string section = compression_section(dim);
    deck.enter(section);
    dem::Vector<dim> size;
    size[0]                          = deck.get_double("specimen width");
    size[axial]                      = deck.get_double("specimen height");
    const bool   cylinder            = dim == 3 && deck.get("specimen shape") == "cylinder";
    const bool   membrane            = dim == 2 && deck.get("confinement") == "membrane";
    const double membrane_radius     = membrane ? (deck.get_double("membrane particle radius") > 0
                                                       ? deck.get_double("membrane particle radius")
                                                       : 0.5 * deck.get_double("minimum radius"))
                                                : 0.0;
    const double membrane_ratio      = membrane ? deck.get_double("membrane stiffness ratio") : 0.0;
    const double membrane_link_ratio = membrane ? deck.get_double("membrane link stiffness ratio") : 0.0;
    if (membrane && settings.contact_law == "hertz")
      deck.fail("confinement", "walls with the hertz law (the membrane discs are linear)");
    const std::string intermediate = dim == 3 ? deck.get("intermediate stress") : std::string("confining");
    const double      b_ratio      = dim == 3 ? deck.get_double("intermediate stress ratio") : 0.0;
    if (cylinder && intermediate != "confining")
      deck.fail("intermediate stress", "'confining' for a cylindrical specimen (its wall is one)");
    // The y walls of the cube follow sigma_x + b (sigma_z - sigma_x), or stand still.
    const bool b_control = intermediate == "b value", plane_strain = intermediate == "plane strain";
    if constexpr (dim == 3)
      size[1] = cylinder ? size[0] : deck.get_double("specimen depth");
    const bool            hexagonal    = dim == 2 && deck.get("packing") == "hexagonal";
    const auto            distribution = read_distribution_entries(deck);
    const double          porosity     = distribution.porosity;
    const SpecimenEntries specimen     = read_specimen_entries(deck, table);
    const auto           &radii        = specimen.radii;
    const auto particle_material = specimen.particle_material, wall_material = specimen.wall_material;
    const auto seed = specimen.seed;
    if (2 * radii.maximum >= size.minCoeff())
      deck.fail("maximum radius", "a radius well below half the specimen's smallest side");
    const compression::CrushingEntries crushing = compression::read_crushing_entries(deck, dim, radii.minimum,
                                                                                     radii.maximum, seed);
    if (crushing.enabled && membrane)
      {
        deck.enter("crushing");
        deck.fail("enabled", "false with 'confinement = membrane' (the membrane's discs would crush and "
                             "count in the gradation), or 'confinement = walls'");
      }
    const auto        pressures      = deck.get_numbers("confining pressures");
    const double      mu_consolidate = deck.get_double("consolidation friction");
    const double      mu_shear       = deck.get_double("shearing friction");
    const double      rate           = deck.get_double("axial strain rate");
    const double      final_strain   = deck.get_double("axial strain");
    const double      critical_share = deck.get_double("critical state share");
    const double      modulus_strain = deck.get_double("modulus strain");
    const std::string loading        = deck.get("loading");
    const bool        cyclic         = loading != "monotonic";
    const bool        stress_cycles  = loading == "cyclic stress";
    const auto        n_cycles       = static_cast<int>(deck.get_integer("cycles"));
    const double      period         = deck.get_double("cycle period");
    const bool        sine           = deck.get("waveform") == "sine";
    const double      q_min          = deck.get_double("minimum deviator");
    const double      q_max          = deck.get_double("maximum deviator");
    const double      amplitude      = deck.get_double("strain amplitude");
    if (stress_cycles && !(q_max > q_min))
      deck.fail("maximum deviator", "a deviator above 'minimum deviator'");
    if (loading == "cyclic strain" && !(amplitude > 0))
      deck.fail("strain amplitude", "a positive amplitude");
    const bool   constant_volume     = cyclic && deck.get("cyclic confinement") == "constant volume";
    const double liquefaction_ratio  = deck.get_double("liquefaction mean stress ratio");
    const double liquefaction_strain = deck.get_double("liquefaction strain");
    if (!cyclic && deck.get("cyclic confinement") == "constant volume")
      deck.fail("cyclic confinement", "'confining pressure' with monotonic loading (or a cyclic 'loading')");
    if (constant_volume && (membrane || cylinder || intermediate != "confining"))
      deck.fail("cyclic confinement", std::string("'confining pressure' with ") +
                                          (membrane   ? "a membrane"
                                           : cylinder ? "a cylindrical specimen"
                                                      : "'intermediate stress = " + intermediate + "'") +
                                          " (constant volume moves rigid side walls)");
    const LabTestControls control = read_lab_test_entries(deck);
    const double          alpha = control.servo_gain, integral = control.servo_integral_steps,
                 v_max      = control.servo_max_velocity;
    const double      ratio = control.equilibrium_ratio, progress_every = control.progress_interval;
    const auto        max_steps = control.max_stage_steps, every = control.history_interval;
    const auto        n_snapshots      = control.snapshots_per_test;
    const std::string out              = control.output;
    const bool        plots            = control.plots;
    const auto        checkpoint_every = static_cast<std::uint64_t>(deck.get_integer("checkpoint interval"));
    const bool        restart          = deck.get_bool("restart");
    if (pressures.empty())
      deck.fail("confining pressures", "at least one confining pressure");
    for (const double p : pressures)
      if (!(p > 0))
        deck.fail("confining pressures", "positive pressures (the servos hold them)");
    if (!(rate > 0))
      deck.fail("axial strain rate", "a positive strain rate");
    if (!(final_strain > 0))
      deck.fail("axial strain", "a positive axial strain");
    if (!cyclic && modulus_strain >= final_strain)
      std::cerr << "demfem: warning: " << deck.file() << ", section " << deck.section()
                << ", key 'modulus strain'"
                << ": " << modulus_strain << " is not below 'axial strain' (" << final_strain
                << "): the secant modulus at the modulus strain will be null\n";
    deck.leave();

    // ---- a restart: the state of the run that stopped.
    const std::string            state_file    = out + "/restart.state";
    const std::string            specimen_file = out + "/specimen.checkpoint";
    std::optional<RunState<dim>> resumed;
    if (restart && std::filesystem::exists(state_file))
      {
        try
          {
            resumed = read_state<dim>(state_file);
            if (resumed->done.size() > pressures.size() ||
                (resumed->running && resumed->running->test >= pressures.size()))
              throw std::runtime_error(state_file + " records more tests than the deck has");
            for (std::size_t k = 0; k < resumed->done.size(); ++k)
              if (resumed->done[k].confining != pressures[k])
                throw std::runtime_error(state_file + " was written for other confining pressures");
          }
        catch (const std::runtime_error &e)
          {
            throw DeckError("bad deck " + deck.file() + ", section '" + section +
                            "', key 'restart': " + e.what());
          }
        std::cout << "restart: " << resumed->done.size() << " tests done"
                  << (resumed->running ? ", one under way" : "") << "\n";
      }

    // ---- the specimen: PFC's ball distribute in the box, relaxed without friction.
    const dem::Vector<dim>                lo = dem::Vector<dim>::Zero(), hi = size;
    std::vector<dem::PlacedParticle<dim>> placed;
    dem::Simulation<dim>                  prep(settings);
    // A membrane lets the specimen spread along the (frictionless) platens:
    // they reach a whole width beyond the specimen then.
    SpecimenBox<dim> box = build_box(prep, lo, hi, membrane ? 1.0 : 0.25, wall_material, cylinder);
    try
      {
        if (!resumed && cylinder)
          placed = dem::distribute_with_overlap<dim>(
              porosity, radii, lo, hi, seed, distribution.overlap_limit,
              [&box](const dem::Vector<dim> &x, const double r) { return box.inside(x, r); },
              0.25 * dem::pi * size[0] * size[0] * size[axial]);
        else if (!resumed && hexagonal)
          placed = hexagonal_packing<dim>(radii.maximum, hi);
        else if (!resumed)
          placed = dem::distribute_with_overlap<dim>(porosity, radii, lo, hi, seed,
                                                     distribution.overlap_limit);
      }
    catch (const dem::ParticleBudgetError &e)
      {
        throw DeckError("bad deck " + deck.file() + ", section '" + section + "': " + e.what() +
                        " (the specimen's size entries and its radii)");
      }
    catch (const std::exception &e)
      {
        throw DeckError("bad deck " + deck.file() + ", section '" + section + "': " + e.what() +
                        " (raise 'porosity' or 'overlap limit')");
      }
    // The membrane discs' material: the grains' stiffness times the ratio,
    // frictionless; and the springs that join them.
    const auto membrane_material = static_cast<std::uint16_t>(materials.size());
    double     link_stiffness    = 0;
    if (membrane)
      {
        const auto   &grain = materials[particle_material].contact;
        dem::Material m;
        m.name     = "membrane";
        m.density  = materials[particle_material].density;
        m.friction = 0;
        m.contact.set("normal stiffness", membrane_ratio * grain.get("normal stiffness"));
        m.contact.set("shear stiffness", membrane_ratio * grain.get("shear stiffness"));
        link_stiffness = membrane_link_ratio * grain.get("normal stiffness");
        dem::for_each_contact_law([&](auto law) {
          if (settings.contact_law == decltype(law)::name)
            m.contact.fill_defaults(decltype(law)::entries());
        });
        materials.push_back(m);
      }
    materials[particle_material].friction = 0;
    prep.materials                        = materials;
    std::uint64_t id                      = 1;
    for (const auto &p : placed)
      prep.particles.add(p.centre, p.radius, materials[particle_material].density, particle_material, id++);
    set_domain(prep, domain);
    try
      {
        if (resumed)
          prep.restore_checkpoint(specimen_file);
        else
          prep.initialize();
      }
    catch (const std::invalid_argument &e)
      {
        throw DeckError("bad deck " + deck.file() + ": " + e.what());
      }
    const std::size_t n = prep.particles.size();
    std::cout << "demfem " << section << " compression, " << dim << "D: " << n
              << (dim == 2 ? " discs" : " spheres") << " distributed at porosity " << porosity << " in "
              << (cylinder ? "a cylinder of diameter " : "") << size[0] * 1e3
              << (dim == 3 && !cylinder ? " x " + json_number(size[1] * 1e3) : std::string()) << " x "
              << size[axial] * 1e3 << " mm, time step " << prep.time_step() << " s\n";
    std::string relaxation = resumed ? resumed->relaxation : std::string();
    if (!resumed)
      {
        const std::size_t relaxed_in =
            dem::relax_overlaps(prep, distribution.relaxation_tolerance, distribution.relaxation_steps,
                                relaxation_progress("distribution", distribution.relaxation_tolerance,
                                                    distribution.relaxation_steps, progress_every));
        std::ostringstream s;
        s << "distribution relaxed in " << relaxed_in << " steps, largest overlap "
          << dem::largest_overlap_ratio(prep) << " of a radius"
          << (relaxed_in >= distribution.relaxation_steps ? " (step cap reached)" : "");
        relaxation = s.str();
        std::filesystem::create_directories(out);
        prep.save_checkpoint(specimen_file);
      }
    std::cout << relaxation << "\n";
    double solid = 0;
    for (const double r : prep.particles.radius)
      solid += dem::Dimension<dim>::volume(r);
    {
      dem::io::SnapshotWriter<dim>(out, "specimen").write(prep.particles, prep.time(), prep.n_steps());
      write_gradation<dim>(out + "/gradation.csv", prep.particles.radius);
    }
    // Crushable grains by agglomerates: every grain a cluster of pebbles of its
    // mass (the same pebbles for every test and after a restart: they depend on
    // the specimen and the seed only); each test bonds them afresh.
    dem::AgglomerateMap     agglomerates;
    dem::ParticleStore<dim> pebbles;
    if (crushing.agglomerates())
      {
        pebbles = dem::build_agglomerates(prep.particles, crushing.agglomerate, agglomerates);
        std::cout << "agglomerates: " << pebbles.size() << " pebbles in " << agglomerates.n_agglomerates()
                  << " grains\n";
      }
    const dem::ParticleStore<dim> &specimen_particles = crushing.agglomerates() ? pebbles : prep.particles;
    // Agglomerates: porosities from the pebbles' volume (the voids within an
    // agglomerate count; the grains' circles interlock once they are pebbles).
    if (crushing.agglomerates())
      {
        solid = 0;
        for (const double r : pebbles.radius)
          solid += dem::Dimension<dim>::volume(r);
      }
    // Crushable grains: the breakage measures against the specimen's gradation
    // (each test starts from it: grains crush only while the platens load), of
    // the particles (replacement) or of the agglomerates' fragments.
    std::optional<dem::BreakageMonitor<dim>> breakage;
    double                                   initial_mass = 0;
    if (crushing.enabled)
      {
        try
          {
            if (crushing.agglomerates())
              breakage.emplace(
                  dem::whole_agglomerate_gradation(pebbles, agglomerates),
                  [&agglomerates](const dem::Simulation<dim> &s) {
                    return dem::fragment_gradation<dim>(dem::agglomerate_fragments(s, agglomerates));
                  },
                  crushing.einav_minimum_size, crushing.hardin_lower_size, crushing.fractal_dimension);
            else
              breakage.emplace(prep, crushing.einav_minimum_size, crushing.hardin_lower_size,
                               crushing.fractal_dimension);
          }
        catch (const std::invalid_argument &e)
          {
            throw DeckError("bad deck " + deck.file() + ", section '" + section +
                            " / crushing': " + e.what());
          }
        for (const double m : prep.particles.mass)
          initial_mass += m;
      }
    auto particle_mass = [](const dem::Simulation<dim> &s) {
      double m = 0;
      for (const double x : s.particles.mass)
        m += x;
      return m;
    };

    RunLimits           no_limits;
    RunMonitor          monitor(no_limits, progress_every);
    std::vector<Result> results;
    int                 exit_code = 0;
    std::string         last_model;
    // The time step of the tests' model (with agglomerates the pebbles' and
    // bonds', smaller than the grains' of the preparation), after the
    // consolidation (or the restore) of the first test this run simulates.
    double test_time_step = 0;
    for (std::size_t test = 0; test < pressures.size(); ++test)
      {
        const double sigma = pressures[test];
        if (resumed && test < resumed->done.size())
          {
            results.push_back(resumed->done[test]);
            continue;
          }
        const Running<dim> *resume  = resumed && resumed->running && resumed->running->test == test
                                          ? &*resumed->running
                                          : nullptr;
        const std::string   name    = case_name(sigma);
        const std::string   dir     = out + "/" + name;
        const double        started = monitor.elapsed();
        Result              r;
        r.confining = sigma;

        materials[particle_material].friction = mu_consolidate;
        dem::Simulation<dim> sim(prep.settings());
        sim.materials = materials;
        sim.particles = specimen_particles;
        sim.walls     = prep.walls;
        sim.initialize();
        // Agglomerates: the bonds within each (a restart finds them in the model).
        if (crushing.agglomerates() && !resume)
          dem::install_agglomerate_bonds(sim, agglomerates, crushing.bond,
                                         crushing.agglomerate.radius_variation);

        // Every wall servoed to the confining pressure along its inward normal
        // (a cylinder by its radius): the lateral servos first, then the
        // platens'.
        std::vector<dem::ServoController<dim>> servos;
        if (cylinder)
          servos.push_back(dem::ServoController<dim>::radial(
              {box.walls[0]}, [&box](const dem::Simulation<dim> &s) { return box.area(s, 0); }, sigma, v_max,
              alpha));
        for (int k = cylinder ? 2 * axial : 0; k < 2 * dim; ++k)
          {
            const int              a      = k / 2;
            const dem::Vector<dim> inward = (k % 2 == 0 ? 1.0 : -1.0) * dem::Vector<dim>::Unit(a);
            servos.emplace_back(
                std::vector<std::size_t>{box.walls[k]}, inward,
                [&box, a](const dem::Simulation<dim> &s) { return box.area(s, a); }, sigma, v_max, alpha);
          }
        for (auto &servo : servos)
          servo.set_integral_steps(integral);
        const std::size_t n_lateral = servos.size() - 2;
        const auto consolidation    = sim.add_hook(dem::HookPoint::end_of_step, [&](dem::Simulation<dim> &s) {
          for (auto &servo : servos)
            servo.update(s);
        });
        // Servos that act while the platens load the specimen: the lateral ones
        // (in plane strain the y walls stand still instead).
        const std::size_t n_loading   = membrane ? 0 : plane_strain ? 2 : n_lateral;
        auto              worst_error = [&](const bool lateral_only) {
          double e = 0;
          for (std::size_t k = 0; k < (lateral_only ? n_loading : servos.size()); ++k)
            e = std::max(e, servos[k].relative_error());
          return e;
        };
        auto label = [&](const std::string &stage) {
          return [&, stage] {
            std::ostringstream s;
            s << name << " " << stage << " | axial " << box.stress(sim, axial) / 1e3 << " kPa, lateral "
              << box.stress(sim, 0) / 1e3 << " kPa";
            return s.str();
          };
        };
        try
          {
            if (resume)
              {
                // Continue from the checkpoint: the model, the servos, the test so far.
                std::cout << name << ": continued from " << resume->model << "\n";
                sim.restore_checkpoint(resume->model);
                r          = resume->r;
                last_model = resume->model; // replaced by the next checkpoint
              }
            else
              {
                std::cout << name << ": consolidation\n";
                if (!run_until(
                        sim, max_steps,
                        [&] { return sim.unbalanced_ratio() < ratio && worst_error(false) < 0.01; }, [] {},
                        monitor, label("consolidation"),
                        [&, share = SettleShare()]() mutable {
                          return share(sim.unbalanced_ratio(), ratio, worst_error(false), 0.01);
                        }))
                  r.status = "consolidation did not reach equilibrium within the step cap";
                r.consolidated_porosity        = 1 - solid / box.volume(sim);
                r.consolidated_coordination    = sim.coordination_number();
                const auto overlaps            = dem::particle_overlap_ratios(sim);
                r.overlap_mean_consolidated    = overlaps.mean;
                r.overlap_largest_consolidated = overlaps.largest;
                r.time_step                    = sim.time_step();
              }
            if (test_time_step == 0)
              test_time_step = r.time_step;

            // Axial compression: friction on, the platens at the strain rate,
            // the lateral walls held at the confining pressure.
            sim.remove_hook(consolidation);
            sim.materials[particle_material].friction = mu_shear;
            sim.update_materials();
            // The membrane: the chains where the side walls were, the walls
            // moved well away (a restart finds both in the model).
            std::optional<compression::Membrane> sides;
            if constexpr (dim == 2)
              if (membrane)
                {
                  if (resume)
                    sides = compression::Membrane::recover(sim, membrane_material, sigma, box.walls[2],
                                                           box.walls[3]);
                  else
                    {
                      sides = compression::Membrane::build(sim, box.face(sim, 0), box.face(sim, 1),
                                                           box.face(sim, 2), box.face(sim, 3),
                                                           membrane_radius, membrane_material, link_stiffness,
                                                           sigma, box.walls[2], box.walls[3]);
                      for (int k = 0; k < 2; ++k)
                        {
                          auto &w = sim.walls[box.walls[k]];
                          w.velocity.setZero();
                          w.velocity[0] = k == 0 ? -1.0 : 1.0;
                          w.move(10 * box.length(sim, 0)); // ten widths away
                        }
                      sim.request_rebuild();
                    }
                  box.membrane = &*sides;
                  sim.add_hook(dem::HookPoint::post_force,
                               [&](dem::Simulation<dim> &s) { sides->apply_pressure(s); });
                  if (!resume)
                    {
                      // The specimen settles against the membrane, the platens
                      // still, before the loading starts.
                      std::cout << name << ": the membrane replaces the side walls\n";
                      for (auto &w : sim.walls)
                        w.velocity.setZero();
                      const std::size_t settle_start = sim.n_steps();
                      if (!run_until(
                              sim, max_steps,
                              [&] { // every 100 steps: the lateral stress sums over the contacts
                                return sim.n_steps() >= settle_start + 100 &&
                                       (sim.n_steps() - settle_start) % 100 == 0 &&
                                       sim.unbalanced_ratio() < ratio &&
                                       std::abs(box.stress(sim, 0) - sigma) < 0.01 * sigma;
                              },
                              [] {}, monitor, label("membrane settling"),
                              [&, share = SettleShare()]() mutable {
                                return share(sim.unbalanced_ratio(), ratio,
                                             std::abs(box.stress(sim, 0) - sigma) / sigma, 0.01);
                              }))
                        r.status = "the specimen did not settle against the membrane within the step cap";
                    }
                }
            std::vector<dem::StrainRateController<dim>> platens;
            if (!cyclic)
              for (int k = 2 * axial; k < 2 * dim; ++k)
                platens.emplace_back(
                    std::vector<std::size_t>{box.walls[k]},
                    (k % 2 == 0 ? 1.0 : -1.0) * dem::Vector<dim>::Unit(axial),
                    [&box](const dem::Simulation<dim> &s) { return box.length(s, axial); }, rate, 0.5);
            if (!resume)
              for (auto &w : sim.walls)
                w.velocity.setZero();
            // Cyclic loading: the time since its start, the cycle (0 during the
            // ramp to the minimum deviator), and the target of the platens.
            const double t0 = resume ? resume->t0 : sim.time();
            // Two-way stress cycles (a negative minimum) are a wave about the
            // mean deviator, reached by the ramp when it is not zero.
            const bool   two_way = stress_cycles && q_min < 0;
            const double q_mean = 0.5 * (q_min + q_max), q_amplitude = 0.5 * (q_max - q_min);
            const double q_start = two_way ? q_mean : q_min;
            const double ramp    = stress_cycles && q_start != 0 ? 0.25 * period : 0.0;
            auto         wave    = [&](const double phase) { // 0..1 -> 0..1..0
              return sine ? 0.5 * (1 - std::cos(2 * dem::pi * phase)) : 1 - std::abs(1 - 2 * phase);
            };
            auto strain_wave = [&](const double phase) { // 0..1 -> 0, 1, 0, -1, 0
              if (sine)
                return std::sin(2 * dem::pi * phase);
              return phase < 0.25 ? 4 * phase : phase < 0.75 ? 2 - 4 * phase : 4 * phase - 4;
            };
            auto cycle_at = [&](const double t) {
              const double s = t - t0 - ramp;
              return s < 0 ? 0 : std::min(n_cycles, static_cast<int>(std::floor(s / period)) + 1);
            };
            auto target_at = [&](const double t) { // deviator [Pa] or axial strain
              const double s = t - t0 - ramp;
              if (stress_cycles && s < 0)
                return q_start * (t - t0) / ramp;
              if (two_way)
                return q_mean + q_amplitude * strain_wave(std::fmod(s, period) / period);
              if (stress_cycles)
                return q_min + (q_max - q_min) * wave(std::fmod(s, period) / period);
              return amplitude * strain_wave(std::fmod(std::max(s, 0.0), period) / period);
            };
            const double                           cyclic_end = t0 + ramp + n_cycles * period;
            std::vector<dem::ServoController<dim>> platen_servos;
            std::array<double, 2>                  platen_face0{};
            for (int k = 2 * axial; k < 2 * dim; ++k)
              {
                platen_face0[k - 2 * axial] = resume ? resume->face0.at(k - 2 * axial) : box.face(sim, k);
                if (stress_cycles)
                  {
                    platen_servos.emplace_back(
                        std::vector<std::size_t>{box.walls[k]},
                        (k % 2 == 0 ? 1.0 : -1.0) * dem::Vector<dim>::Unit(axial),
                        [&box](const dem::Simulation<dim> &s) { return box.area(s, axial); }, sigma, v_max,
                        alpha);
                    platen_servos.back().set_integral_steps(integral);
                  }
              }
            const double h0 = resume ? resume->h0 : box.length(sim, axial);
            // The confining error: of the lateral servos, or of the membrane's
            // lateral stress (the specimen's load on it) against the pressure.
            auto confining_error = [&] {
              return sides ? std::abs(box.stress(sim, 0) - sigma) / sigma : worst_error(true);
            };
            // All servos (the 2 dim walls', then the platens' under cyclic stress).
            auto all_servos = [&] {
              std::vector<dem::ServoController<dim> *> all;
              for (auto &x : servos)
                all.push_back(&x);
              for (auto &x : platen_servos)
                all.push_back(&x);
              return all;
            };
            if (resume)
              {
                const auto all = all_servos();
                if (resume->servo_states.size() != 3 * all.size())
                  throw std::runtime_error(state_file + " holds other servos than the deck's");
                for (std::size_t k = 0; k < all.size(); ++k)
                  all[k]->restore({resume->servo_states[3 * k], resume->servo_states[3 * k + 1],
                                   resume->servo_states[3 * k + 2]});
              }
            auto drive_platens = [&](dem::Simulation<dim> &s) {
              if (!cyclic)
                {
                  for (auto &p : platens)
                    p.update(s);
                  return;
                }
              const double next = s.time() + s.time_step();
              if (stress_cycles)
                {
                  // Constant volume: the deviator over the lateral stress as it
                  // is (the servo cannot pull: at least a thousandth of sigma).
                  const double base = constant_volume ? box.lateral_stress(s) : sigma;
                  for (auto &servo : platen_servos)
                    {
                      servo.set_target(std::max(1e-3 * sigma, base + target_at(std::min(next, cyclic_end))));
                      servo.update(s);
                    }
                }
              else
                // Each platen moves half of the axial shortening eps h0.
                for (int k = 2 * axial; k < 2 * dim; ++k)
                  {
                    const double sign = k % 2 == 0 ? 1.0 : -1.0;
                    const double face = platen_face0[k - 2 * axial] +
                                        sign * 0.5 * target_at(std::min(next, cyclic_end)) * h0;
                    dem::set_wall_velocity_along<dim>(s, {box.walls[k]}, dem::Vector<dim>::Unit(axial),
                                                      (face - box.face(s, k)) / s.time_step());
                  }
            };
            // Rotation of each particle since the start of the compression, by id.
            std::uint64_t largest_id = 0;
            for (const auto pid : sim.particles.id)
              largest_id = std::max(largest_id, pid);
            const std::size_t n_ids = largest_id + 1; // with the membrane's discs
            // (fragments of crushed grains, with new ids, extend both tables)
            std::vector<dem::Rotation<dim>> rotation(n_ids, dem::Rotation<dim>::Zero());
            std::vector<dem::Vector<dim>>   start(n_ids, dem::Vector<dim>::Zero());
            for (std::size_t i = 0; i < sim.particles.size(); ++i)
              start[sim.particles.id[i]] = sim.particles.position[i];
            constexpr int rotation_size = dem::Rotation<dim>::RowsAtCompileTime;
            if (resume)
              {
                if (resume->rotation.size() != n_ids * rotation_size || resume->start.size() != n_ids * dim)
                  throw std::runtime_error(state_file + " holds another specimen than the deck's");
                for (std::size_t i = 0; i < n_ids; ++i)
                  {
                    for (int a = 0; a < rotation_size; ++a)
                      rotation[i][a] = resume->rotation[i * rotation_size + a];
                    for (int a = 0; a < dim; ++a)
                      start[i][a] = resume->start[i * dim + a];
                  }
              }
            // Crushable grains: each crushed grain adds n_fragments - 1 particles
            // to the specimen's n (no membrane with crushing), so the count
            // survives a restart; the fragments' new ids extend the tables
            // above, their displacement and rotation counted from their creation.
            // Agglomerates: those split into two fragments or more.
            auto crushed_so_far = [&] {
              if (crushing.agglomerates())
                return static_cast<double>(
                    dem::n_split_agglomerates(dem::agglomerate_fragments(sim, agglomerates)));
              return static_cast<double>((sim.particles.size() - n) / (crushing.n_fragments - 1));
            };
            auto crush = [&] {
              if (dem::crush_particles(sim, crushing.criterion, crushing.n_fragments) == 0)
                return;
              // The fragments' ids follow the largest in use: all above the tables.
              const std::size_t before = rotation.size();
              std::uint64_t     last   = 0;
              for (const auto pid : sim.particles.id)
                last = std::max(last, pid);
              rotation.resize(last + 1, dem::Rotation<dim>::Zero());
              start.resize(last + 1, dem::Vector<dim>::Zero());
              for (std::size_t i = 0; i < sim.particles.size(); ++i)
                if (sim.particles.id[i] >= before)
                  start[sim.particles.id[i]] = sim.particles.position[i];
            };
            // Constant volume: the volume held (that of the consolidated state),
            // and the largest relative change of it so far.
            const double cv_volume   = resume ? resume->v0 : box.volume(sim);
            auto         hold_volume = [&](dem::Simulation<dim> &s) {
              r.volume_error = std::max(r.volume_error, std::abs(box.volume(s) - cv_volume) / cv_volume);
              // The height at the next step from the platens' velocities; the
              // lateral lengths scaled alike so that their product makes the volume.
              const double dt     = s.time_step();
              const double h_next = box.length(s, axial) +
                                    dt * (s.walls[box.walls[2 * axial + 1]].velocity[axial] -
                                          s.walls[box.walls[2 * axial]].velocity[axial]);
              double lateral = 1;
              for (int a = 0; a < axial; ++a)
                lateral *= box.length(s, a);
              const double scale = std::pow(cv_volume / (h_next * lateral), 1.0 / axial);
              for (int a = 0; a < axial; ++a)
                {
                  const double centre = 0.5 * (box.face(s, 2 * a) + box.face(s, 2 * a + 1));
                  const double half   = 0.5 * scale * box.length(s, a);
                  for (const int k : {2 * a, 2 * a + 1})
                    dem::set_wall_velocity_along<dim>(
                        s, {box.walls[k]}, dem::Vector<dim>::Unit(a),
                        (centre + (k % 2 == 0 ? -half : half) - box.face(s, k)) / dt);
                }
            };
            sim.add_hook(dem::HookPoint::end_of_step, [&](dem::Simulation<dim> &s) {
              if (b_control)
                for (std::size_t k = 2; k < 4; ++k)
                  servos[k].set_target(box.stress(s, 0) +
                                       b_ratio * (box.stress(s, axial) - box.stress(s, 0)));
              if (!constant_volume)
                for (std::size_t k = 0; k < n_loading; ++k)
                  servos[k].update(s);
              drive_platens(s);
              if (constant_volume)
                hold_volume(s);
              if constexpr (dim == 2)
                if (sides)
                  sides->follow_platens(s);
              for (std::size_t i = 0; i < s.particles.size(); ++i)
                rotation[s.particles.id[i]] += s.particles.spin[i] * s.time_step();
            });
            dem::Vector<dim> l0;
            for (int a = 0; a < dim; ++a)
              l0[a] = resume ? resume->l0.at(a) : box.length(sim, a);
            const double        v0                 = resume ? resume->v0 : box.volume(sim);
            const std::uint64_t loading_start_step = resume ? resume->loading_start_step : sim.n_steps();
            std::vector<dem::MeasurementRegion<dim>> deck_regions;
            for (const auto &r0 : region_offsets)
              deck_regions.emplace_back(r0.name(), box.centre(sim) + r0.centre(), r0.radius());
            if (resume)
              {
                if (resume->region_centres.size() != dim * deck_regions.size())
                  throw std::runtime_error(state_file + " holds other measurement regions than the deck's");
                for (std::size_t k = 0; k < deck_regions.size(); ++k)
                  {
                    dem::Vector<dim> c;
                    for (int a = 0; a < dim; ++a)
                      c[a] = resume->region_centres[dim * k + a];
                    deck_regions[k] = dem::MeasurementRegion<dim>(deck_regions[k].name(), c,
                                                                  deck_regions[k].radius());
                  }
              }

            std::vector<std::pair<std::string, std::string>> columns = {{"time", "s"}, {"axial strain", "-"}};
            const int                                        lateral_axes = box.lateral_axes();
            if (lateral_axes == 1)
              columns.push_back({"lateral strain", "-"});
            else
              columns.insert(columns.end(), {{"lateral strain x", "-"}, {"lateral strain y", "-"}});
            columns.push_back({"volumetric strain", "-"});
            columns.push_back({"axial stress", "Pa"});
            if (lateral_axes == 1)
              columns.push_back({"lateral stress", "Pa"});
            else
              columns.insert(columns.end(), {{"lateral stress x", "Pa"}, {"lateral stress y", "Pa"}});
            columns.insert(columns.end(), {{"deviator stress", "Pa"},
                                           {"mean stress", "Pa"},
                                           {"porosity", "-"},
                                           {"coordination number", "-"},
                                           {"unbalanced ratio", "-"},
                                           {"confining servo error", "-"}});
            if (cyclic)
              columns.insert(columns.end(),
                             {{"cycle", "-"},
                              stress_cycles
                                  ? std::pair<std::string, std::string>{"target deviator stress", "Pa"}
                                  : std::pair<std::string, std::string>{"target axial strain", "-"}});
            if (membrane)
              columns.push_back({"membrane axial load share", "-"});
            if (crushing.enabled)
              columns.insert(columns.end(), {{"crushed grains", "-"},
                                             {"broken bond fraction", "-"},
                                             {"relative breakage Br", "-"},
                                             {"breakage index B", "-"}});
            for (const auto &region : deck_regions)
              for (const auto &[column, unit] :
                   std::vector<std::pair<std::string, std::string>>{{"axial stress", "Pa"},
                                                                    {"lateral stress", "Pa"},
                                                                    {"porosity", "-"},
                                                                    {"coordination number", "-"}})
                columns.push_back({region.name() + " " + column, unit});
            std::vector<std::string> comments = {
                "demfem " + section + " compression test, " + std::to_string(dim) + "D, confining pressure " +
                    json_number(sigma) + " Pa",
                std::string("strains from the start of the axial compression, compression positive (dilation "
                            "negative): axial (h0 - h) / h0, lateral (w0 - w) / w0") +
                    (cylinder ? " with w the diameter" : "") + ", volumetric (V0 - V) / V0",
                std::string("stresses compression positive: wall loads over the current face areas (2D: unit "
                            "thickness") +
                    (cylinder ? "; lateral: the cylinder's radial load over its area 2 pi R h" : "") +
                    (membrane
                         ? "; axial: the platens' load over the mean width (the membrane chains' own axial "
                           "load, their share in 'membrane axial load share', does not reach the platens); "
                           "lateral: the specimen's load on the chains over the height"
                         : "") +
                    "); deviator = axial - mean lateral",
                membrane
                    ? "confining servo error: the relative error of the lateral stress (the specimen's load "
                      "on the membrane chains over the height) against the confining pressure"
                    : "confining servo error: the largest relative error of the lateral walls' servos"};
            if (crushing.replacement())
              comments.push_back("crushable grains: crushed grains so far; broken bonds over all bonds; "
                                 "Hardin's relative breakage "
                                 "Br and Einav's breakage index B of the gradation by mass against the "
                                 "specimen's (docs/breakage.md); "
                                 "porosity from the particles' volume now (fragments keep their parent's "
                                 "mass, not its volume: "
                                 "docs/breakage.md)");
            if (crushing.agglomerates())
              comments.push_back("crushable grains (agglomerates): crushed grains = agglomerates split into "
                                 "two fragments or more "
                                 "(pebbles joined by intact bonds); broken bonds over all bonds; Hardin's "
                                 "relative breakage Br and "
                                 "Einav's breakage index B of the fragments' gradation by mass against the "
                                 "whole agglomerates' "
                                 "(docs/breakage.md); porosity from the pebbles' volume (the voids within "
                                 "agglomerates count)");
            dem::io::HistoryWriter history(dir + "/history.csv", columns, comments);

            std::vector<std::vector<double>> rows_so_far;
            if (resume)
              {
                for (const auto &row : resume->rows)
                  history.add_row(row);
                rows_so_far = resume->rows;
              }
            // The curves the results are read off, from the history rows: the
            // lateral strain and stress are the means over the lateral axes (x
            // alone when the y walls follow a b value or stand still).
            const int curve_axes = intermediate == "confining" ? lateral_axes : 1;
            auto      column     = [&](const std::string &name) {
              return static_cast<std::size_t>(std::find_if(columns.begin(), columns.end(),
                                                                    [&](const auto &c) { return c.first == name; }) -
                                              columns.begin());
            };
            const std::size_t i_strain = column("axial strain"), i_volumetric = column("volumetric strain");
            const std::size_t i_stress = column("axial stress"), i_cycle = column("cycle");
            const std::size_t i_mean    = column("mean stress");
            auto              curves_of = [&](const std::vector<std::vector<double>> &rows) {
              compression::Curves c;
              for (const auto &row : rows)
                {
                  double lateral_strain = 0, lateral_stress = 0;
                  for (int a = 0; a < curve_axes; ++a)
                    {
                      lateral_strain += row[i_strain + 1 + a] / curve_axes;
                      lateral_stress += row[i_stress + 1 + a] / curve_axes;
                    }
                  c.axial_strain.push_back(row[i_strain]);
                  c.lateral_strain.push_back(lateral_strain);
                  c.volumetric_strain.push_back(row[i_volumetric]);
                  c.axial_stress.push_back(row[i_stress]);
                  c.lateral_stress.push_back(lateral_stress);
                }
              return c;
            };
            // A row; `cycle` labels it (cyclic loading; -1: the cycle of now).
            auto record = [&](int cycle = -1) {
              dem::Vector<dim> strain, stress;
              for (int a = 0; a < dim; ++a)
                {
                  strain[a] = (l0[a] - box.length(sim, a)) / l0[a];
                  stress[a] = box.stress(sim, a);
                }
              double lateral_stress = 0;
              for (int a = 0; a < axial; ++a)
                lateral_stress += stress[a] / axial;
              const double        volumetric = (v0 - box.volume(sim)) / v0;
              const double        mean       = stress.sum() / dim;
              std::vector<double> row        = {sim.time(), strain[axial]};
              for (int a = 0; a < lateral_axes; ++a)
                row.push_back(strain[a]);
              row.push_back(volumetric);
              row.push_back(stress[axial]);
              for (int a = 0; a < lateral_axes; ++a)
                row.push_back(stress[a]);
              // Crushable grains: the solid volume of the particles now (fragments
              // fill less than their parent did); agglomerates: the pebbles'.
              double solid_now = solid;
              if (crushing.replacement())
                {
                  solid_now = 0;
                  for (const double radius : sim.particles.radius)
                    solid_now += dem::Dimension<dim>::volume(radius);
                }
              row.insert(row.end(), {stress[axial] - lateral_stress, mean, 1 - solid_now / box.volume(sim),
                                     sim.coordination_number(), sim.unbalanced_ratio(), confining_error()});
              if (cycle < 0)
                cycle = cycle_at(sim.time());
              if (cyclic)
                row.insert(row.end(),
                           {static_cast<double>(cycle), target_at(std::min(sim.time(), cyclic_end))});
              if constexpr (dim == 2)
                if (sides)
                  {
                    const double chains = sides->axial_load(sim);
                    const double total  = chains + stress[axial] * box.area(sim, axial);
                    row.push_back(total != 0 ? chains / total : 0.0);
                  }
              if (breakage)
                {
                  const auto b = breakage->measure(sim);
                  row.insert(row.end(), {crushed_so_far(), b.broken_bond_fraction, b.relative_breakage,
                                         b.breakage_index});
                }
              for (const auto &region : deck_regions)
                {
                  const auto q       = region.measure(sim);
                  double     lateral = 0;
                  for (int a = 0; a < axial; ++a)
                    lateral += q.stress(a, a) / axial;
                  row.insert(row.end(), {q.stress(axial, axial), lateral, q.porosity, q.coordination_number});
                }
              history.add_row(row);
              rows_so_far.push_back(row);
              if (cyclic || strain[axial] > 0.05 * final_strain)
                r.max_servo_error = std::max(r.max_servo_error, confining_error());
            };
            dem::io::SnapshotWriter<dim>        snapshots(dir);
            dem::io::ContactSnapshotWriter<dim> chains(dir);
            if (resume)
              {
                std::vector<typename dem::io::SnapshotWriter<dim>::Entry>        particle_index;
                std::vector<typename dem::io::ContactSnapshotWriter<dim>::Entry> chain_index;
                for (std::size_t k = 0; k < resume->snapshot_files.size(); ++k)
                  particle_index.push_back({resume->snapshot_files[k], resume->snapshot_times.at(k),
                                            resume->snapshot_steps.at(k), resume->snapshot_sizes.at(k)});
                for (std::size_t k = 0; k < resume->chain_files.size(); ++k)
                  chain_index.push_back(
                      {resume->chain_files[k], resume->chain_times.at(k), resume->chain_sizes.at(k)});
                snapshots.resume(particle_index);
                chains.resume(chain_index);
              }
            auto snapshot = [&] {
              snapshots.write(sim.particles, sim.time(), sim.n_steps());
              chains.write(dem::force_chains(sim), sim.time(), sim.n_steps());
            };
            // Snapshots: every final strain / n (monotonic), or every n-th of the
            // cycles' time (cyclic).
            auto progress = [&] {
              return cyclic ? (sim.time() - t0) / (cyclic_end - t0)
                            : (l0[axial] - box.length(sim, axial)) / l0[axial] / final_strain;
            };
            const double snapshot_step = n_snapshots > 0 ? 1.0 / static_cast<double>(n_snapshots)
                                                         : max_double;
            double       next_snapshot = resume ? resume->next_snapshot : snapshot_step;

            // Crushable grains: the gradation by mass at the start and after every
            // 1/n of the loading, all curves in gradation.csv (rewritten whole).
            std::string  gradation_rows = resume ? resume->gradation_rows : std::string();
            const double gradation_step = crushing.enabled ? 1.0 / crushing.gradations_per_test : max_double;
            double       next_gradation = resume ? resume->next_gradation : 0.0;
            auto         gradation      = [&] {
              const auto         g      = breakage->gradation(sim);
              const double       strain = (l0[axial] - box.length(sim, axial)) / l0[axial];
              const auto         curve  = std::lround(next_gradation / gradation_step);
              std::ostringstream rows;
              rows << std::setprecision(10);
              for (std::size_t k = 0; k < g.sizes().size(); ++k)
                rows << curve << "," << strain << "," << g.sizes()[k] << "," << 100 * g.cumulative()[k]
                     << "\n";
              gradation_rows += rows.str();
              std::ostringstream head;
              head << "# demfem " << section << " test, confining pressure " << json_number(sigma)
                   << (crushing.agglomerates() ? " Pa: gradation by mass of the agglomerates' fragments "
                                                              "(pebbles joined by intact bonds; "
                                                              "sizes the diameters of the discs or spheres of their "
                                                              "pebbles' volume) at the start of the "
                                                            : " Pa: gradation by mass of the particles (fragments with "
                                                              "their mass) at the start of the ")
                   << "loading and after every 1/" << crushing.gradations_per_test << " of it\n"
                   << "# per curve: the axial strain (compression positive), the distinct diameters "
                                   "ascending and "
                                   "the mass percentage of the particles of that diameter or less\n"
                   << "curve,axial strain [-],diameter [m],passing [%]\n";
              dem::io::write_file_atomically(dir + "/gradation.csv", head.str() + gradation_rows);
              next_gradation += gradation_step;
            };

            std::cout << name << ": " << (cyclic ? loading + " loading" : std::string("axial compression"))
                      << "\n";
            if (!resume)
              {
                record(0);
                snapshot();
                if (crushing.enabled)
                  gradation();
              }
            // Constant-volume cycles end at liquefaction: the mean effective
            // stress down to its share of the confining pressure, or the axial
            // strain at its amplitude.
            auto liquefied = [&] {
              if (box.mean_stress(sim) <= liquefaction_ratio * sigma)
                r.liquefaction_criterion = "mean effective stress";
              else if (std::abs(box.length(sim, axial) - h0) >= liquefaction_strain * h0)
                r.liquefaction_criterion = "axial strain";
              return r.liquefaction_criterion != "none";
            };
            // Each cycle's last row is the first step at or past its end.
            int cycle_now = resume ? resume->cycle_now : 0;
            // A checkpoint: the model, then the state that names it.
            auto checkpoint = [&] {
              Running<dim> u;
              u.test               = test;
              u.model              = out + "/restart_" + std::to_string(sim.n_steps()) + ".model";
              u.loading_start_step = loading_start_step;
              u.t0                 = t0;
              u.h0                 = h0;
              u.v0                 = v0;
              u.next_snapshot      = next_snapshot;
              u.l0.assign(l0.data(), l0.data() + dim);
              u.face0.assign(platen_face0.begin(), platen_face0.end());
              u.cycle_now = cycle_now;
              u.r         = r;
              for (const auto *servo : all_servos())
                {
                  const auto x = servo->state();
                  u.servo_states.insert(u.servo_states.end(), {x.measured, x.velocity, x.drift});
                }
              for (std::size_t i = 0; i < rotation.size(); ++i)
                {
                  for (int a = 0; a < rotation_size; ++a)
                    u.rotation.push_back(rotation[i][a]);
                  for (int a = 0; a < dim; ++a)
                    u.start.push_back(start[i][a]);
                }
              for (const auto &region : deck_regions)
                for (int a = 0; a < dim; ++a)
                  u.region_centres.push_back(region.centre()[a]);
              u.rows           = rows_so_far;
              u.gradation_rows = gradation_rows;
              u.next_gradation = next_gradation;
              for (const auto &e : snapshots.index())
                {
                  u.snapshot_files.push_back(e.file_name);
                  u.snapshot_times.push_back(e.time);
                  u.snapshot_steps.push_back(e.step);
                  u.snapshot_sizes.push_back(e.n_particles);
                }
              for (const auto &e : chains.index())
                {
                  u.chain_files.push_back(e.file_name);
                  u.chain_times.push_back(e.time);
                  u.chain_sizes.push_back(e.n_contacts);
                }
              sim.save_checkpoint(u.model);
              RunState<dim> st;
              st.relaxation = relaxation;
              st.done       = results;
              st.running    = std::move(u);
              dem::io::write_file_atomically(state_file, state_text(st));
              if (!last_model.empty() && last_model != st.running->model)
                std::filesystem::remove(last_model);
              last_model = st.running->model;
            };
            run_until(
                sim, std::numeric_limits<std::size_t>::max(),
                [&] {
                  if (constant_volume && liquefied())
                    {
                      r.liquefaction_cycles = std::max(0.0, (sim.time() - t0 - ramp) / period);
                      return true;
                    }
                  return cyclic ? sim.time() >= cyclic_end - 1e-3 * sim.time_step() : progress() >= 1;
                },
                [&] {
                  if (crushing.replacement() &&
                      (sim.n_steps() - loading_start_step) % crushing.check_interval == 0)
                    crush();
                  if (cyclic && cycle_at(sim.time()) != cycle_now)
                    {
                      record(cycle_now);
                      cycle_now = cycle_at(sim.time());
                    }
                  else if (sim.n_steps() % every == 0)
                    record();
                  if (progress() >= next_snapshot * (1 - 1e-12))
                    {
                      snapshot();
                      next_snapshot += snapshot_step;
                    }
                  if (crushing.enabled && progress() >= next_gradation * (1 - 1e-12))
                    gradation();
                  if (checkpoint_every > 0 && (sim.n_steps() - loading_start_step) % checkpoint_every == 0)
                    checkpoint();
                },
                monitor,
                [&] {
                  std::ostringstream s;
                  s << label("compression")();
                  if (cyclic)
                    s << " | cycle " << cycle_at(sim.time()) << "/" << n_cycles;
                  return s.str();
                },
                progress, resume ? progress() : 0);
            record();
            if (next_snapshot <= 1 + 1e-9)
              snapshot();
            if (crushing.enabled && next_gradation <= 1 + 1e-9)
              gradation();
            if (breakage)
              {
                const auto b        = breakage->measure(sim);
                r.crushed           = crushed_so_far();
                r.relative_breakage = b.relative_breakage;
                r.breakage_index    = b.breakage_index;
                r.broken_bonds      = b.broken_bond_fraction;
                r.mass_start        = initial_mass;
                r.mass_end          = particle_mass(sim);
                r.particles_end     = static_cast<double>(sim.particles.size());
              }
            if (!sim.bonds().empty())
              {
                // Agglomerates: every broken bond, as a file and as crack glyphs.
                dem::io::write_crack_files(dir, sim.breakage_events());
              }
            if constexpr (dim == 2)
              if (sides)
                r.escaped = static_cast<double>(sides->escaped(sim));
            history.flush();

            // Displacement and rotation of every particle, for the field pictures.
            std::ostringstream fields;
            fields << "# demfem " << section << " test, confining pressure " << json_number(sigma)
                   << " Pa: displacement [m] and rotation [rad] of each particle during the axial "
                      "compression"
                   << (dim == 2 ? " (counter-clockwise positive)" : " (rotation vector)") << "\n"
                   << (dim == 2 ? "id,x,y,radius,ux,uy,rotation\n" : "id,x,y,z,radius,ux,uy,uz,rx,ry,rz\n");
            fields << std::setprecision(9);
            for (std::size_t i = 0; i < sim.particles.size(); ++i)
              {
                if (membrane && sim.particles.material[i] == membrane_material)
                  continue;
                const auto             pid = sim.particles.id[i];
                const auto            &x   = sim.particles.position[i];
                const dem::Vector<dim> u   = x - start[pid];
                fields << pid;
                for (int a = 0; a < dim; ++a)
                  fields << "," << x[a];
                fields << "," << sim.particles.radius[i];
                for (int a = 0; a < dim; ++a)
                  fields << "," << u[a];
                for (int a = 0; a < rotation[pid].size(); ++a)
                  fields << "," << rotation[pid][a];
                fields << "\n";
              }
            dem::io::write_file_atomically(dir + "/fields.csv", fields.str());

            // Inertial number I = strain rate x mean diameter x sqrt(rho / p),
            // with the largest strain rate of strain-controlled cycles.
            double     strain_rate = rate;
            const auto curves      = curves_of(rows_so_far);
            if (cyclic)
              {
                std::vector<double> q(curves.axial_stress.size()), mean(q.size());
                std::vector<int>    cycle_of_row;
                for (std::size_t k = 0; k < q.size(); ++k)
                  {
                    q[k] = curves.axial_stress[k] - curves.lateral_stress[k];
                    cycle_of_row.push_back(static_cast<int>(rows_so_far[k][i_cycle]));
                    mean[k] = rows_so_far[k][i_mean];
                  }
                r.cycles = compression::analyse_cycles(cycle_of_row, q, curves.axial_strain,
                                                       curves.volumetric_strain, stress_cycles, mean);
                write_cycles(dir + "/cycles.csv", r.cycles, section, sigma, loading);
                strain_rate = stress_cycles ? std::numeric_limits<double>::quiet_NaN()
                                            : amplitude / period * (sine ? 2 * dem::pi : 4.0);
              }
            else
              r.macro = compression::analyse(curves, critical_share, 0.1 * final_strain, modulus_strain);
            if (dim == 3 && !cylinder && !cyclic)
              {
                // b = (sigma_y - sigma_x) / (sigma_z - sigma_x) over the critical state.
                double sum = 0, count = 0;
                for (const auto &row : rows_so_far)
                  if (row[i_strain] >= (1 - critical_share) * final_strain &&
                      row[i_stress] > row[i_stress + 1])
                    {
                      sum += (row[i_stress + 2] - row[i_stress + 1]) / (row[i_stress] - row[i_stress + 1]);
                      count += 1;
                    }
                if (count > 0)
                  r.intermediate_ratio = sum / count;
              }
            {
              const auto overlaps   = dem::particle_overlap_ratios(sim);
              r.overlap_mean_end    = overlaps.mean;
              r.overlap_largest_end = overlaps.largest;
            }
            r.inertial_number = strain_rate * (radii.minimum + radii.maximum) *
                                std::sqrt(materials[particle_material].density / sigma);
          }
        catch (const dem::DivergenceError &e)
          {
            r.status  = std::string("diverged: ") + e.what();
            exit_code = 2;
            std::cerr << "demfem: " << e.what() << "\n";
          }
        box.membrane = nullptr; // the test's chains are gone
        r.wall_clock = monitor.elapsed() - started;
        if (cyclic)
          std::cout << name << ": " << r.cycles.size() << " cycles, accumulated axial strain "
                    << (r.cycles.empty() ? 0.0 : r.cycles.back().accumulated_axial_strain)
                    << ", secant modulus " << (r.cycles.empty() ? 0.0 : r.cycles.back().secant_modulus / 1e6)
                    << " MPa, damping ratio " << (r.cycles.empty() ? 0.0 : r.cycles.back().damping_ratio)
                    << " (last cycle); " << r.wall_clock << " s\n";
        else
          std::cout << name << ": peak deviator " << r.macro.peak_deviator / 1e3 << " kPa at axial strain "
                    << r.macro.axial_strain_at_peak << ", friction angle " << r.macro.peak_friction_angle
                    << " deg (critical state " << r.macro.critical_friction_angle << " deg), E50 "
                    << r.macro.secant_modulus_50 / 1e6 << " MPa, dilatancy angle " << r.macro.dilatancy_angle
                    << " deg; " << r.wall_clock << " s\n";
        if (crushing.enabled)
          std::cout << name << ": " << r.crushed << " grains crushed, Br " << r.relative_breakage << ", B "
                    << r.breakage_index << "\n";
        results.push_back(r);
        if (checkpoint_every > 0)
          {
            // The test is done: the state records it; its model is no longer needed.
            RunState<dim> st;
            st.relaxation = relaxation;
            st.done       = results;
            dem::io::write_file_atomically(state_file, state_text(st));
            if (!last_model.empty())
              std::filesystem::remove(last_model);
            last_model.clear();
          }
      }

    // ---- summary: per test, and the Mohr-Coulomb envelopes over the tests.
    auto stiffness_number = [&](const double stress) {
      return studies::stiffness_number(materials[particle_material], stress, radii.minimum + radii.maximum);
    };
    std::vector<double> p1, p3, c1, c3;
    for (const auto &r : results)
      if (!cyclic && (r.status == "completed" || r.status.rfind("consolidation", 0) == 0))
        {
          p1.push_back(r.macro.peak_axial_stress);
          p3.push_back(r.macro.peak_lateral_stress);
          c1.push_back(r.macro.critical_axial_stress);
          c3.push_back(r.macro.critical_lateral_stress);
        }
    // Means over the tests, for calibration sweeps (sweep.csv tabulates them).
    std::vector<std::pair<std::string, double>> means     = {{"secant modulus E50 [Pa]", 0},
                                                             {"secant modulus at the modulus strain [Pa]", 0},
                                                             {"poisson ratio", 0},
                                                             {"dilatancy angle [deg]", 0},
                                                             {"peak friction angle [deg]", 0},
                                                             {"critical state friction angle [deg]", 0}};
    std::size_t                                 completed = 0;
    for (const auto &r : results)
      if (!cyclic && r.status.rfind("diverged", 0) != 0)
        {
          const double v[] = {r.macro.secant_modulus_50,   r.macro.secant_modulus_at_strain,
                              r.macro.poisson_ratio_50,    r.macro.dilatancy_angle,
                              r.macro.peak_friction_angle, r.macro.critical_friction_angle};
          for (std::size_t k = 0; k < means.size(); ++k)
            means[k].second += v[k];
          ++completed;
        }
    const auto         peak_fit     = compression::fit_mohr_coulomb(p1, p3);
    const auto         critical_fit = compression::fit_mohr_coulomb(c1, c3);
    std::ostringstream json;
    json << "{\n  \"study\": \"" << section << "\",\n  \"dimension\": " << dim << ",\n"
         << "  \"particles\": " << n << ",\n"
         << "  \"specimen shape\": \""
         << (dim == 2   ? "rectangle"
             : cylinder ? "cylinder"
                        : "cube")
         << "\",\n"
         << (dim == 3 ? "  \"intermediate stress\": \"" + intermediate + "\",\n" : std::string())
         << (dim == 2 ? std::string("  \"confinement\": \"") + (membrane ? "membrane" : "walls") + "\",\n"
                      : std::string())
         << (crushing.replacement() ? "  \"crushable grains\": \"fragment replacement, " +
                                          std::to_string(crushing.n_fragments) + " fragments per grain\",\n"
             : crushing.agglomerates() ? "  \"crushable grains\": \"agglomerates, " +
                                             std::to_string(pebbles.size()) + " pebbles\",\n"
                                       : std::string())
         << "  \"specimen porosity after relaxation\": " << json_number(1 - solid / box.volume(prep)) << ",\n"
         << "  \"relaxation\": " << json_string(relaxation) << ",\n"
         << "  \"restarted from a checkpoint\": " << (resumed ? "true" : "false") << ",\n"
         << "  \"time step [s]\": " << json_number(test_time_step > 0 ? test_time_step : prep.time_step())
         << ",\n"
         << "  \"modulus strain\": " << json_number(modulus_strain) << ",\n"
         << "  \"peak friction angle [deg]\": " << json_number(peak_fit.friction_angle) << ",\n"
         << "  \"peak cohesion [Pa]\": " << json_number(peak_fit.cohesion) << ",\n"
         << "  \"critical state friction angle [deg]\": " << json_number(critical_fit.friction_angle) << ",\n"
         << "  \"critical state cohesion [Pa]\": " << json_number(critical_fit.cohesion) << ",\n"
         << "  \"wall clock [s]\": " << json_number(monitor.elapsed()) << ",\n";
    for (const auto &[key, sum] : means)
      json << "  \"mean of the tests: " << key << "\": "
           << json_number(completed > 0 ? sum / completed : std::numeric_limits<double>::quiet_NaN())
           << ",\n";
    json << "  \"tests\": [\n";
    for (std::size_t k = 0; k < results.size(); ++k)
      {
        const auto &r = results[k];
        const auto &m = r.macro;
        json << "    {\"confining pressure [Pa]\": " << json_number(r.confining)
             << ", \"loading\": " << json_string(loading)
             << ", \"porosity after consolidation\": " << json_number(r.consolidated_porosity)
             << ", \"coordination number after consolidation\": " << json_number(r.consolidated_coordination);
        if (cyclic)
          {
            const auto  nan   = std::numeric_limits<double>::quiet_NaN();
            const auto *first = r.cycles.empty() ? nullptr : &r.cycles.front();
            const auto *last  = r.cycles.empty() ? nullptr : &r.cycles.back();
            json << ", \"cycles\": " << r.cycles.size() << ", \"accumulated axial strain\": "
                 << json_number(last ? last->accumulated_axial_strain : nan)
                 << ", \"accumulated volumetric strain\": "
                 << json_number(last ? last->accumulated_volumetric_strain : nan)
                 << ", \"secant modulus of the first cycle [Pa]\": "
                 << json_number(first ? first->secant_modulus : nan)
                 << ", \"secant modulus of the last cycle [Pa]\": "
                 << json_number(last ? last->secant_modulus : nan)
                 << ", \"damping ratio of the first cycle\": "
                 << json_number(first ? first->damping_ratio : nan)
                 << ", \"damping ratio of the last cycle\": " << json_number(last ? last->damping_ratio : nan)
                 << ", \"cycles file\": " << json_string(case_name(r.confining) + "/cycles.csv");
            if (constant_volume)
              json << ", \"cyclic confinement\": \"constant volume\", \"largest relative volume change\": "
                   << json_number(r.volume_error)
                   << ", \"liquefied\": " << (std::isfinite(r.liquefaction_cycles) ? "true" : "false")
                   << ", \"cycles to liquefaction\": " << json_number(r.liquefaction_cycles)
                   << ", \"liquefaction criterion\": " << json_string(r.liquefaction_criterion)
                   << ", \"mean stress at the end [Pa]\": "
                   << json_number(last ? last->mean_stress_end : nan);
          }
        else
          json << ", \"peak deviator stress [Pa]\": " << json_number(m.peak_deviator)
               << ", \"axial strain at peak\": " << json_number(m.axial_strain_at_peak)
               << ", \"peak friction angle [deg]\": " << json_number(m.peak_friction_angle)
               << ", \"axial stress at peak [Pa]\": " << json_number(m.peak_axial_stress)
               << ", \"lateral stress at peak [Pa]\": " << json_number(m.peak_lateral_stress)
               << ", \"critical state deviator stress [Pa]\": " << json_number(m.critical_deviator)
               << ", \"critical state friction angle [deg]\": " << json_number(m.critical_friction_angle)
               << ", \"critical state axial stress [Pa]\": " << json_number(m.critical_axial_stress)
               << ", \"critical state lateral stress [Pa]\": " << json_number(m.critical_lateral_stress)
               << ", \"secant modulus E50 [Pa]\": " << json_number(m.secant_modulus_50)
               << ", \"secant modulus at the modulus strain [Pa]\": "
               << json_number(m.secant_modulus_at_strain)
               << ", \"poisson ratio\": " << json_number(m.poisson_ratio_50)
               << ", \"dilatancy angle [deg]\": " << json_number(m.dilatancy_angle)
               << ", \"final volumetric strain\": " << json_number(m.final_volumetric_strain)
               << ", \"largest volumetric strain\": " << json_number(m.largest_volumetric_strain);
        if (dim == 3 && !cylinder && !cyclic)
          json << ", \"intermediate stress ratio b at the critical state\": "
               << json_number(r.intermediate_ratio);
        if (membrane)
          json << ", \"particles outside the membrane at the end\": " << json_number(r.escaped);
        if (crushing.enabled)
          json << ", \"crushed grains\": " << json_number(r.crushed)
               << ", \"relative breakage Br\": " << json_number(r.relative_breakage)
               << ", \"breakage index B\": " << json_number(r.breakage_index)
               << ", \"broken bond fraction\": " << json_number(r.broken_bonds)
               << ", \"particles at the end\": " << json_number(r.particles_end)
               << ", \"particle mass at the start [kg]\": " << all_digits(r.mass_start)
               << ", \"particle mass at the end [kg]\": " << all_digits(r.mass_end)
               << ", \"gradation\": " << json_string(case_name(r.confining) + "/gradation.csv");
        if (crushing.agglomerates())
          json << ", \"cracks\": " << json_string(case_name(r.confining) + "/cracks.csv")
               << ", \"crack glyphs\": " << json_string(case_name(r.confining) + "/cracks.vtp");
        json << ", \"stiffness number k_n / (sigma d)\": " << json_number(stiffness_number(r.confining))
             << ", \"mean overlap ratio after consolidation\": " << json_number(r.overlap_mean_consolidated)
             << ", \"largest overlap ratio after consolidation\": "
             << json_number(r.overlap_largest_consolidated)
             << ", \"mean overlap ratio at the end\": " << json_number(r.overlap_mean_end)
             << ", \"largest overlap ratio at the end\": " << json_number(r.overlap_largest_end)
             << ", \"largest confining servo error\": " << json_number(r.max_servo_error)
             << ", \"inertial number\": " << json_number(r.inertial_number)
             << ", \"wall clock [s]\": " << json_number(r.wall_clock)
             << ", \"history\": " << json_string(case_name(r.confining) + "/history.csv")
             << ", \"fields\": " << json_string(case_name(r.confining) + "/fields.csv")
             << ", \"status\": " << json_string(r.status) << "}" << (k + 1 < results.size() ? "," : "")
             << "\n";
      }
    json << "  ]\n}\n";
    dem::io::write_file_atomically(out + "/summary.json", json.str());
    if (!cyclic)
      std::cout << "Mohr-Coulomb: peak friction angle " << peak_fit.friction_angle << " deg, cohesion "
                << peak_fit.cohesion / 1e3 << " kPa; critical state " << critical_fit.friction_angle
                << " deg, " << critical_fit.cohesion / 1e3 << " kPa; ";
    std::cout << monitor.elapsed() << " s wall clock\nresults in " << out << "/\n";
    if (plots)
      run_plot_script("plot_compression.py", {out});
    return exit_code;
  }

  template int run_compression_study<2>(Deck &, const StudySetup &);
  template int run_compression_study<3>(Deck &, const StudySetup &);
} // namespace studies
