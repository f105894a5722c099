#include <dem/contact/contact_laws.h>
#include <dem/core/thread_choice.h>
#include <dem/io/atomic_file.h>
#include <studies/common/model_sections.h>

#include <omp.h>

#include <algorithm>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

namespace studies
{

  dealii::Patterns::List vector_pattern(const int n) { return dealii::Patterns::List(Double(), n, n, ","); }

  dealii::Patterns::List points_pattern(const int dim, const unsigned int min, const unsigned int max)
  {
    return dealii::Patterns::List(vector_pattern(dim), min, max, ";");
  }

  void declare_model_sections(Deck &deck, const int dim, const std::vector<std::string> &materials)
  {
    deck.enter("simulation");
    deck.declare("contact law", "linear", Selection(dem::contact_law_names()), "",
                 "Contact law of every contact (PFC names).");
    deck.declare("gravity", dim == 2 ? "0, -9.81" : "0, 0, -9.81", vector_pattern(dim), "m/s^2",
                 "Gravitational acceleration, one component per axis.");
    deck.declare("local damping", "0", Double(0, 1), "-",
                 "PFC local damping coefficient alpha (0.7 in the textbook-era scripts, 0 in "
                 "PFC 5+).");
    deck.declare("viscous damping", "0", Double(0, max_double), "1/s",
                 "Mass-proportional viscous damping coefficient c: F = -c m v.");
    deck.declare("time step", "0", Double(0, max_double), "s",
                 "Fixed time step; 0 chooses the critical estimate times the safety factor.");
    deck.declare("time step safety factor", "0.8", Double(1e-6, 1), "-",
                 "Fraction of the critical time step used when the step is automatic.");
    deck.declare("verlet skin", "0", Double(0, max_double), "m",
                 "Neighbour-list skin; 0 uses a quarter of the mean radius.");
    deck.declare("reorder interval", "10", Integer(0), "-",
                 "Reorder particles into cell order every this many neighbour rebuilds (0: "
                 "never).");
    deck.declare("threads", "0", Integer(0), "-",
                 "Number of threads; 0: OMP_NUM_THREADS where it is set, else up to all "
                 "cores, one thread unless more are faster (timed while the model runs, "
                 "every 30 s). Results do not depend on it.");
    deck.declare("domain", "", points_pattern(dim, 0, 2), "m",
                 "'lower; upper' corners of the domain; a particle leaving it stops the run "
                 "with a diagnostic. Empty: the box around the walls and the particles, "
                 "enlarged by its own size on every side.");
    deck.declare("maximum overlap ratio", "0.5", Double(0, 1), "-",
                 "Stop with a diagnostic when an overlap exceeds this fraction of the smaller "
                 "radius.");
    deck.leave();

    // Each material takes the entries of every contact law; the chosen law reads its own.
    for (const auto &material : materials)
      {
        deck.enter("material " + material);
        deck.declare("density", "2630", Double(1e-12, max_double), "kg/m^3",
                     "Density of the particles (discs are of unit thickness).");
        deck.declare("friction", "0.5", Double(0, max_double), "-",
                     "Friction coefficient; a contact takes the smaller of its two bodies'.");
        std::set<std::string> done;
        dem::for_each_contact_law([&](auto law) {
          for (const auto &e : decltype(law)::entries())
            if (done.insert(e.name).second)
              deck.declare(e);
        });
        deck.leave();
      }
  }

  template <int dim>
  void read_simulation_section(Deck &deck, dem::SimulationSettings<dim> &settings,
                               std::vector<dem::Vector<dim>> &domain, const Energies energies)
  {
    settings.track_energies = energies == Energies::reported;
    deck.enter("simulation");
    settings.contact_law       = deck.get("contact law");
    settings.gravity           = deck.get_vector<dim>("gravity");
    settings.local_damping     = deck.get_double("local damping");
    settings.viscous_damping   = deck.get_double("viscous damping");
    settings.time_step         = deck.get_double("time step");
    settings.time_step_safety  = deck.get_double("time step safety factor");
    settings.skin              = deck.get_double("verlet skin");
    settings.reorder_interval  = static_cast<unsigned int>(deck.get_integer("reorder interval"));
    settings.max_overlap_ratio = deck.get_double("maximum overlap ratio");
    domain                     = deck.get_points<dim>("domain");
    if (domain.size() == 1 || (domain.size() == 2 && !(domain[1].array() > domain[0].array()).all()))
      deck.fail("domain", "'lower; upper' corners, upper > lower, or nothing");
    const long threads = deck.get_integer("threads");
    deck.leave();
    if (threads > 0)
      {
        dem::choose_threads_by_measuring(false); // the deck's count stands
        omp_set_num_threads(static_cast<int>(threads));
      }
  }

