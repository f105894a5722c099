// bench_settled_bed: the cost of DEM cycles in a dense bed at rest under gravity.
//
// The case (bench/README.md): N particles (spheres in 3D, discs of unit thickness in 2D),
// radii uniform in [r_min, r_max] with mean 1 mm and r_max/r_min = --radius-ratio (1.5 by
// default: 1 mm +/- 20 %), density 2630 kg/m^3, friction 0.5, gravity 9.81 m/s^2, in a
// closed box of walls (6 facets in 3D, 4 segments in 2D) whose base is sized so that the
// settled bed is about as deep as it is wide.
//
// Contact laws:
//  - linear: contact stiffness k_n = k_s = 1e5 N/m. The linear law of dem/ puts the two
//    bodies' springs in series (PFC 3/4 stiffness method), so each body (particles and
//    walls alike) is given 2e5 N/m and every contact, particle-particle or
//    particle-wall, gets 1e5 N/m.
//  - hertz: E = 70 MPa, nu = 0.3, i.e. shear modulus G = E / (2 (1 + nu)) = 26.9 MPa, for
//    particles and walls.
// Both with a normal dashpot of damping ratio beta for a coefficient of restitution
// e = 0.5: e = exp(-pi beta / sqrt(1 - beta^2)) gives beta = -ln e / sqrt(pi^2 + ln^2 e)
// = 0.2155 (exact for the linear spring; approximate for Hertz). No shear dashpot.
//
// What is timed and what is not:
//  1. Settling (not timed). Particles are placed on a loose hexagonal lattice (2D) or a
//     hexagonal close-packed lattice (3D) of spacing 2 r_max (1 + 5 %) with a small random
//     jitter, and settle with local damping alpha = 0.7 (--settle-damping):
//     a. without friction (--settle-friction 0), the way to a dense specimen, until
//        Simulation::unbalanced_ratio() < --settle-ratio (1e-2) or --settle-cap steps.
//        In 3D this runs under gravity scaled by a factor G to save steps (default: the
//        largest G <= 1000 whose estimated self-weight overlap at the bottom of the bed,
//        the whole column's weight on one contact, stays below 2 % of the mean radius;
//        G = 1 in the 2D case, whose discs of unit thickness are heavy). The extra
//        (G - 1) g comes from a post-force hook, which then brings G down to 1
//        geometrically over max(4000, 200 x bed layers) steps, after which the bed
//        settles, still frictionless, at 1 g until the ratio < 5 x --settle-ratio;
//     b. with the case's friction 0.5 (Simulation::update_materials) at 1 g, until the
//        ratio < --final-ratio (1e-3): the dense packing jams where it is.
//     With --settle-mass-floor F (case D, a wide gradation) the particles smaller than F
//     mean radii settle with the mass of one of F mean radii (mass scaling), so that the
//     time step of the settling is that of a narrow gradation, not of the finest grains.
//  2. Restart (not timed). SimulationSettings (local damping among them) are fixed when a
//     Simulation is built, so the timed model is a new Simulation made from the settled
//     positions and radii, at rest. Its shear forces start from zero, so it first runs
//     --resettle-steps (500) cycles with local damping 0.7 applied by a post-force hook
//     (the same formula as SimulationSettings::local_damping), then the hook is switched
//     off. Its initialize() (neighbour lists, time step) is not timed either.
//  3. Timed: exactly --steps cycles of Simulation::run, std::chrono::steady_clock, local
//     damping 0 (the dashpots remain).
// With --cache FILE the settled packing of step 1 (CSV x,y[,z],r; '#' lines hold the
// case and the box) is written to FILE, and read instead of settling when FILE exists
// and was made for the same case and settling options. The CSV keeps 17 digits, so a run
// from the cache is the same as the run that settled.
//
// Output: one line of key=value pairs on stdout (progress goes to stderr).

#include <dem/contact/contact_laws.h>
#include <dem/contact/force_model.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/search/neighbour_search.h>
#include <dem/simulation.h>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

namespace
{
  using dem::Vector;

  // ---------------------------------------------------------------------------
  // The case's fixed parameters
  // ---------------------------------------------------------------------------

  constexpr double mean_radius        = 1e-3; // [m]
  constexpr double density            = 2630; // [kg/m^3]
  constexpr double friction           = 0.5;  // [-]
  constexpr double gravity            = 9.81; // [m/s^2]
  constexpr double contact_stiffness  = 1e5;  // linear k_n = k_s of a contact [N/m]
  constexpr double young_modulus      = 70e6; // hertz E [Pa]
  constexpr double poisson_ratio      = 0.3;  // hertz nu [-]
  constexpr double restitution        = 0.5;  // target coefficient of restitution
  constexpr double restart_damping    = 0.7;  // PFC local damping of the restart cycles
  constexpr double lattice_gap        = 0.05; // lattice spacing = 2 r_max (1 + gap)
  constexpr double max_gravity_factor = 1000; // cap of the settling gravity factor
  constexpr double overlap_target     = 2e-2; // self-weight overlap / mean radius, settling

  /// Solid fraction assumed for the settled bed when the box is sized.
  template <int dim>
  constexpr double expected_solid_fraction = dim == 2 ? 0.80 : 0.60;

  /// Normal damping ratio beta for restitution e of a linear spring-dashpot:
  /// e = exp(-pi beta / sqrt(1 - beta^2))  <=>  beta = -ln e / sqrt(pi^2 + ln^2 e).
  double damping_ratio_for(const double e)
  {
    const double l = std::log(e);
    return -l / std::sqrt(dem::pi * dem::pi + l * l);
  }

  double shear_modulus() { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }

  // ---------------------------------------------------------------------------
  // Options
  // ---------------------------------------------------------------------------

