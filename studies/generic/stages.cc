#include <dem/core/polygon.h>
#include <studies/generic/stages.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace studies
{
  namespace
  {
    /// "key: value; key: value" with the value matching `value`.
    dealii::Patterns::Map named_values(const dealii::Patterns::PatternBase &value)
    {
      return dealii::Patterns::Map(Anything(), value, 0, dealii::Patterns::Map::max_int_value, ";", ":");
    }

    /// The (name, value) pairs of a named_values entry, in the deck's order.
    std::vector<std::pair<std::string, std::string>> read_named_values(const Deck        &deck,
                                                                       const std::string &key)
    {
      std::vector<std::pair<std::string, std::string>> out;
      for (const auto &item : split(deck.get(key), ';'))
        {
          const auto colon = item.find(':');
          if (colon == std::string::npos)
            deck.fail(key, "'name: value' pairs separated by ';'");
          const auto name  = split(item.substr(0, colon), ',');
          const auto value = item.substr(colon + 1);
          if (name.size() != 1)
            deck.fail(key, "one name before each ':'");
          out.emplace_back(name[0], value);
        }
      return out;
    }

    double to_number(const Deck &deck, const std::string &key, const std::string &text)
    {
      const auto items = split(text, ',');
      try
        {
          std::size_t used = 0;
          if (items.size() == 1)
            {
              const double v = std::stod(items[0], &used);
              if (used == items[0].size())
                return v;
            }
        }
      catch (const std::exception &)
        {
        }
      deck.fail(key, "a number after each ':'");
    }

    template <int dim>
    dem::Vector<dim> to_vector(const Deck &deck, const std::string &key, const std::string &text)
    {
      const auto       items = split(text, ',');
      dem::Vector<dim> v;
      if (items.size() != dim)
        deck.fail(key, std::to_string(dim) + " comma-separated numbers after each ':'");
      for (int d = 0; d < dim; ++d)
        v[d] = to_number(deck, key, items[d]);
      return v;
    }

    /// "'a', 'b'" (or "none"): the names of `items`, by `name_of`, for an error message.
    template <typename Items, typename NameOf>
    std::string known_names(const Items &items, const NameOf &name_of)
    {
      std::string known;
      for (const auto &item : items)
        known += (known.empty() ? "'" : ", '") + name_of(item) + "'";
      return known.empty() ? std::string("none") : known;
    }

    const std::vector<std::size_t> &walls_named(const Deck &deck, const std::string &key,
                                                const WallNames &walls, const std::string &name)
    {
      const auto it = walls.find(name);
      if (it == walls.end())
        deck.fail(key, "names of walls (" + known_names(walls, [](const auto &w) { return w.first; }) +
                           "), not '" + name + "'");
      return it->second;
    }

    std::uint16_t material_named(const Deck &deck, const std::string &key, const MaterialTable &materials,
                                 const std::string &name)
    {
      const auto it = materials.index_of.find(name);
      if (it == materials.index_of.end())
        deck.fail(key, "names of materials of the deck, not '" + name + "'");
      return it->second;
    }

    /// Where a wall is: the middle of its segment or facet, the centre of its cylinder.
    dem::Vector<2> middle_of(const dem::Wall<2> &wall)
    {
      const auto &s = std::get<dem::WallShape<2>::Segment>(wall.shape);
      return 0.5 * (s.a + s.b);
    }

    dem::Vector<3> middle_of(const dem::Wall<3> &wall)
    {
      if (const auto *f = std::get_if<dem::walls::ConvexFacet>(&wall.shape))
        {
          dem::Vector<3> c = dem::Vector<3>::Zero();
          for (int k = 0; k < f->n_vertices; ++k)
            c += f->vertices[k] / f->n_vertices;
          return c;
        }
      const auto &c = std::get<dem::walls::Cylinder>(wall.shape);
      return c.base_centre + 0.5 * c.height * c.axis;
    }

    /// Extent of the particles along unit t [m].
    template <int dim>
    double extent_along(const dem::Simulation<dim> &sim, const dem::Vector<dim> &t)
    {
      double lo = std::numeric_limits<double>::max(), hi = -lo;
      for (std::size_t i = 0; i < sim.particles.size(); ++i)
        {
          const double x = sim.particles.position[i].dot(t), r = sim.particles.radius[i];
          lo = std::min(lo, x - r);
          hi = std::max(hi, x + r);
        }
      return hi > lo ? hi - lo : 0.0;
    }

    /// The specimen's extent across unit normal n: a length (2D), an area (3D).
    double specimen_extent(const dem::Simulation<2> &sim, const dem::Vector<2> &n)
    {
      return extent_along(sim, dem::Vector<2>(-n[1], n[0]));
    }

    double specimen_extent(const dem::Simulation<3> &sim, const dem::Vector<3> &n)
    {
      const dem::Vector<3> t1 = n.unitOrthogonal(), t2 = n.cross(t1);
      return extent_along(sim, t1) * extent_along(sim, t2);
    }

    template <int dim>
    double distance_between(const dem::Simulation<dim> &sim, const std::vector<std::size_t> &w)
    {
      return (middle_of(sim.walls[w[0]]) - middle_of(sim.walls[w[1]])).norm();
    }

    /// Unit normal of wall w pointing to `towards`, and its area (3D) or length (2D).
    template <int dim>
    std::pair<dem::Vector<dim>, double> loaded_face(const dem::Wall<dim>   &wall,
                                                    const dem::Vector<dim> &towards);

    template <>
    std::pair<dem::Vector<2>, double> loaded_face(const dem::Wall<2> &wall, const dem::Vector<2> &towards)
    {
      const auto    &s = std::get<dem::WallShape<2>::Segment>(wall.shape);
      const auto     t = s.b - s.a;
      dem::Vector<2> n(-t[1], t[0]);
      n.normalize();
      if (n.dot(towards - middle_of(wall)) < 0)
        n = -n;
      return {n, t.norm()};
    }

    template <>
    std::pair<dem::Vector<3>, double> loaded_face(const dem::Wall<3> &wall, const dem::Vector<3> &towards)
    {
      const auto *f = std::get_if<dem::walls::ConvexFacet>(&wall.shape);
      if (!f)
        throw DeckError("wall '" + wall.name + "' is a cylinder: a servo acts on planar walls only");
      dem::Vector<3> area_vector = dem::Vector<3>::Zero();
      for (int k = 0; k < f->n_vertices; ++k)
        area_vector += 0.5 * f->vertices[k].cross(f->vertices[(k + 1) % f->n_vertices]);
      dem::Vector<3> n = f->unit_normal;
      if (n.dot(towards - middle_of(wall)) < 0)
        n = -n;
      return {n, std::abs(area_vector.dot(f->unit_normal))};
    }

    /// The coordinates of the points of a deletion polygon.
    std::string polygon_plane(const int dim) { return dim == 2 ? "x, y" : "x, z"; }

    /// A polygon entry: empty, or at least three points.
    std::vector<dem::Vector<2>> read_polygon(const Deck &deck, const std::string &key)
    {
      const auto points = deck.get_points<2>(key);
      if (!points.empty() && points.size() < 3)
        deck.fail(key, "at least three points 'x, y; x, y; x, y' around the polygon, or nothing");
      return points;
    }

    /// The stage's base motion entries, checked, into `s`.
    template <int dim>
    void read_base_motion(const Deck &deck, const WallNames &walls, Stage<dim> &s)
    {
      for (const auto &w : deck.get_names("base motion walls"))
        for (const auto i : walls_named(deck, "base motion walls", walls, w))
          s.base_motion_walls.push_back(i);
      const std::string file  = deck.get_path("base motion file");
      const auto        sweep = deck.get_numbers("base motion sweep");
      if (s.base_motion_walls.empty())
        {
          if (!file.empty() || !sweep.empty() || !deck.get("base motion column").empty() ||
              deck.get_double("base motion peak") != 0)
            deck.fail("base motion walls", "the walls that the base motion of 'base motion file' moves");
          return;
        }
      // A wall is driven by one thing at a time.
      for (const auto w : s.base_motion_walls)
        {
          const auto is_w = [w](const auto &entry) { return entry.first == w; };
          if (std::any_of(s.velocities.begin(), s.velocities.end(), is_w) ||
              std::any_of(s.servos.begin(), s.servos.end(), is_w) ||
              std::find(s.strain_rate_walls.begin(), s.strain_rate_walls.end(), w) !=
                  s.strain_rate_walls.end())
            deck.fail("base motion walls",
                      "walls that the stage's 'wall velocities', 'servos' and 'strain rate "
                      "walls' do not also drive");
        }
      if (file.empty() == sweep.empty())
        deck.fail("base motion file", "an acceleration record (CSV) or else a 'base motion sweep' for the "
                                      "base motion walls, one of the two");
      if (!sweep.empty() && (sweep.size() != 3 || !(sweep[0] > 0 && sweep[1] > 0 && sweep[2] > 0)))
        deck.fail("base motion sweep",
                  "'f0, f1, duration': two frequencies [Hz] and a duration [s], all > 0");
      if (!sweep.empty() && !(deck.get_double("base motion peak") > 0))
        deck.fail("base motion peak", "the amplitude of the sweep (> 0, in the base motion unit)");
      try
        {
          const std::string unit   = deck.get("base motion unit");
          const auto        record = sweep.empty()
                                         ? dem::read_acceleration_record(file, unit, deck.get("base motion column"))
                                         : dem::sine_sweep(sweep[0], sweep[1], sweep[2]);
          const double      peak   = deck.get_double("base motion peak") *
                              (unit == "g" ? dem::standard_gravity : 1.0);
          s.base_motion.emplace(record, peak,
                                deck.get("base motion baseline") == "none"
                                    ? dem::GroundMotion::Baseline::none
                                    : dem::GroundMotion::Baseline::linear);
        }
      catch (const std::exception &e)
        {
          deck.fail("base motion file", std::string("a readable acceleration record (") + e.what() + ")");
        }
      const auto direction = deck.get_vector<dim>("base motion direction");
      if (!(direction.norm() > 0))
        deck.fail("base motion direction", "a direction of non-zero length");
      s.base_motion_direction = direction.normalized();
    }
  } // namespace

  void declare_stage_sections(Deck &deck, const int dim, const std::vector<std::string> &stages)
  {
    const std::string vector_example = dim == 2 ? "'lid: 0, -0.01'" : "'lid: 0, 0, -0.01'";
    for (const auto &name : stages)
      {
        deck.enter("stage " + name);
        deck.declare("friction", "", named_values(Double(0, max_double)), "-",
                     "Friction coefficients set at the start of the stage, by material, as "
                     "'sand: 0.5; steel: 0' (the friction of a contact is the smaller of its two "
                     "bodies'). Materials not named keep theirs.");
        deck.declare("wall velocities", "", named_values(dealii::Patterns::List(Double(), dim, dim, ",")),
                     "m/s",
                     "Velocities set at the start of the stage, as " + vector_example +
                         "; a deck wall's name sets all the walls it made. Walls not named keep "
                         "their velocity, except those under servo in the stage before, which stop.");
        deck.declare("servos", "", named_values(Double(0, max_double)), "Pa",
                     "Walls held at a compressive stress by a PFC servo during the stage, as "
                     "'box top: 100e3; box right: 100e3'. Each wall moves along its own normal "
                     "(towards the particles); its stress is the load over its length (2D) or "
                     "area (3D). A deck wall's name puts a servo on each of its walls.");
        deck.declare("servo area", "specimen", Selection("specimen|wall"), "",
                     "What a servo wall's load is divided by: specimen, the extent of the "
                     "particles across the wall's normal (the distance between the side walls of a "
                     "box, as PFC's biaxial test uses; in 3D the product of the two extents), "
                     "updated every step; wall, the wall's own length (2D) or area (3D).");
        declare_servo_entries(deck, "1");
        deck.declare("strain rate walls", "", Anything(), "",
                     "Walls moved along their normals (towards the particles) so that the "
                     "specimen shortens between them at the strain rate: each moves at "
                     "rate x L / (number of these walls), L the specimen's extent along the "
                     "wall's normal (two opposite platens: a logarithmic strain rate).");
        deck.declare("strain rate", "0", Double(-max_double, max_double), "1/s",
                     "Strain rate of the strain rate walls (compression positive).");
        deck.declare("gravity", "", Anything(), "m/s^2",
                     "Gravity from the start of the stage; empty: unchanged.");
        deck.declare("local damping", "", Anything(), "-",
                     "Local damping coefficient from the start of the stage; empty: unchanged.");
        const std::string plane = polygon_plane(dim) + (dim == 2 ? "" : " (extruded along y)");
        deck.declare("delete outside", "", points_pattern(2, 0, 100000), "m",
                     "Delete the particles whose centres lie outside this polygon at the start of the "
                     "stage (PFC's ball delete: an assembly cut to the profile of a slope or a dam), as "
                     "points '" +
                         plane + "; ...' in order around it; empty: none.");
        deck.declare("delete inside", "", points_pattern(2, 0, 100000), "m",
                     "Delete the particles whose centres lie inside this polygon at the start of the "
                     "stage (a tunnel dug out), points as for 'delete outside'; empty: none.");
        deck.declare("base motion walls", "", Anything(), "",
                     "Walls shaken together by the base motion of 'base motion file' from the start "
                     "of the stage, like a shaking table (a deck wall's name moves all the walls it "
                     "made); empty: none. The stage ends with the record unless it has an end "
                     "condition of its own.");
        deck.declare("base motion file", "", Anything(), "",
                     "Acceleration record of the base motion: a CSV file, relative to the deck's "
                     "folder, of time [s] and acceleration (lines starting with '#' are comments, "
                     "a header line names the columns); e.g. the El Centro 1940 NS record, "
                     "studies/data/ground_motions/elcentro_1940_ns.csv.");
        deck.declare("base motion sweep", "", Anything(), "Hz, Hz, s",
                     "Instead of a file: a sine sweep 'f0, f1, duration', of the amplitude 'base motion "
                     "peak', its frequency growing linearly from f0 to f1 (f0 = f1: a harmonic input), "
                     "for a resonance test or a transfer function; empty: the file.");
        deck.declare("base motion column", "", Anything(), "",
                     "Header name of the acceleration column; empty: the second column.");
        deck.declare("base motion unit", "g", Selection("g|m/s^2"), "",
                     "Unit of the record's accelerations (g = 9.80665 m/s^2).");
        deck.declare("base motion peak", "0", Double(0, max_double), "record unit",
                     "The record is scaled so that its largest |acceleration| is this (in the "
                     "record's unit); 0: as recorded.");
        deck.declare("base motion direction", dim == 2 ? "1, 0" : "1, 0, 0", vector_pattern(dim), "-",
                     "Direction of the base motion (normalised): horizontal, vertical or between.");
        deck.declare("base motion baseline", "linear", Selection("linear|none"), "",
                     "linear: the acceleration less a baseline linear in time, fitted so that the "
                     "base ends the record at rest where it started (docs/decks.md); none: the "
                     "record as it is (the base may end moving).");
        deck.declare("duration", "0", Double(0, max_double), "s",
                     "End condition: simulated time of the stage; 0: not used.");
        deck.declare("maximum steps", "0", Integer(0), "-",
                     "End condition: steps of the stage; 0: not used.");
        deck.declare("target unbalanced ratio", "0", Double(0, max_double), "-",
                     "End condition: the mean unbalanced-force ratio is below this and every "
                     "servo of the stage holds its stress within the servo tolerance; 0: not used.");
        deck.declare("servo tolerance", "0.01", Double(0, max_double), "-",
                     "Relative servo error allowed by the unbalanced-ratio end condition.");
        deck.declare("wall displacement", "", named_values(Double(0, max_double)), "m",
                     "End condition: a wall has travelled this far since the start of the stage, "
                     "as 'lower box bottom: 6e-3'.");
        deck.declare("strain walls", "", Anything(), "",
                     "Two walls whose centres' distance L gives the strain 1 - L/L0 of the end "
                     "condition 'strain' (L0 at the start of the stage).");
        deck.declare("strain", "0", Double(-1, 1), "-",
                     "End condition: strain 1 - L/L0 between the strain walls (compression "
                     "positive); 0: not used.");
        deck.declare("install bonds", "false", dealii::Patterns::Bool(), "",
                     "Bond the particles at the start of the stage (PFC's contact method bond): "
                     "every pair closer than 'bond gap ratio' of the smaller radius, of the "
                     "'bond materials' and inside the 'bond region', gets a bond of 'bond model' "
                     "with the bond entries below; a pair that has an intact bond keeps it.");
        deck.declare("bond materials", "", Anything(), "",
                     "Materials of the particles to bond (both of a pair), comma-separated; "
                     "empty: all.");
        deck.declare("bond region", "", Anything(), "",
                     "Name of a region section: only pairs with both centres inside it are "
                     "bonded; empty: anywhere.");
        deck.declare("bond seed", "1", Integer(0), "-",
                     "Random seed of the bond strengths drawn from their deviations.");
        declare_bond_entries(deck);
        deck.leave();
      }
  }

  template <int dim>
  std::vector<Stage<dim>> read_stages(Deck &deck, const std::vector<std::string> &names,
                                      const MaterialTable &materials, const WallNames &walls,
                                      const std::vector<dem::MeasurementRegion<dim>> &regions)
  {
    std::vector<Stage<dim>> stages;
    for (const auto &name : names)
      {
        deck.enter("stage " + name);
        Stage<dim> s;
        s.name = name;
        for (const auto &[m, value] : read_named_values(deck, "friction"))
          s.friction.emplace_back(material_named(deck, "friction", materials, m),
                                  to_number(deck, "friction", value));
        for (const auto &[w, value] : read_named_values(deck, "wall velocities"))
          for (const auto i : walls_named(deck, "wall velocities", walls, w))
            s.velocities.emplace_back(i, to_vector<dim>(deck, "wall velocities", value));
        for (const auto &[w, value] : read_named_values(deck, "servos"))
          for (const auto i : walls_named(deck, "servos", walls, w))
            s.servos.emplace_back(i, to_number(deck, "servos", value));
        s.servo_area_from_specimen = deck.get("servo area") == "specimen";
        s.servo_gain               = deck.get_double("servo gain factor");
        s.servo_integral_steps     = deck.get_double("servo integral steps");
        s.servo_max_velocity       = deck.get_double("servo maximum velocity");
        for (const auto &w : deck.get_names("strain rate walls"))
          for (const auto i : walls_named(deck, "strain rate walls", walls, w))
            s.strain_rate_walls.push_back(i);
        s.strain_rate = deck.get_double("strain rate");
        if (s.strain_rate != 0 && s.strain_rate_walls.empty())
          deck.fail("strain rate walls", "the walls that the strain rate drives");
        if (!deck.get("gravity").empty())
          s.gravity = deck.get_vector<dim>("gravity");
        if (!deck.get("local damping").empty())
          {
            const auto v = deck.get_numbers("local damping");
            if (v.size() != 1 || v[0] < 0 || v[0] >= 1)
              deck.fail("local damping", "one coefficient in [0, 1), or nothing");
            s.local_damping = v[0];
          }
        s.delete_outside = read_polygon(deck, "delete outside");
        s.delete_inside  = read_polygon(deck, "delete inside");
        read_base_motion(deck, walls, s);
        s.duration        = deck.get_double("duration");
        s.steps           = static_cast<std::size_t>(deck.get_integer("maximum steps"));
        s.target_ratio    = deck.get_double("target unbalanced ratio");
        s.servo_tolerance = deck.get_double("servo tolerance");
        for (const auto &[w, value] : read_named_values(deck, "wall displacement"))
          for (const auto i : walls_named(deck, "wall displacement", walls, w))
            s.displacements.emplace_back(i, to_number(deck, "wall displacement", value));
        s.strain = deck.get_double("strain");
        for (const auto &w : deck.get_names("strain walls"))
          {
            const auto &i = walls_named(deck, "strain walls", walls, w);
            if (i.size() != 1)
              deck.fail("strain walls",
                        "names of single walls ('" + w + "' makes " + std::to_string(i.size()) + ")");
            s.strain_walls.push_back(i[0]);
          }
        if (s.strain != 0 && s.strain_walls.size() != 2)
          deck.fail("strain walls", "the names of two walls, for the strain end condition");
        if (deck.get_bool("install bonds"))
          {
            s.bonds = read_bond_entries(deck, static_cast<std::uint64_t>(deck.get_integer("bond seed")));
            for (const auto &m : deck.get_names("bond materials"))
              s.bond_materials.push_back(material_named(deck, "bond materials", materials, m));
            s.bond_region = deck.get("bond region");
            if (!s.bond_region.empty())
              {
                const auto it = std::find_if(regions.begin(), regions.end(),
                                             [&](const auto &r) { return r.name() == s.bond_region; });
                if (it == regions.end())
                  deck.fail("bond region", "the name of a region of the deck (" +
                                               known_names(regions, [](const auto &r) { return r.name(); }) +
                                               "), not '" + s.bond_region + "'");
                s.bond_region_centre = it->centre();
                s.bond_region_radius = it->radius();
              }
          }
        const bool ends = s.duration > 0 || s.steps > 0 || s.target_ratio > 0 || !s.displacements.empty() ||
                          s.strain != 0;
        if (!ends && s.base_motion) // the stage lasts as long as the record
          s.duration = s.base_motion->end_time() - s.base_motion->start_time();
        else if (!ends)
          deck.fail("duration", "an end condition for the stage: a duration, a maximum number of "
                                "steps, a target unbalanced ratio, a wall displacement, a strain or "
                                "a base motion");
        deck.leave();
        stages.push_back(std::move(s));
      }
    return stages;
  }

  template <int dim>
  void StageControl<dim>::begin(dem::Simulation<dim> &sim, const Stage<dim> &stage)
  {
    // Walls driven before (servo or strain rate) and not under servo now stop.
    for (const auto w : driven_walls_)
      {
        const bool kept = std::any_of(stage.servos.begin(), stage.servos.end(),
                                      [w](const auto &s) { return s.first == w; });
        if (!kept)
          sim.walls[w].velocity.setZero();
      }
    stage_ = &stage;
    if (!stage.friction.empty())
      {
        for (const auto &[m, mu] : stage.friction)
          sim.materials[m].friction = mu;
        sim.update_materials();
      }
    for (const auto &[w, v] : stage.velocities)
      sim.walls[w].velocity = v;
    delete_particles(sim);
    if (stage.gravity || stage.local_damping)
      {
        auto settings = sim.settings();
        if (stage.gravity)
          settings.gravity = *stage.gravity;
        if (stage.local_damping)
          settings.local_damping = *stage.local_damping;
        sim.set_settings(settings);
      }

    // Servos: each wall along its normal towards the particles' centroid.
    dem::Vector<dim> centroid = dem::Vector<dim>::Zero();
    for (const auto &x : sim.particles.position)
      centroid += x;
    if (!sim.particles.position.empty())
      centroid /= static_cast<double>(sim.particles.size());
    servos_.clear();
    servo_walls_.clear();
    driven_walls_.clear();
    for (const auto &[w, stress] : stage.servos)
      {
        const auto [normal, area] = loaded_face(sim.walls[w], centroid);
        typename dem::ServoController<dim>::AreaFunction loaded;
        if (stage.servo_area_from_specimen)
          loaded = [n = normal](const dem::Simulation<dim> &s) { return specimen_extent(s, n); };
        else
          loaded = [a = area](const dem::Simulation<dim> &) { return a; };
        servos_.emplace_back(std::vector<std::size_t>{w}, normal, std::move(loaded), stress,
                             stage.servo_max_velocity, stage.servo_gain);
        servos_.back().set_integral_steps(stage.servo_integral_steps);
        servo_walls_.push_back(w);
        driven_walls_.push_back(w);
      }
    strain_rates_.clear();
    for (const auto w : stage.strain_rate_walls)
      {
        const auto normal = loaded_face(sim.walls[w], centroid).first;
        strain_rates_.emplace_back(
            std::vector<std::size_t>{w}, normal,
            [n = normal](const dem::Simulation<dim> &s) { return extent_along(s, n); }, stage.strain_rate,
            1.0 / static_cast<double>(stage.strain_rate_walls.size()));
        driven_walls_.push_back(w);
      }

    bonds_installed_ = 0;
    if (stage.bonds)
      {
        dem::BondSelection<dim> selection;
        selection.gap_ratio    = stage.bonds->gap_ratio;
        const auto  &materials = stage.bond_materials;
        const auto   centre    = stage.bond_region_centre;
        const double radius    = stage.bond_region_radius;
        const bool   anywhere  = stage.bond_region.empty();
        selection.filter       = [materials, centre, radius, anywhere](const dem::ParticleStore<dim> &p,
                                                                 const std::size_t              i) {
          const bool material = materials.empty() || std::find(materials.begin(), materials.end(),
                                                                     p.material[i]) != materials.end();
          return material && (anywhere || (p.position[i] - centre).norm() <= radius);
        };
        bonds_installed_ = stage.bonds->model == "parallel"
                               ? sim.install_parallel_bonds(stage.bonds->parallel, selection)
                               : sim.install_contact_bonds(stage.bonds->contact, selection);
      }

    start_time_ = sim.time();
    start_step_ = sim.n_steps();
    driven_walls_.insert(driven_walls_.end(), stage.base_motion_walls.begin(), stage.base_motion_walls.end());
    drive_base(sim);
    start_displacement_.clear();
    for (const auto &w : sim.walls)
      start_displacement_.push_back(w.displacement);
    if (stage.strain_walls.size() == 2)
      start_length_ = distance_between(sim, stage.strain_walls);
    settle_share_ = SettleShare();
  }

  template <int dim>
  void StageControl<dim>::update(dem::Simulation<dim> &sim)
  {
    for (auto &servo : servos_)
      servo.update(sim);
    for (auto &rate : strain_rates_)
      rate.update(sim);
    drive_base(sim);
  }

  template <int dim>
  void StageControl<dim>::delete_particles(dem::Simulation<dim> &sim)
  {
    particles_deleted_ = 0;
    mass_deleted_      = 0;
    const auto &out = stage_->delete_outside, &in = stage_->delete_inside;
    if (out.empty() && in.empty())
      return;
    std::vector<std::size_t> doomed;
    const std::string        where = "stage '" + stage_->name + "', 'delete outside' and 'delete inside': ";
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      {
        const dem::Vector<2> x(sim.particles.position[i][0], sim.particles.position[i][dim - 1]);
        if ((!out.empty() && !dem::inside_polygon(out, x)) || (!in.empty() && dem::inside_polygon(in, x)))
          {
            if (sim.particles.in_clump(i))
              throw DeckError(where + "particle id " + std::to_string(sim.particles.id[i]) +
                              " is a pebble of a clump (clumps are not deleted)");
            doomed.push_back(i);
          }
      }
    if (!doomed.empty() && doomed.size() == sim.particles.size())
      throw DeckError(where + "the polygons delete all " + std::to_string(doomed.size()) +
                      " particles (their points are " + polygon_plane(dim) + ")");
    mass_deleted_      = sim.remove_particles(doomed);
    particles_deleted_ = doomed.size();
  }

  template <int dim>
  void StageControl<dim>::drive_base(dem::Simulation<dim> &sim) const
  {
    if (!stage_->base_motion)
      return;
    // The walls move from t to t + dt at the velocity of t + dt / 2 (central
    // difference): their displacement is the record's by the midpoint rule,
    // and the change of velocity over a step is the record's acceleration
    // averaged over the step.
    const dem::GroundMotion &motion = *stage_->base_motion;
    const double             t      = motion.start_time() + sim.time() - start_time_ + 0.5 * sim.time_step();
    const dem::Vector<dim>   v      = motion.velocity(t) * stage_->base_motion_direction;
    for (const auto w : stage_->base_motion_walls)
      sim.walls[w].velocity = v;
  }

  template <int dim>
  double StageControl<dim>::servo_error() const
  {
    double e = 0;
    for (const auto &s : servos_)
      e = std::max(e, s.relative_error());
    return e;
  }

  template <int dim>
  std::string StageControl<dim>::finished(const dem::Simulation<dim> &sim) const
  {
    const Stage<dim> &s = *stage_;
    if (s.duration > 0 && sim.time() - start_time_ >= s.duration * (1 - 1e-12))
      return "reached the stage duration";
    if (s.steps > 0 && sim.n_steps() - start_step_ >= s.steps)
      return "reached the maximum number of steps";
    if (s.target_ratio > 0 && sim.n_steps() > start_step_ && sim.unbalanced_ratio() < s.target_ratio &&
        servo_error() <= s.servo_tolerance)
      return "reached the target unbalanced ratio";
    for (const auto &[w, distance] : s.displacements)
      if ((sim.walls[w].displacement - start_displacement_[w]).norm() >= distance)
        return "wall '" + sim.walls[w].name + "' travelled the stage's displacement";
    if (s.strain != 0 && start_length_ > 0)
      {
        const double strain = 1 - distance_between(sim, s.strain_walls) / start_length_;
        if ((s.strain > 0 && strain >= s.strain) || (s.strain < 0 && strain <= s.strain))
          return "reached the stage's strain";
      }
    return {};
  }

  template <int dim>
  double StageControl<dim>::share(const dem::Simulation<dim> &sim)
  {
    // The stage ends at the first of its conditions: the nearest is its share.
    const Stage<dim> &s     = *stage_;
    double            share = -1;
    if (s.duration > 0)
      share = std::max(share, (sim.time() - start_time_) / s.duration);
    if (s.steps > 0)
      share = std::max(share, static_cast<double>(sim.n_steps() - start_step_) / s.steps);
    if (s.target_ratio > 0)
      share = std::max(share, settle_share_(sim.unbalanced_ratio(), s.target_ratio, servo_error(),
                                            servos_.empty() ? 1 : s.servo_tolerance));
    for (const auto &[w, distance] : s.displacements)
      share = std::max(share, (sim.walls[w].displacement - start_displacement_[w]).norm() / distance);
    if (s.strain != 0 && start_length_ > 0)
      share = std::max(share, (1 - distance_between(sim, s.strain_walls) / start_length_) / s.strain);
    return share;
  }

  template std::vector<Stage<2>> read_stages<2>(Deck &, const std::vector<std::string> &,
                                                const MaterialTable &, const WallNames &,
                                                const std::vector<dem::MeasurementRegion<2>> &);
  template std::vector<Stage<3>> read_stages<3>(Deck &, const std::vector<std::string> &,
                                                const MaterialTable &, const WallNames &,
                                                const std::vector<dem::MeasurementRegion<3>> &);
  template class StageControl<2>;
  template class StageControl<3>;
} // namespace studies