  std::uint16_t MaterialTable::index(const Deck &deck, const std::string &key) const
  {
    const auto name = deck.get(key);
    const auto it   = index_of.find(name);
    if (it == index_of.end())
      {
        std::string known;
        for (const auto &n : names)
          known += (known.empty() ? "" : ", ") + n;
        deck.fail(key, "the name of a material listed in 'materials' (" + known + ")");
      }
    return it->second;
  }

  MaterialTable read_material_sections(Deck &deck, const std::vector<std::string> &names,
                                       std::vector<dem::Material> &materials)
  {
    MaterialTable table;
    table.names = names;
    for (const auto &name : names)
      {
        deck.enter("material " + name);
        dem::Material m;
        m.name     = name;
        m.density  = deck.get_double("density");
        m.friction = deck.get_double("friction");
        dem::for_each_contact_law([&](auto law) {
          for (const auto &e : decltype(law)::entries())
            m.contact.set(e.name, deck.get_double(e.name));
        });
        deck.leave();
        table.index_of[name] = static_cast<std::uint16_t>(materials.size());
        materials.push_back(m);
      }
    return table;
  }

  template <int dim>
  void set_domain(dem::Simulation<dim> &sim, const std::vector<dem::Vector<dim>> &domain)
  {
    auto settings = sim.settings();
    if (domain.size() == 2)
      {
        settings.domain_lower = domain[0];
        settings.domain_upper = domain[1];
      }
    else if (sim.particles.size() + sim.walls.size() > 0)
      {
        dem::Vector<dim> lo = dem::Vector<dim>::Constant(max_double), hi = -lo;
        for (std::size_t i = 0; i < sim.particles.size(); ++i)
          {
            lo = lo.cwiseMin(sim.particles.position[i]);
            hi = hi.cwiseMax(sim.particles.position[i]);
          }
        for (const auto &w : sim.walls)
          {
            lo = lo.cwiseMin(w.centre - dem::Vector<dim>::Constant(w.extent()));
            hi = hi.cwiseMax(w.centre + dem::Vector<dim>::Constant(w.extent()));
          }
        const double size     = (hi - lo).maxCoeff() + 1e-3;
        settings.domain_lower = lo - dem::Vector<dim>::Constant(size);
        settings.domain_upper = hi + dem::Vector<dim>::Constant(size);
      }
    settings.check_domain = true;
    sim.set_settings(settings);
  }

  void declare_servo_entries(Deck &deck, const std::string &max_velocity, const std::string &integral_steps,
                             const std::string &gain)
  {
    deck.declare("servo gain factor", gain, Double(1e-6, 1), "-",
                 "alpha of the PFC servo gain G = alpha A / (k dt).");
    deck.declare("servo maximum velocity", max_velocity, Double(1e-12, max_double), "m/s",
                 "Cap on the velocity of a servo wall.");
    deck.declare("servo integral steps", integral_steps, Double(0, max_double), "steps",
                 "N > 0 adds an integral term to the servo (PI control), so that walls that "
                 "must keep moving (a dilating specimen) hold their stress without the "
                 "proportional servo's lag; each step adds 1/N of the proportional velocity to "
                 "a drift velocity. 0: PFC's proportional servo.");
  }

  void declare_lab_test_entries(Deck &deck, const std::string &output, const std::string &plot_script)
  {
    deck.declare("equilibrium ratio", "1e-4", Double(0, 1), "-",
                 "A preparation or consolidation stage ends when the unbalanced ratio is "
                 "below this and the servos hold their stress within 1 %.");
    deck.declare("maximum stage steps", "2000000", Integer(1), "-",
                 "Cap on the steps of a preparation or consolidation stage.");
    deck.declare("history interval", "200", Integer(1), "steps",
                 "Steps between history rows while a test loads the specimen.");
    deck.declare("snapshots per test", "5", Integer(0), "-",
                 "Particle and contact snapshots while each test loads the specimen.");
    deck.declare("output directory", output, Anything(), "", "Where results go.");
    deck.declare("progress interval", "5", Double(0, max_double), "s (wall clock)",
                 "Seconds between progress lines; 0: none.");
    deck.declare("plots", "true", dealii::Patterns::Bool(), "",
                 "Draw the figures with scripts/" + plot_script + " (python3-matplotlib).");
  }