  struct Options
  {
    int           dim          = 3;
    std::size_t   n            = 10000;
    std::size_t   steps        = 2000;
    int           threads      = 0; // 0: OpenMP's default
    std::string   law          = "linear";
    std::uint64_t seed         = 1;
    double        radius_ratio = 1.5; // r_max / r_min
    std::string   cache;
    std::size_t   settle_cap        = 500000;
    double        settle_ratio      = 1e-2;
    double        final_ratio       = 1e-3;
    double        settle_gravity    = 0; // gravity factor while settling; 0: automatic
    std::size_t   resettle_steps    = 500;
    double        settle_friction   = 0;
    double        settle_damping    = 0.7;
    double        settle_mass_floor = 0;     // mass scaling while settling; 0: none
    bool          pair_forces       = false; // SimulationSettings::record_pair_forces
    bool          phase_times       = false; // wall time of each phase of the timed steps
    std::size_t   interleave        = 0;     // > 0: timed steps alternate 1 and T threads in chunks
    std::size_t   tile              = 1;     // mirror copies of a base bed per horizontal axis
    std::string   tile_from;                 // the base bed's cache
  };

  [[noreturn]] void usage(const std::string &message)
  {
    if (!message.empty())
      std::cerr << "bench_settled_bed: " << message << "\n\n";
    std::cerr << "usage: bench_settled_bed [options]\n"
                 "  --dim 2|3              discs (2) or spheres (3) [3]\n"
                 "  --n N                  number of particles [10000]\n"
                 "  --steps S              timed cycles [2000]\n"
                 "  --threads T            OpenMP threads (omp_set_num_threads) [OpenMP default]\n"
                 "  --law linear|hertz     contact law [linear]\n"
                 "  --seed S               random seed of radii and lattice jitter [1]\n"
                 "  --radius-ratio Q       r_max / r_min, mean radius 1 mm [1.5: 0.8..1.2 mm]\n"
                 "  --cache FILE           read the settled packing from FILE, or write it there\n"
                 "  --tile K --tile-from F  the bed of N / K^(dim-1) particles (cache F, settled if\n"
                 "                         missing) mirrored K times along each horizontal axis,\n"
                 "                         then settled with friction [1: no tiling]\n"
                 "  --pair-forces 0|1      keep each pair's contact force (what stress measurements\n"
                 "                         read) [0, like the other codes' runs]\n"
                 "  --settle-cap S         most settling cycles per phase [500000]\n"
                 "  --settle-ratio X       frictionless settling ends at unbalanced ratio < X [1e-2]\n"
                 "  --final-ratio X        settling with friction ends at ratio < X [1e-3]\n"
                 "  --settle-gravity G     gravity factor of the first settling phase [auto]\n"
                 "  --settle-friction MU   friction coefficient while settling [0]\n"
                 "  --settle-damping A     local damping while settling [0.7]\n"
                 "  --settle-mass-floor F  while settling, particles smaller than F mean radii get\n"
                 "                         the mass of one of F mean radii (mass scaling) [0: none]\n"
                 "  --resettle-steps S     damped cycles before the timed ones [500]\n"
                 "  --phase-times 0|1      time the phases of the timed steps (motion and rebuild,\n"
                 "                         forces, velocities) by hooks [0]\n"
                 "  --interleave K         the timed steps alternate between 1 thread and --threads T\n"
                 "                         threads every K steps, each timed on its own: the speed-up\n"
                 "                         T/1 of one run, insensitive to the machine's speed drifting\n"
                 "                         between runs (the result is that of one thread count) [0: off]\n";
    std::exit(message.empty() ? 0 : 2);
  }

  template <typename T>
  T parse_number(const std::string &key, const std::string &text)
  {
    std::istringstream in(text);
    T                  value{};
    in >> value;
    if (in.fail() || !in.eof())
      usage("bad value '" + text + "' for " + key);
    return value;
  }

  Options parse(int argc, char **argv)
  {
    Options o;
    for (int a = 1; a < argc; ++a)
      {
        std::string key = argv[a], value;
        if (key == "--help" || key == "-h")
          usage("");
        const auto eq = key.find('=');
        if (eq != std::string::npos)
          {
            value = key.substr(eq + 1);
            key   = key.substr(0, eq);
          }
        else
          {
            if (a + 1 >= argc)
              usage("missing value for " + key);
            value = argv[++a];
          }
        if (key == "--dim")
          o.dim = parse_number<int>(key, value);
        else if (key == "--n")
          o.n = parse_number<std::size_t>(key, value);
        else if (key == "--steps")
          o.steps = parse_number<std::size_t>(key, value);
        else if (key == "--threads")
          o.threads = parse_number<int>(key, value);
        else if (key == "--law")
          o.law = value;
        else if (key == "--seed")
          o.seed = parse_number<std::uint64_t>(key, value);
        else if (key == "--radius-ratio")
          o.radius_ratio = parse_number<double>(key, value);
        else if (key == "--cache")
          o.cache = value;
        else if (key == "--settle-cap")
          o.settle_cap = parse_number<std::size_t>(key, value);
        else if (key == "--final-ratio")
          o.final_ratio = parse_number<double>(key, value);
        else if (key == "--settle-ratio")
          o.settle_ratio = parse_number<double>(key, value);
        else if (key == "--settle-damping")
          o.settle_damping = parse_number<double>(key, value);
        else if (key == "--settle-mass-floor")
          o.settle_mass_floor = parse_number<double>(key, value);
        else if (key == "--settle-friction")
          o.settle_friction = parse_number<double>(key, value);
        else if (key == "--resettle-steps")
          o.resettle_steps = parse_number<std::size_t>(key, value);
        else if (key == "--settle-gravity")
          o.settle_gravity = parse_number<double>(key, value);
        else if (key == "--tile")
          o.tile = parse_number<std::size_t>(key, value);
        else if (key == "--tile-from")
          o.tile_from = value;
        else if (key == "--phase-times")
          o.phase_times = parse_number<int>(key, value) != 0;
        else if (key == "--interleave")
          o.interleave = parse_number<std::size_t>(key, value);
        else if (key == "--pair-forces")
          o.pair_forces = parse_number<int>(key, value) != 0;
        else
          usage("unknown option " + key);
      }
    if (o.dim != 2 && o.dim != 3)
      usage("--dim must be 2 or 3");
    if (o.n < 2)
      usage("--n must be at least 2");
    if (o.law != "linear" && o.law != "hertz")
      usage("--law must be linear or hertz");
    if (!(o.radius_ratio >= 1.0))
      usage("--radius-ratio must be >= 1");
    if (o.threads < 0)
      usage("--threads must be >= 0");
    if (o.tile < 1)
      usage("--tile must be >= 1");
    if (o.tile > 1)
      {
        const std::size_t copies = o.dim == 2 ? o.tile : o.tile * o.tile;
        if (o.n % copies != 0)
          usage("--n must be a multiple of " + std::to_string(copies) + " for --tile " +
                std::to_string(o.tile));
        if (o.tile_from.empty())
          usage("--tile needs --tile-from FILE (the base bed's cache)");
      }
    if (!(o.settle_ratio > 0) || !(o.final_ratio > 0))
      usage("--settle-ratio and --final-ratio must be > 0");
    if (o.settle_gravity < 0)
      usage("--settle-gravity must be >= 0");
    if (!(o.settle_mass_floor >= 0))
      usage("--settle-mass-floor must be >= 0");
    return o;
  }

  // ---------------------------------------------------------------------------
  // Helpers
  // ---------------------------------------------------------------------------

  /// SplitMix64: small, fast and the same on every platform (unlike std:: distributions).
  class Random
  {
  public:
    explicit Random(const std::uint64_t seed) : state_(seed) {}
    std::uint64_t next()
    {
      std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
      z               = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z               = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      return z ^ (z >> 31);
    }
    /// Uniform in [0, 1).
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
    double uniform(const double a, const double b) { return a + (b - a) * uniform(); }

  private:
    std::uint64_t state_;
  };

  /// A value from /proc/self/status in bytes (e.g. "VmHWM"), 0 if not found.
  std::size_t proc_status_bytes(const char *key)
  {
    std::ifstream in("/proc/self/status");
    std::string   line;
    const auto    k = std::string(key) + ":";
    while (std::getline(in, line))
      if (line.compare(0, k.size(), k) == 0)
        return std::strtoull(line.c_str() + k.size(), nullptr, 10) * 1024;
    return 0;
  }

  double seconds_since(const std::chrono::steady_clock::time_point t0)
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  /// The radius range [r_min, r_max] with mean mean_radius and r_max / r_min = q.
  std::pair<double, double> radius_range(const double q)
  {
    return {2.0 * mean_radius / (1.0 + q), 2.0 * mean_radius * q / (1.0 + q)};
  }

  /// E[r^p] for r uniform in [a, b].
  double radius_moment(const double a, const double b, const int p)
  {
    if (b == a)
      return std::pow(a, p);
    return (std::pow(b, p + 1) - std::pow(a, p + 1)) / ((p + 1) * (b - a));
  }

  /// The model as it is stored between phases and in the cache.
  template <int dim>
  struct Packing
  {
    std::vector<Vector<dim>> position;
    std::vector<double>      radius;
    Vector<dim>              box_upper; // the box is [0, box_upper]
  };

  // ---------------------------------------------------------------------------
  // Building the model
  // ---------------------------------------------------------------------------

  dem::Material make_material(const std::string &law, const double mu)
  {
    dem::Material m;
    m.name            = law == "linear" ? "bed-linear" : "bed-hertz";
    m.density         = density;
    m.friction        = mu;
    const double beta = damping_ratio_for(restitution);
    if (law == "linear")
      {
        // Two bodies in series: each gets twice the contact stiffness.
        m.contact.set("normal stiffness", 2.0 * contact_stiffness);
        m.contact.set("shear stiffness", 2.0 * contact_stiffness);
        m.contact.set("normal damping ratio", beta);
        m.contact.set("shear damping ratio", 0.0);
        m.contact.fill_defaults(dem::LinearLaw::entries());
      }
    else
      {
        m.contact.set("shear modulus", shear_modulus());
        m.contact.set("poisson ratio", poisson_ratio);
        m.contact.set("normal damping ratio", beta);
        m.contact.set("shear damping ratio", 0.0);
        m.contact.fill_defaults(dem::HertzLaw::entries());
      }
    return m;
  }

  /// The walls of the closed box [0, upper].
  void add_box_walls(std::vector<dem::Wall<2>> &walls, const Vector<2> &u)
  {
    using Segment        = dem::WallShape<2>::Segment;
    const Vector<2> c[4] = {Vector<2>(0, 0), Vector<2>(u[0], 0), Vector<2>(u[0], u[1]), Vector<2>(0, u[1])};
    const char     *names[4] = {"floor", "right", "lid", "left"};
    for (int s = 0; s < 4; ++s)
      {
        const Vector<2> a = c[s], b = c[(s + 1) % 4];
        walls.emplace_back(names[s], Segment{a, b}, Vector<2>(0.5 * (a + b)), 0);
      }
  }

  void add_box_walls(std::vector<dem::Wall<3>> &walls, const Vector<3> &u)
  {
    const double X = u[0], Y = u[1], Z = u[2];
    // Corners counter-clockwise seen from inside the box (normals point inwards).
    const std::vector<std::pair<const char *, std::vector<Vector<3>>>> faces = {
        {"floor", {{0, 0, 0}, {X, 0, 0}, {X, Y, 0}, {0, Y, 0}}},
        {"lid", {{0, 0, Z}, {0, Y, Z}, {X, Y, Z}, {X, 0, Z}}},
        {"x-", {{0, 0, 0}, {0, Y, 0}, {0, Y, Z}, {0, 0, Z}}},
        {"x+", {{X, 0, 0}, {X, 0, Z}, {X, Y, Z}, {X, Y, 0}}},
        {"y-", {{0, 0, 0}, {0, 0, Z}, {X, 0, Z}, {X, 0, 0}}},
        {"y+", {{0, Y, 0}, {X, Y, 0}, {X, Y, Z}, {0, Y, Z}}},
    };
    for (const auto &[name, corners] : faces)
      {
        Vector<3> centre = Vector<3>::Zero();
        for (const auto &v : corners)
          centre += v;
        walls.emplace_back(name, dem::walls::make_convex_facet(corners), Vector<3>(centre / 4.0), 0);
      }
  }