  void declare_radius_entries(Deck &deck, const std::string &minimum_radius,
                              const std::string &maximum_radius)
  {
    deck.declare("minimum radius", minimum_radius, Double(1e-12, max_double), "m", "Smallest radius.");
    deck.declare("maximum radius", maximum_radius, Double(1e-12, max_double), "m",
                 "Largest radius (uniform distribution by number).");
  }

  dem::RadiusDistribution read_radius_entries(const Deck &deck)
  {
    dem::RadiusDistribution r;
    r.minimum = deck.get_double("minimum radius");
    r.maximum = deck.get_double("maximum radius");
    if (r.maximum < r.minimum)
      deck.fail("maximum radius", "a value not below 'minimum radius'");
    return r;
  }

  void declare_specimen_entries(Deck &deck, const std::string &minimum_radius,
                                const std::string &maximum_radius, const std::string &walls)
  {
    declare_radius_entries(deck, minimum_radius, maximum_radius);
    deck.declare("particle material", "", Anything(), "", "Material of the particles.");
    deck.declare("wall material", "", Anything(), "", "Material of the " + walls + ".");
    deck.declare("seed", "1", Integer(0), "-", "Random seed of the specimen.");
  }

  void declare_gradation_entries(Deck &deck)
  {
    deck.declare("gradation diameters", "", dealii::Patterns::List(Double(0, max_double)), "m",
                 "A gradation by mass instead of minimum and maximum radius: increasing sieve diameters...");
    deck.declare("gradation passing", "", dealii::Patterns::List(Double(0, 1)), "-",
                 "...and the mass fraction finer than each (from 0 to 1).");
  }

  std::pair<dem::RadiusDistribution, double>
  read_gradation_entries(const Deck &deck, dem::RadiusDistribution radii, const int dimension)
  {
    radii.dimension         = dimension;
    radii.sieve_diameters   = deck.get_numbers("gradation diameters");
    radii.passing_fractions = deck.get_numbers("gradation passing");
    const bool gradation    = !radii.sieve_diameters.empty() || !radii.passing_fractions.empty();
    if (gradation)
      {
        radii.kind = dem::RadiusDistribution::Kind::gradation;
        if (radii.sieve_diameters.size() < 2 ||
            radii.sieve_diameters.size() != radii.passing_fractions.size())
          deck.fail("gradation passing", "as many fractions as 'gradation diameters', at least two");
        radii.minimum = 0.5 * radii.sieve_diameters.front();
        radii.maximum = 0.5 * radii.sieve_diameters.back();
      }
    try
      {
        radii.check();
      }
    catch (const std::exception &e)
      {
        deck.fail(gradation ? "gradation passing" : "minimum radius",
                  std::string("a valid distribution (") + e.what() + ")");
      }
    // The mean diameter by mass for a gradation (d50), of the range by number otherwise.
    double diameter = radii.minimum + radii.maximum;
    if (gradation)
      {
        const auto &D = radii.sieve_diameters, &P = radii.passing_fractions;
        for (std::size_t k = 1; k < D.size(); ++k)
          if (P[k - 1] <= 0.5 && P[k] >= 0.5 && P[k] > P[k - 1])
            diameter = D[k - 1] + (D[k] - D[k - 1]) * (0.5 - P[k - 1]) / (P[k] - P[k - 1]);
      }
    return {radii, diameter};
  }

  void declare_distribution_entries(Deck &deck, const std::string &porosity, const std::string &what)
  {
    deck.declare("porosity", porosity, Double(0.01, 0.99), "-",
                 "Porosity " + what +
                     " is filled to by PFC's ball distribute (overlaps allowed, then "
                     "relaxed without friction).");
    deck.declare("overlap limit", "0.5", Double(0, 2), "-",
                 "Largest overlap of two distributed particles, over the smaller radius.");
    deck.declare("relaxation tolerance", "0.01", Double(0, 2), "-",
                 "The distribution is relaxed until no overlap exceeds this share of a radius.");
    deck.declare("relaxation steps", "200000", Integer(1), "-", "Cap on the relaxation steps.");
  }

  DistributionEntries read_distribution_entries(Deck &deck)
  {
    DistributionEntries d;
    d.porosity             = deck.get_double("porosity");
    d.overlap_limit        = deck.get_double("overlap limit");
    d.relaxation_tolerance = deck.get_double("relaxation tolerance");
    d.relaxation_steps     = static_cast<std::size_t>(deck.get_integer("relaxation steps"));
    return d;
  }

  double stiffness_number(const dem::Material &material, const double stress, const double diameter)
  {
    const auto &c = material.contact;
    if (!c.has("normal stiffness") || (c.has("effective modulus") && c.get("effective modulus") > 0))
      return std::numeric_limits<double>::quiet_NaN();
    return c.get("normal stiffness") / (stress * diameter);
  }