  /// A simulation of `packing` at rest with the given gravity and local damping.
  /// With `settling`, the particles smaller than --settle-mass-floor mean radii
  /// have the mass (and inertia) of one of that radius: their density is raised
  /// by (floor / r)^dim. The time step then follows the particles of that size,
  /// not the smallest ones; the packing at rest is that of the heavier fines,
  /// which the timed model (true masses) brings to rest again in its untimed
  /// cycles.
  template <int dim>
  std::unique_ptr<dem::Simulation<dim>>
  make_simulation(const Options &o, const Packing<dim> &p, const double g, const double damping,
                  const double mu = friction, const bool settling = false)
  {
    dem::SimulationSettings<dim> s;
    s.contact_law      = o.law;
    s.gravity          = Vector<dim>::Zero();
    s.gravity[dim - 1] = -g;
    s.local_damping    = damping;
    // No energy account, like the other codes' runs (they compute none unless
    // asked): the same forces and motion to the bit, less work per contact.
    s.track_energies = false;
    // Nor a record of each pair's force (the other codes keep none unless a
    // compute asks): the same motion to the bit, 24 bytes less per pair.
    s.record_pair_forces = o.pair_forces;
    auto sim             = std::make_unique<dem::Simulation<dim>>(s);
    sim->materials.push_back(make_material(o.law, mu));
    add_box_walls(sim->walls, p.box_upper);
    const double floor = settling ? o.settle_mass_floor * mean_radius : 0.0;
    for (std::size_t i = 0; i < p.radius.size(); ++i)
      {
        const double r = p.radius[i];
        sim->particles.add(p.position[i], r, r < floor ? density * std::pow(floor / r, dim) : density, 0, i);
      }
    sim->initialize();
    return sim;
  }

  template <int dim>
  Packing<dim> packing_of(const dem::Simulation<dim> &sim, const Vector<dim> &box_upper)
  {
    Packing<dim> p;
    p.position  = sim.particles.position;
    p.radius    = sim.particles.radius;
    p.box_upper = box_upper;
    return p;
  }

  /// Width of the box base (square in 3D) for a bed about as deep as wide.
  template <int dim>
  double box_width(const Options &o)
  {
    const auto [a, b]  = radius_range(o.radius_ratio);
    const double solid = o.n * (dim == 2 ? dem::pi * radius_moment(a, b, 2)
                                         : 4.0 / 3.0 * dem::pi * radius_moment(a, b, 3));
    return std::pow(solid / expected_solid_fraction<dim>, 1.0 / dim);
  }

  /// The loose initial lattice: hexagonal rows (2D) or hexagonal close-packed layers
  /// (3D) filled from the floor up, the top layer's sites chosen at random.
  template <int dim>
  Packing<dim> initial_lattice(const Options &o)
  {
    Random random(o.seed);
    const auto [r_min, r_max] = radius_range(o.radius_ratio);
    const double width        = box_width<dim>(o);
    const double spacing      = 2.0 * r_max * (1.0 + lattice_gap);
    // Each centre moves by at most half the gap, so no two particles overlap.
    const double jitter      = 0.5 * (spacing - 2.0 * r_max) / std::sqrt(double(dim));
    const double row_pitch   = spacing * std::sqrt(3.0) / 2.0;
    const double layer_pitch = spacing * std::sqrt(2.0 / 3.0);
    const double lo = r_max + jitter, hi = width - r_max - jitter;
    if (hi - lo < 2 * spacing)
      throw std::invalid_argument("too few particles for a box");

    Packing<dim> p;
    double       top = 0;
    for (long layer = 0; p.position.size() < o.n; ++layer)
      {
        // The sites of one layer (dim = 3) or one row (dim = 2).
        std::vector<Vector<dim>> sites;
        if constexpr (dim == 2)
          {
            const double y = lo + layer * row_pitch;
            for (double x = lo + (layer % 2) * 0.5 * spacing; x <= hi; x += spacing)
              sites.push_back(Vector<2>(x, y));
          }
        else
          {
            const double z      = lo + layer * layer_pitch;
            const double offset = layer % 2 ? spacing * std::sqrt(3.0) / 6.0 : 0.0;
            long         row    = 0;
            for (double y = lo + offset; y <= hi; y += row_pitch, ++row)
              for (double x = lo + ((row + layer) % 2) * 0.5 * spacing; x <= hi; x += spacing)
                sites.push_back(Vector<3>(x, y, z));
          }
        const std::size_t wanted = std::min(sites.size(), o.n - p.position.size());
        if (wanted < sites.size())
          for (std::size_t k = 0; k < wanted; ++k) // partial Fisher-Yates
            std::swap(sites[k], sites[k + random.next() % (sites.size() - k)]);
        for (std::size_t k = 0; k < wanted; ++k)
          {
            Vector<dim> x = sites[k];
            for (int d = 0; d < dim; ++d)
              x[d] += random.uniform(-jitter, jitter);
            p.position.push_back(x);
            p.radius.push_back(random.uniform(r_min, r_max));
            top = std::max(top, x[dim - 1]);
          }
      }
    p.box_upper          = Vector<dim>::Constant(width);
    p.box_upper[dim - 1] = top + 3.0 * r_max;
    return p;
  }

  /// Expected depth of the settled bed in mean particle diameters.
  template <int dim>
  double bed_layers(const Options &o)
  {
    const auto [a, b]  = radius_range(o.radius_ratio);
    const double solid = o.n * (dim == 2 ? dem::pi * radius_moment(a, b, 2)
                                         : 4.0 / 3.0 * dem::pi * radius_moment(a, b, 3));
    const double depth = solid / expected_solid_fraction<dim> / std::pow(box_width<dim>(o), dim - 1);
    return depth / (2.0 * mean_radius);
  }