  SpecimenEntries read_specimen_entries(const Deck &deck, const MaterialTable &table)
  {
    SpecimenEntries e;
    e.radii             = read_radius_entries(deck);
    e.particle_material = table.index(deck, "particle material");
    e.wall_material     = table.index(deck, "wall material");
    e.seed              = static_cast<std::uint64_t>(deck.get_integer("seed"));
    return e;
  }

  LabTestControls read_lab_test_entries(Deck &deck, const bool servo)
  {
    LabTestControls c;
    if (servo)
      {
        c.servo_gain           = deck.get_double("servo gain factor");
        c.servo_integral_steps = deck.get_double("servo integral steps");
        c.servo_max_velocity   = deck.get_double("servo maximum velocity");
      }
    c.equilibrium_ratio  = deck.get_double("equilibrium ratio");
    c.max_stage_steps    = static_cast<std::size_t>(deck.get_integer("maximum stage steps"));
    c.history_interval   = static_cast<std::size_t>(deck.get_integer("history interval"));
    c.snapshots_per_test = deck.get_integer("snapshots per test");
    c.output             = deck.get("output directory");
    c.progress_interval  = deck.get_double("progress interval");
    c.plots              = deck.get_bool("plots");
    return c;
  }

  void declare_region_sections(Deck &deck, const int dim, const std::vector<std::string> &names,
                               const std::string &centre)
  {
    for (const auto &region : names)
      {
        deck.enter("region " + region);
        deck.declare("centre", dim == 2 ? "0, 0" : "0, 0, 0", vector_pattern(dim), "m",
                     "Centre of the measurement circle (2D) or sphere (3D)" +
                         (centre.empty() ? std::string(".") : ", " + centre + "."));
        deck.declare("radius", "1e-2", Double(1e-12, max_double), "m", "Its radius.");
        deck.leave();
      }
  }

  template <int dim>
  std::vector<dem::MeasurementRegion<dim>> read_region_sections(Deck                           &deck,
                                                                const std::vector<std::string> &names)
  {
    std::vector<dem::MeasurementRegion<dim>> regions;
    for (const auto &name : names)
      {
        deck.enter("region " + name);
        regions.emplace_back(name, deck.get_vector<dim>("centre"), deck.get_double("radius"));
        deck.leave();
      }
    return regions;
  }

  template <int dim>
  void write_gradation(const std::string &file, std::vector<double> radii)
  {
    std::sort(radii.begin(), radii.end());
    double solid = 0;
    for (const double r : radii)
      solid += dem::Dimension<dim>::volume(r);
    std::ostringstream g;
    g << "# gradation: mass fraction of particles with a smaller diameter\n"
      << "diameter [m],passing [-]\n";
    double cumulative = 0;
    for (const double r : radii)
      {
        cumulative += dem::Dimension<dim>::volume(r);
        g << std::setprecision(10) << 2 * r << "," << cumulative / solid << "\n";
      }
    dem::io::write_file_atomically(file, g.str());
  }

  template void write_gradation<2>(const std::string &, std::vector<double>);
  template void write_gradation<3>(const std::string &, std::vector<double>);
  template std::vector<dem::MeasurementRegion<2>> read_region_sections<2>(Deck &,
                                                                          const std::vector<std::string> &);
  template std::vector<dem::MeasurementRegion<3>> read_region_sections<3>(Deck &,
                                                                          const std::vector<std::string> &);
  double read_standing_simulation(Deck &deck, dem::SimulationSettings<2> &settings, const std::string &what)
  {
    std::vector<dem::Vector<2>> domain;
    read_simulation_section(deck, settings, domain, Energies::reported);
    deck.enter("simulation");
    if (settings.gravity[0] != 0 || !(settings.gravity[1] < 0))
      deck.fail("gravity", "'0, -g' with g > 0 (" + what + " stands on its base, y up)");
    deck.leave();
    return -settings.gravity[1];
  }

  template void read_simulation_section<2>(Deck &, dem::SimulationSettings<2> &,
                                           std::vector<dem::Vector<2>> &, Energies);
  template void read_simulation_section<3>(Deck &, dem::SimulationSettings<3> &,
                                           std::vector<dem::Vector<3>> &, Energies);
  template void set_domain<2>(dem::Simulation<2> &, const std::vector<dem::Vector<2>> &);
  template void set_domain<3>(dem::Simulation<3> &, const std::vector<dem::Vector<3>> &);
} // namespace studies