  /// Gravity factor of the first settling phase: the largest one (up to
  /// max_gravity_factor) whose self-weight overlap at the bottom of the bed, taking the
  /// whole column's weight on one contact, stays below overlap_target x mean radius.
  template <int dim>
  double automatic_gravity_factor(const Options &o)
  {
    const auto [a, b]   = radius_range(o.radius_ratio);
    const double mass   = density * (dim == 2 ? dem::pi * radius_moment(a, b, 2)
                                              : 4.0 / 3.0 * dem::pi * radius_moment(a, b, 3));
    const double force  = bed_layers<dim>(o) * mass * gravity;
    const double target = overlap_target * mean_radius;
    double       factor;
    if (o.law == "linear")
      factor = target / (force / contact_stiffness);
    else
      {
        // F = 4/3 E* sqrt(R*) u^(3/2), E* = E / (2 (1 - nu^2)), R* = r / 2.
        const double e_star = young_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio));
        const double c      = 4.0 / 3.0 * e_star * std::sqrt(0.5 * mean_radius);
        const double u      = std::pow(force / c, 2.0 / 3.0);
        factor              = std::pow(target / u, 1.5);
      }
    return std::clamp(factor, 1.0, max_gravity_factor);
  }

  /// Gravity beyond the 1 g of the settings while settling: a post-force hook adds
  /// (factor - 1) m g to every particle, so that gravity can change during one
  /// Simulation (settings are fixed) without losing the contact history.
  template <int dim>
  struct ExtraGravity
  {
    double factor = 1;

    void attach(dem::Simulation<dim> &sim)
    {
      sim.add_hook(dem::HookPoint::post_force, [this](dem::Simulation<dim> &s) {
        if (factor == 1.0)
          return;
        const double      a = -(factor - 1.0) * gravity;
        auto             &p = s.particles;
        const std::size_t n = p.size();
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i)
          p.force[i][dim - 1] += p.mass[i] * a;
      });
    }
  };

  /// PFC local damping applied by a post-force hook, F_d = -alpha |F| sign(v) per degree of
  /// freedom, exactly as SimulationSettings::local_damping does it, but with an alpha that
  /// can be changed (to 0) during a run, so that a packing can be brought to rest and then
  /// timed undamped in the same Simulation, contact history and all.
  template <int dim>
  struct HookDamping
  {
    double alpha = 0;
    /// Sums of |F| over the particles at the last step before and after the damping force.
    double sum_before = 0, sum_after = 0;

    struct Sums
    {
      double before = 0, after = 0;
      Sums  &operator+=(const Sums &o)
      {
        before += o.before;
        after += o.after;
        return *this;
      }
    };

    void attach(dem::Simulation<dim> &sim)
    {
      sim.add_hook(dem::HookPoint::post_force, [this](dem::Simulation<dim> &s) {
        if (alpha == 0)
          return;
        auto      &p    = s.particles;
        const auto sums = dem::deterministic_sum<Sums>(p.size(), [&](std::size_t b, std::size_t e) {
          Sums t;
          for (std::size_t i = b; i < e; ++i)
            {
              Vector<dim> &f = p.force[i];
              t.before += f.norm();
              for (int d = 0; d < dim; ++d)
                if (p.velocity[i][d] != 0)
                  f[d] -= alpha * std::abs(f[d]) * (p.velocity[i][d] > 0 ? 1.0 : -1.0);
              t.after += f.norm();
              auto &m = p.moment[i];
              for (int r = 0; r < dem::n_rotations<dim>; ++r)
                if (p.spin[i][r] != 0)
                  m[r] -= alpha * std::abs(m[r]) * (p.spin[i][r] > 0 ? 1.0 : -1.0);
            }
          return t;
        });
        sum_before = sums.before;
        sum_after       = sums.after;
      });
    }

    /// The unbalanced-force ratio without the damping force (which the Simulation,
    /// seeing it as part of the force, includes).
    double unbalanced_ratio(const dem::Simulation<dim> &sim) const
    {
      return alpha != 0 && sum_after > 0 ? sim.unbalanced_ratio() * sum_before / sum_after
                                         : sim.unbalanced_ratio();
    }
  };

  /// Wall time of the phases of each step, by hooks (Simulation::step runs move() and,
  /// when due, rebuild() before the pre-force hooks, the forces between the pre- and the
  /// post-force hooks, the velocities before the end-of-step hooks). The motion is timed
  /// apart for the steps that rebuilt the neighbour list.
  template <int dim>
  struct PhaseTimes
  {
    using Clock = std::chrono::steady_clock;
    Clock::time_point mark{};
    std::size_t       rebuilds = 0;
    double            motion = 0, motion_rebuild = 0, forces = 0, velocities = 0;
    bool              attached = false;

    static double since(Clock::time_point &t)
    {
      const auto   now = Clock::now();
      const double s   = std::chrono::duration<double>(now - t).count();
      t                = now;
      return s;
    }

    void attach(dem::Simulation<dim> &sim)
    {
      attached = true;
      rebuilds = sim.n_rebuilds();
      sim.add_hook(dem::HookPoint::pre_force, [this](dem::Simulation<dim> &s) {
        const bool rebuilt = s.n_rebuilds() != rebuilds;
        rebuilds           = s.n_rebuilds();
        (rebuilt ? motion_rebuild : motion) += since(mark);
      });
      sim.add_hook(dem::HookPoint::post_force, [this](dem::Simulation<dim> &) { forces += since(mark); });
      sim.add_hook(dem::HookPoint::end_of_step,
                   [this](dem::Simulation<dim> &) { velocities += since(mark); });
    }

    std::string report() const
    {
      if (!attached)
        return "";
      std::ostringstream s;
      s << " phase_motion_seconds=" << motion << " phase_motion_rebuild_seconds=" << motion_rebuild
        << " phase_forces_seconds=" << forces << " phase_velocities_seconds=" << velocities;
      return s.str();
    }
  };

  /// Run until the unbalanced ratio is below the limit or `cap` more steps.
  template <int dim>
  void settle(dem::Simulation<dim> &sim, const char *phase, const std::size_t cap, const double limit)
  {
    const auto        t0    = std::chrono::steady_clock::now();
    const std::size_t end   = sim.n_steps() + cap;
    double            shown = 0;
    const std::size_t chunk = 50;
    for (;;)
      {
        sim.run(std::min(chunk, end - sim.n_steps()));
        const bool   done = sim.unbalanced_ratio() < limit;
        const double t    = seconds_since(t0);
        if (done || t - shown > 15 || sim.n_steps() >= end)
          {
            shown = t;
            std::cerr << "  settle " << phase << ": step " << sim.n_steps()
                      << ", t = " << std::setprecision(4) << sim.time() << " s, ratio "
                      << sim.unbalanced_ratio() << ", Ek " << sim.kinetic_energy() << " J, Cn "
                      << sim.coordination_number() << ", dt " << sim.time_step() << " s, rebuilds "
                      << sim.n_rebuilds() << " (" << std::setprecision(3) << t << " s wall)" << std::endl;
          }
        if (done)
          return;
        if (sim.n_steps() >= end)
          {
            std::cerr << "  settle " << phase << ": step cap reached" << std::endl;
            return;
          }
      }
  }

  /// Steps over which the settling gravity factor comes down to 1 (geometrically): at
  /// least 4000 and 200 per layer of the bed, slow enough for the bed to unload
  /// quasi-statically (a 100k bed, 45 layers, unloaded from 400 g in 4000 steps, jumped
  /// off the floor).
  template <int dim>
  std::size_t gravity_ramp_steps(const Options &o)
  {
    return std::max<std::size_t>(4000, static_cast<std::size_t>(200 * bed_layers<dim>(o)));
  }

  /// Settle `packing` in place. Without friction (--settle-friction): under factor x g,
  /// then with the factor ramped down to 1; then with the case's friction at 1 g. Each
  /// phase until the unbalanced ratio is below the limit. Returns the steps.
  template <int dim>
  std::size_t settle_packing(const Options &o, Packing<dim> &packing, const double factor)
  {
    auto              sim = make_simulation(o, packing, gravity, o.settle_damping, o.settle_friction, true);
    ExtraGravity<dim> extra;
    extra.factor = factor;
    extra.attach(*sim);
    settle(*sim, factor > 1 ? "(scaled gravity, no friction)" : "(no friction)", o.settle_cap,
           o.settle_ratio);
    if (factor > 1)
      {
        const std::size_t start = sim->n_steps(), ramp = gravity_ramp_steps<dim>(o);
        sim->add_hook(dem::HookPoint::pre_force, [&](dem::Simulation<dim> &s) {
          const double x = std::min(1.0, double(s.n_steps() - start) / ramp);
          extra.factor   = x < 1 ? std::pow(factor, 1.0 - x) : 1.0;
        });
        sim->run(ramp);
        // Let the unloaded bed come back to rest before friction fixes it.
        settle(*sim, "(1 g, no friction)", o.settle_cap, 5 * o.settle_ratio);
      }
    // Friction on: the dense packing jams where it is.
    sim->materials[0].friction = friction;
    sim->update_materials();
    settle(*sim, "(1 g, friction)", o.settle_cap, o.final_ratio);
    packing = packing_of(*sim, packing.box_upper);
    return sim->n_steps();
  }

  /// K^(dim-1) copies of `base` side by side, every other copy mirrored across
  /// the shared side wall (so that the two layers that met a wall face each
  /// other), in the cell order of the whole bed.
  template <int dim>
  Packing<dim> mirror_tiles(const Packing<dim> &base, const std::size_t k)
  {
    Packing<dim> out;
    out.box_upper = base.box_upper;
    for (int d = 0; d < dim - 1; ++d)
      out.box_upper[d] *= double(k);
    const std::size_t copies = dim == 2 ? k : k * k;
    out.position.reserve(copies * base.radius.size());
    out.radius.reserve(copies * base.radius.size());
    for (std::size_t c = 0; c < copies; ++c)
      {
        const std::size_t a[2] = {c % k, c / k};
        for (std::size_t i = 0; i < base.radius.size(); ++i)
          {
            Vector<dim> x = base.position[i];
            for (int d = 0; d < dim - 1; ++d)
              {
                const double w = base.box_upper[d];
                x[d]           = double(a[d]) * w + (a[d] % 2 ? w - x[d] : x[d]);
              }
            out.position.push_back(x);
            out.radius.push_back(base.radius[i]);
          }
      }
    const auto   order = dem::NeighbourSearch<dim>::cell_order(out.position, out.radius, 0.25 * mean_radius);
    Packing<dim> sorted;
    sorted.box_upper = out.box_upper;
    for (const auto i : order)
      {
        sorted.position.push_back(out.position[i]);
        sorted.radius.push_back(out.radius[i]);
      }
    return sorted;
  }

  // ---------------------------------------------------------------------------
  // The cache
  // ---------------------------------------------------------------------------

  template <int dim>
  std::string cache_tag(const Options &o)
  {
    std::ostringstream s;
    // procedure: bump when the settling changes, so that old caches are settled again.
    s << "procedure=2 dim=" << dim << " n=" << o.n << " law=" << o.law << " seed=" << o.seed
      << " radius_ratio=" << std::setprecision(17) << o.radius_ratio
      << " settle_friction=" << o.settle_friction << " settle_damping=" << o.settle_damping
      << " settle_gravity=" << o.settle_gravity << " settle_ratio=" << o.settle_ratio
      << " final_ratio=" << o.final_ratio << " settle_cap=" << o.settle_cap;
    if (o.tile > 1)
      s << " tile=" << o.tile;
    if (o.settle_mass_floor > 0)
      s << " settle_mass_floor=" << o.settle_mass_floor;
    return s.str();
  }

  template <int dim>
  void write_cache(const std::string &file, const Options &o, const Packing<dim> &p)
  {
    const std::string tmp = file + ".tmp";
    {
      std::ofstream out(tmp);
      out << std::setprecision(17);
      out << "# bench_settled_bed packing " << cache_tag<dim>(o) << "\n# box";
      for (int d = 0; d < dim; ++d)
        out << " " << p.box_upper[d];
      out << "\n" << (dim == 2 ? "x,y,r" : "x,y,z,r") << "\n";
      for (std::size_t i = 0; i < p.radius.size(); ++i)
        {
          for (int d = 0; d < dim; ++d)
            out << p.position[i][d] << ",";
          out << p.radius[i] << "\n";
        }
      if (!out)
        throw std::runtime_error("cannot write " + tmp);
    }
    if (std::rename(tmp.c_str(), file.c_str()) != 0)
      throw std::runtime_error("cannot rename " + tmp + " to " + file);
  }

  /// Read the cache; false if FILE does not exist or holds another case's packing.
  template <int dim>
  bool read_cache(const std::string &file, const Options &o, Packing<dim> &p)
  {
    std::ifstream in(file);
    if (!in)
      return false;
    std::string line;
    bool        tag_ok = false, box_ok = false;
    while (std::getline(in, line))
      {
        if (line.empty())
          continue;
        if (line[0] == '#')
          {
            if (line.find("packing ") != std::string::npos)
              tag_ok = line.substr(line.find("packing ") + 8) == cache_tag<dim>(o);
            else if (line.compare(0, 5, "# box") == 0)
              {
                std::istringstream s(line.substr(5));
                for (int d = 0; d < dim; ++d)
                  s >> p.box_upper[d];
                box_ok = !s.fail();
              }
            continue;
          }
        if (line[0] == 'x')
          continue; // header
        Vector<dim> x;
        double      r = 0;
        const char *c = line.c_str();
        char       *end;
        for (int d = 0; d < dim; ++d)
          {
            x[d] = std::strtod(c, &end);
            c    = end + 1;
          }
        r = std::strtod(c, &end);
        p.position.push_back(x);
        p.radius.push_back(r);
      }
    if (!tag_ok || !box_ok || p.radius.size() != o.n)
      {
        std::cerr << "bench_settled_bed: " << file << " is not a packing for " << cache_tag<dim>(o)
                  << "; settling again (it will be overwritten)" << std::endl;
        p = Packing<dim>();
        return false;
      }
    return true;
  }

  // ---------------------------------------------------------------------------
  // The benchmark
  // ---------------------------------------------------------------------------

  /// FNV-1a of the final positions in id order: equal for runs that agree bit for bit.
  template <int dim>
  std::uint64_t checksum(const dem::ParticleStore<dim> &p)
  {
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (const auto i : order)
      for (int d = 0; d < dim; ++d)
        {
          std::uint64_t bits;
          std::memcpy(&bits, &p.position[i][d], sizeof bits);
          for (int b = 0; b < 8; ++b)
            h = (h ^ ((bits >> (8 * b)) & 0xff)) * 0x100000001b3ull;
        }
    return h;
  }

  /// Solid fraction of the bed between 20 % and 70 % of its height (centres in the slab).
  template <int dim>
  double core_solid_fraction(const dem::ParticleStore<dim> &p, const Vector<dim> &box_upper)
  {
    double top = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      top = std::max(top, p.position[i][dim - 1] + p.radius[i]);
    const double z0 = 0.2 * top, z1 = 0.7 * top;
    double       solid = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.position[i][dim - 1] >= z0 && p.position[i][dim - 1] < z1)
        solid += dem::Dimension<dim>::volume(p.radius[i]);
    double base = 1;
    for (int d = 0; d < dim - 1; ++d)
      base *= box_upper[d];
    return solid / (base * (z1 - z0));
  }

  template <int dim>
  int run(const Options &o, const std::size_t baseline_rss)
  {
    // 1. The settled packing (not timed).
    Packing<dim> packing;
    std::string  source         = "cache";
    std::size_t  settle_steps   = 0;
    double       settle_seconds = 0, gravity_factor = 1;
    const bool   cached = !o.cache.empty() && read_cache(o.cache, o, packing);
    if (!cached && o.tile > 1)
      {
        // The base bed, from its cache or settled into it.
        Options base = o;
        base.n       = o.n / (dim == 2 ? o.tile : o.tile * o.tile);
        base.tile    = 1;
        base.cache   = o.tile_from;
        Packing<dim> one;
        if (!read_cache(base.cache, base, one))
          {
            one = initial_lattice<dim>(base);
            settle_steps += settle_packing(base, one,
                                           base.settle_gravity > 0 ? base.settle_gravity
                                                                   : automatic_gravity_factor<dim>(base));
            write_cache(base.cache, base, one);
          }
        source        = "tiled";
        const auto t0 = std::chrono::steady_clock::now();
        packing       = mirror_tiles(one, o.tile);
        std::cerr << "bench_settled_bed: " << (dim == 2 ? o.tile : o.tile * o.tile) << " mirrored copies of "
                  << o.tile_from << ": " << packing.radius.size() << " particles in a box of "
                  << packing.box_upper.transpose() << " m; settling with friction" << std::endl;
        auto sim = make_simulation(o, packing, gravity, o.settle_damping, friction, true);
        settle(*sim, "(tiled, 1 g, friction)", o.settle_cap, o.final_ratio);
        settle_steps += sim->n_steps();
        packing        = packing_of(*sim, packing.box_upper);
        settle_seconds = seconds_since(t0);
        if (!o.cache.empty())
          write_cache(o.cache, o, packing);
      }
    else if (!cached)
      {
        source         = "settled";
        const auto t0  = std::chrono::steady_clock::now();
        packing        = initial_lattice<dim>(o);
        gravity_factor = o.settle_gravity > 0 ? o.settle_gravity : automatic_gravity_factor<dim>(o);
        std::cerr << "bench_settled_bed: settling " << o.n << " particles in a box of "
                  << packing.box_upper.transpose() << " m, gravity x " << gravity_factor << std::endl;
        settle_steps   = settle_packing(o, packing, gravity_factor);
        settle_seconds = seconds_since(t0);
        if (!o.cache.empty())
          write_cache(o.cache, o, packing);
      }

    // 2. The timed model: no local damping, at rest (not timed).
    const Vector<dim> box = packing.box_upper;
    auto              sim = make_simulation(o, packing, gravity, 0.0);
    packing               = Packing<dim>();
    // Restarting from positions loses the contacts' shear forces; let the bed find them
    // again under local damping before the damping goes (not timed).
    HookDamping<dim> damping;
    damping.alpha = restart_damping;
    damping.attach(*sim);
    if (o.steps > 0) // --steps 0 only prepares the cache
      sim->run(o.resettle_steps);
    const double resettle_ratio      = damping.unbalanced_ratio(*sim);
    damping.alpha                    = 0;
    const double      kinetic_start  = sim->kinetic_energy();
    const double      dt_start       = sim->time_step();
    const std::size_t rebuilds_start = sim->n_rebuilds();

    // 3. The timed cycles.
    PhaseTimes<dim> phases;
    if (o.phase_times)
      phases.attach(*sim);
    const auto t0 = std::chrono::steady_clock::now();
    phases.mark   = t0;
    // Interleaved: chunks of 1 and T threads in turn, each count timed apart.
    const int   team             = omp_get_max_threads();
    double      chunk_seconds[2] = {0, 0};
    std::size_t chunk_steps[2]   = {0, 0};
    if (o.interleave > 0)
      for (std::size_t done = 0, k = 0; done < o.steps; k = 1 - k)
        {
          const std::size_t chunk = std::min(o.interleave, o.steps - done);
          omp_set_num_threads(k == 0 ? 1 : team);
          const auto start = std::chrono::steady_clock::now();
          sim->run(chunk);
          chunk_seconds[k] += seconds_since(start);
          chunk_steps[k] += chunk;
          done += chunk;
        }
    else
      sim->run(o.steps);
    omp_set_num_threads(team);
    const double       seconds = seconds_since(t0);
    std::ostringstream interleaved;
    if (o.interleave > 0)
      {
        const auto rate = [&](const int k) {
          return chunk_seconds[k] > 0 ? double(sim->particles.size()) * chunk_steps[k] / chunk_seconds[k]
                                      : 0.0;
        };
        interleaved << " interleave=" << o.interleave
                    << " interleaved_particle_steps_per_second_1=" << rate(0)
                    << " interleaved_particle_steps_per_second_" << team << "=" << rate(1)
                    << " interleaved_speed_up=" << (rate(0) > 0 ? rate(1) / rate(0) : 0.0);
      }

    const std::size_t n      = sim->particles.size();
    const auto        hwm    = proc_status_bytes("VmHWM");
    const auto        rss    = proc_status_bytes("VmRSS");
    const auto        memory = sim->memory_use();
    std::cout << std::setprecision(6) << "dim=" << dim << " n=" << n << " law=" << o.law
              << " threads=" << omp_get_max_threads() << " wait_policy="
              << (std::getenv("OMP_WAIT_POLICY") ? std::getenv("OMP_WAIT_POLICY") : "default")
              << " spin_count=" << (std::getenv("GOMP_SPINCOUNT") ? std::getenv("GOMP_SPINCOUNT") : "default")
              << " kernels=" << dem::kernel_variant() << " steps=" << o.steps << " seconds=" << seconds
              << " particle_steps_per_second=" << (seconds > 0 ? double(n) * o.steps / seconds : 0.0)
              << " bytes_per_particle=" << double(sim->memory_bytes()) / n
              << " bytes_per_particle_particles=" << double(memory.particles) / n
              << " bytes_per_particle_pair_contacts=" << double(memory.pair_contacts) / n
              << " bytes_per_particle_wall_contacts=" << double(memory.wall_contacts) / n
              << " bytes_per_particle_search=" << double(memory.search) / n
              << " pair_forces=" << o.pair_forces << " bytes_per_candidate_pair="
              << double(memory.pair_contacts) / std::max<std::size_t>(1, sim->contacts().size())
              << " peak_rss_bytes_per_particle=" << double(hwm) / n
              << " peak_rss_net_bytes_per_particle=" << (double(hwm) - double(baseline_rss)) / n
              << " rss_bytes_per_particle=" << double(rss) / n
              << " contacts_per_particle=" << sim->coordination_number() << " touching=" << sim->n_touching()
              << " candidate_pairs=" << sim->contacts().size()
              << " kernel_blocks=" << sim->contacts().n_blocks()
              << " rebuilds=" << sim->n_rebuilds() - rebuilds_start << " time_step=" << sim->time_step()
              << " time_step_start=" << dt_start << " kinetic_energy=" << sim->kinetic_energy()
              << " kinetic_energy_start=" << kinetic_start
              << " resettle_steps=" << (o.steps > 0 ? o.resettle_steps : 0)
              << " resettle_ratio=" << resettle_ratio << " unbalanced_ratio=" << sim->unbalanced_ratio()
              << " solid_fraction=" << core_solid_fraction(sim->particles, box) << " packing=" << source
              << " settle_steps=" << settle_steps << " settle_seconds=" << settle_seconds
              << " settle_gravity_factor=" << gravity_factor << phases.report() << interleaved.str()
              << " checksum=" << std::hex << std::setw(16) << std::setfill('0') << checksum(sim->particles)
              << std::dec << std::endl;
    return 0;
  }
} // namespace

int main(int argc, char **argv)
{
  const Options o            = parse(argc, argv);
  const auto    baseline_rss = proc_status_bytes("VmRSS");
  if (o.threads > 0)
    omp_set_num_threads(o.threads);
  try
    {
      return o.dim == 2 ? run<2>(o, baseline_rss) : run<3>(o, baseline_rss);
    }
  catch (const std::exception &e)
    {
      std::cerr << "bench_settled_bed: " << e.what() << std::endl;
      return 1;
    }
}
