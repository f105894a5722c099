// Checkpoints of a Simulation: the whole state in one binary file.
#include <dem/io/atomic_file.h>
#include <dem/simulation.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>

namespace dem
{
  namespace
  {
    constexpr char magic[8] = {'D', 'E', 'M', 'F', 'E', 'M', 'C', 'K'};
    /// 2: the walls' radial motion; 3: bonds, breakage events and the bond
    /// energies, the contacts' bonded flags; 4: the contact bonds' stiffness
    /// in compression; 5: rigid clumps and the particles' clump indices;
    /// 6: whether the energy account is kept, the breakage events' bond axis
    /// and radius; 7: whether the pair forces are recorded, no per-pair
    /// moments and no transposed pair list (the force kernel sums into the
    /// particles); 8: the particles' shares in a coupled model and the
    /// external work; 9: the walls' sums of normal dashpot coefficients.
    /// Older versions are still read.
    constexpr std::uint32_t version = 9;

    /// A breakage event of versions 3 to 5, without the bond's axis and radius.
    template <int dim>
    struct BreakageEventBeforeGlyphs
    {
      double        time = 0;
      Vector<dim>   position;
      BreakageMode  mode = BreakageMode::none;
      BondKind      kind = BondKind::parallel;
      std::uint64_t id_i = 0, id_j = 0, bond = 0;
    };

    /// The energy account as versions 3 to 8 store it (the external work of
    /// version 8 is stored at the end).
    struct StoredEnergyAccount
    {
      double kinetic, strain, slip, dashpot, damping, body_work, wall_work, bond_strain, bond_breakage;
    };

    /// The energy account of versions 1 and 2, before the bond energies.
    struct EnergyAccountBeforeBonds
    {
      double kinetic, strain, slip, dashpot, damping, body_work, wall_work;
    };

    /// The arrays of a bond list, in the order they are written.
    template <typename Bonds, typename F>
    void for_each_bond_array(Bonds &b, F &&f)
    {
      f(b.particle_i);
      f(b.particle_j);
      f(b.id_i);
      f(b.id_j);
      f(b.kind);
      f(b.state);
      f(b.mode);
      f(b.radius);
      f(b.normal_stiffness);
      f(b.shear_stiffness);
      f(b.tensile_strength);
      f(b.shear_strength);
      f(b.friction_tangent);
      f(b.moment_factor);
      f(b.reference_overlap);
      f(b.normal_force);
      f(b.shear_force);
      f(b.bending_moment);
      f(b.twisting_moment);
      f(b.force);
      f(b.moment_i);
      f(b.moment_j);
      f(b.particle_start);
      f(b.particle_entries);
    }

    /// The arrays of a clump store, in the order they are written.
    template <typename Clumps, typename F>
    void for_each_clump_array(Clumps &c, F &&f)
    {
      f(c.position);
      f(c.velocity);
      f(c.orientation);
      f(c.half_orientation);
      f(c.spin);
      f(c.angular_momentum);
      f(c.force);
      f(c.moment);
      f(c.mass);
      f(c.inverse_mass);
      f(c.principal_inertia);
      f(c.fixity);
      f(c.id);
      f(c.pebble_start);
      f(c.pebble_offset);
      f(c.pebble_id);
      f(c.pebble_index);
    }

    /// Plain values and fixed-size Eigen objects, as their bytes.
    class Writer
    {
    public:
      template <typename T>
      void value(const T &v)
      {
        static_assert(std::is_standard_layout_v<T>, "bytes of a plain value");
        out_.write(reinterpret_cast<const char *>(&v), sizeof(T));
      }
      template <typename T>
      void vector(const std::vector<T> &v)
      {
        value<std::uint64_t>(v.size());
        if (!v.empty())
          out_.write(reinterpret_cast<const char *>(v.data()), sizeof(T) * v.size());
      }
      void text(const std::string &s)
      {
        value<std::uint64_t>(s.size());
        out_.write(s.data(), static_cast<std::streamsize>(s.size()));
      }
      std::string str() const { return out_.str(); }

    private:
      std::ostringstream out_;
    };

    class Reader
    {
    public:
      Reader(const std::string &bytes, std::string file) : in_(bytes), file_(std::move(file)) {}

      template <typename T>
      void value(T &v)
      {
        in_.read(reinterpret_cast<char *>(&v), sizeof(T));
        check();
      }
      template <typename T>
      T value()
      {
        T v;
        value(v);
        return v;
      }
      template <typename T>
      void vector(std::vector<T> &v)
      {
        const auto n = value<std::uint64_t>();
        if (n > (1ull << 40))
          fail("a vector of absurd length");
        v.resize(n);
        if (n)
          in_.read(reinterpret_cast<char *>(v.data()), static_cast<std::streamsize>(sizeof(T) * n));
        check();
      }
      std::string text()
      {
        const auto n = value<std::uint64_t>();
        if (n > (1ull << 20))
          fail("a name of absurd length");
        std::string s(n, '\0');
        in_.read(s.data(), static_cast<std::streamsize>(n));
        check();
        return s;
      }
      [[noreturn]] void fail(const std::string &what) const
      {
        throw std::runtime_error("checkpoint " + file_ + ": " + what);
      }

    private:
      void check()
      {
        if (!in_)
          fail("the file ends early (truncated or not a checkpoint)");
      }
      std::istringstream in_;
      std::string        file_;
    };

    template <int dim>
    void write_shape(Writer &w, const typename Wall<dim>::Shape &shape)
    {
      w.value<std::uint32_t>(static_cast<std::uint32_t>(shape.index()));
      std::visit([&](const auto &s) { w.value(s); }, shape);
    }

    template <std::size_t k, typename Variant>
    void read_alternative(Reader &r, const std::uint32_t index, Variant &shape)
    {
      if constexpr (k < std::variant_size_v<Variant>)
        {
          if (index == k)
            {
              std::variant_alternative_t<k, Variant> s;
              r.value(s);
              shape = s;
            }
          else
            read_alternative<k + 1>(r, index, shape);
        }
      else
        r.fail("an unknown wall shape");
    }
  } // namespace

  template <int dim>
  void Simulation<dim>::save_checkpoint(const std::string &file) const
  {
    Writer w;
    w.value(magic);
    w.value(version);
    w.value<std::int32_t>(dim);

    const auto &s = settings_;
    w.text(s.contact_law);
    w.value(s.gravity);
    w.value(s.local_damping);
    w.value(s.viscous_damping);
    w.value(s.time_step);
    w.value(s.time_step_safety);
    w.value(s.skin);
    w.value(s.reorder_interval);
    w.value(s.max_overlap_ratio);
    w.value(s.check_domain);
    w.value(s.domain_lower);
    w.value(s.domain_upper);
    w.value(s.track_energies);
    w.value(s.record_pair_forces);

    w.value<std::uint64_t>(materials.size());
    for (const auto &m : materials)
      {
        w.text(m.name);
        w.value(m.density);
        w.value(m.friction);
        w.value<std::uint64_t>(m.contact.values().size());
        for (const auto &[name, v] : m.contact.values())
          {
            w.text(name);
            w.value(v);
          }
      }

    w.value<std::uint64_t>(walls.size());
    for (const auto &wall : walls)
      {
        w.text(wall.name);
        write_shape<dim>(w, wall.shape);
        w.value(wall.centre);
        w.value(wall.material);
        w.value(wall.velocity);
        w.value(wall.spin);
        w.value(wall.force);
        w.value(wall.moment);
        w.value(wall.normal_stiffness);
        w.value<std::uint64_t>(wall.n_contacts);
        w.value(wall.displacement);
        w.value(wall.groups);
        w.value(wall.radial_velocity);
        w.value(wall.radial_load);
        w.value(wall.normal_damping);
      }

    const auto &p = particles;
    w.vector(p.position);
    w.vector(p.velocity);
    w.vector(p.spin);
    w.vector(p.force);
    w.vector(p.moment);
    w.vector(p.radius);
    w.vector(p.mass);
    w.vector(p.inverse_mass);
    w.vector(p.inertia);
    w.vector(p.inverse_inertia);
    w.vector(p.material);
    w.vector(p.fixity);
    w.vector(p.groups);
    w.vector(p.id);

    const auto &c = contacts_;
    w.vector(c.pairs.row_start);
    w.vector(c.pairs.row_of);
    w.vector(c.pairs.column);
    w.vector(c.shear_force);
    w.vector(c.touching);
    w.vector(c.rolling_moment);
    w.vector(c.force);
    w.value<std::uint64_t>(c.n_indexed);
    const auto &wc = wall_contacts_;
    w.vector(wc.particle);
    w.vector(wc.wall);
    w.vector(wc.shear_force);
    w.vector(wc.touching);
    w.vector(wc.rolling_moment);
    w.vector(wc.force);
    w.vector(wc.contact_point);
    w.vector(wc.normal_stiffness);

    w.value(time_);
    w.value(dt_);
    w.value(critical_dt_);
    w.value(skin_);
    w.value<std::uint64_t>(n_steps_);
    w.value<std::uint64_t>(n_rebuilds_);
    w.value<std::uint64_t>(n_touching_);
    w.value(rebuild_requested_);
    w.value(initialized_);
    w.value(particle_travel_);
    w.value(wall_travel_);
    w.value(max_speed_);
    w.value(unbalanced_ratio_);
    w.value(mean_contact_force_);
    w.value(strain_energy_);
    {
      const EnergyAccount      &a = accumulated_;
      const StoredEnergyAccount stored{a.kinetic,   a.strain,    a.slip,        a.dashpot,      a.damping,
                                       a.body_work, a.wall_work, a.bond_strain, a.bond_breakage};
      w.value(stored);
    }

    w.vector(c.bonded);
    for_each_bond_array(bonds_, [&](const auto &v) { w.vector(v); });
    w.vector(bonds_.compression_stiffness);
    w.vector(breakage_events_);
    w.value<std::uint64_t>(n_broken_tension_);
    w.value<std::uint64_t>(n_broken_shear_);
    w.value(bond_strain_energy_);
    w.vector(p.clump);
    for_each_clump_array(clumps, [&](const auto &v) { w.vector(v); });
    w.vector(p.share);
    w.value(accumulated_.external_work);
    w.value(magic); // the end
    io::write_file_atomically(file, w.str());
  }

  template <int dim>
  void Simulation<dim>::restore_checkpoint(const std::string &file)
  {
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw std::runtime_error("checkpoint " + file + ": cannot be opened");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    Reader r(bytes.str(), file);

    char head[8];
    r.value(head);
    if (std::memcmp(head, magic, sizeof magic) != 0)
      r.fail("not a demfem checkpoint");
    const auto file_version = r.value<std::uint32_t>();
    if (file_version < 1 || file_version > version)
      r.fail("written by another version of the checkpoint format (version " + std::to_string(file_version) +
             "; this build reads versions 1 to " + std::to_string(version) + ")");
    if (r.value<std::int32_t>() != dim)
      r.fail("a model of another dimension");

    SimulationSettings<dim> s;
    s.contact_law = r.text();
    r.value(s.gravity);
    r.value(s.local_damping);
    r.value(s.viscous_damping);
    r.value(s.time_step);
    r.value(s.time_step_safety);
    r.value(s.skin);
    r.value(s.reorder_interval);
    r.value(s.max_overlap_ratio);
    r.value(s.check_domain);
    r.value(s.domain_lower);
    r.value(s.domain_upper);
    if (file_version >= 6)
      r.value(s.track_energies);
    if (file_version >= 7)
      r.value(s.record_pair_forces);

    std::vector<Material> mats(r.value<std::uint64_t>());
    for (auto &m : mats)
      {
        m.name = r.text();
        r.value(m.density);
        r.value(m.friction);
        const auto n = r.value<std::uint64_t>();
        for (std::uint64_t k = 0; k < n; ++k)
          {
            const std::string name = r.text();
            m.contact.set(name, r.value<double>());
          }
      }

    std::vector<Wall<dim>> ws;
    const auto             n_walls = r.value<std::uint64_t>();
    for (std::uint64_t k = 0; k < n_walls; ++k)
      {
        const std::string         name  = r.text();
        const auto                index = r.value<std::uint32_t>();
        typename Wall<dim>::Shape shape;
        read_alternative<0>(r, index, shape);
        const auto centre = r.value<Vector<dim>>();
        const auto mat    = r.value<std::uint16_t>();
        Wall<dim>  wall(name, shape, centre, mat);
        r.value(wall.velocity);
        r.value(wall.spin);
        r.value(wall.force);
        r.value(wall.moment);
        r.value(wall.normal_stiffness);
        wall.n_contacts = r.value<std::uint64_t>();
        r.value(wall.displacement);
        r.value(wall.groups);
        if (file_version >= 2)
          {
            r.value(wall.radial_velocity);
            r.value(wall.radial_load);
          }
        if (file_version >= 9)
          r.value(wall.normal_damping);
        ws.push_back(std::move(wall));
      }

    ParticleStore<dim> p;
    r.vector(p.position);
    r.vector(p.velocity);
    r.vector(p.spin);
    r.vector(p.force);
    r.vector(p.moment);
    r.vector(p.radius);
    r.vector(p.mass);
    r.vector(p.inverse_mass);
    r.vector(p.inertia);
    r.vector(p.inverse_inertia);
    r.vector(p.material);
    r.vector(p.fixity);
    r.vector(p.groups);
    r.vector(p.id);

    ContactList<dim> c;
    r.vector(c.pairs.row_start);
    r.vector(c.pairs.row_of);
    r.vector(c.pairs.column);
    r.vector(c.shear_force);
    r.vector(c.touching);
    r.vector(c.rolling_moment);
    r.vector(c.force);
    if (file_version >= 7)
      c.n_indexed = r.value<std::uint64_t>();
    else
      {
        // The per-pair moments and the transposed list of older versions;
        // the list was built for column_start.size() - 1 particles (none if
        // empty).
        std::vector<Rotation<dim>> moment_i, moment_j;
        std::vector<std::uint32_t> column_start, column_pairs;
        r.vector(moment_i);
        r.vector(moment_j);
        r.vector(column_start);
        r.vector(column_pairs);
        c.n_indexed = column_start.empty() ? ContactList<dim>::unindexed : column_start.size() - 1;
      }
    if (s.record_pair_forces && c.force.size() != c.pairs.n_pairs())
      r.fail("the contact arrays differ in length");
    c.record_forces = s.record_pair_forces;
    if (!c.record_forces)
      c.force.clear();
    c.make_blocks();
    WallContactList<dim> wc;
    r.vector(wc.particle);
    r.vector(wc.wall);
    r.vector(wc.shear_force);
    r.vector(wc.touching);
    r.vector(wc.rolling_moment);
    r.vector(wc.force);
    r.vector(wc.contact_point);
    r.vector(wc.normal_stiffness);
    {
      const std::size_t n_wc = wc.particle.size();
      if (wc.wall.size() != n_wc || wc.shear_force.size() != n_wc || wc.touching.size() != n_wc ||
          wc.force.size() != n_wc || wc.contact_point.size() != n_wc || wc.normal_stiffness.size() != n_wc ||
          (!wc.rolling_moment.empty() && wc.rolling_moment.size() != n_wc))
        r.fail("the wall contact arrays differ in length");
      for (std::size_t k = 0; k < n_wc; ++k)
        if (wc.particle[k] >= p.position.size() || wc.wall[k] >= ws.size() ||
            (k > 0 &&
             contact_key(wc.particle[k - 1], wc.wall[k - 1]) >= contact_key(wc.particle[k], wc.wall[k])))
          r.fail("the wall contacts are not sorted by particle and wall, or name a particle or "
                 "a wall that does not exist");
      wc.index_blocks(c.block_start);
    }

    double time, dt, critical_dt, skin, particle_travel, wall_travel, max_speed, ratio, mean_force, strain;
    std::uint64_t n_steps, n_rebuilds, n_touching;
    bool          rebuild_requested, initialized;
    EnergyAccount accumulated;
    r.value(time);
    r.value(dt);
    r.value(critical_dt);
    r.value(skin);
    r.value(n_steps);
    r.value(n_rebuilds);
    r.value(n_touching);
    r.value(rebuild_requested);
    r.value(initialized);
    r.value(particle_travel);
    r.value(wall_travel);
    r.value(max_speed);
    r.value(ratio);
    r.value(mean_force);
    r.value(strain);
    BondList<dim>                   bonds;
    std::vector<BreakageEvent<dim>> events;
    std::uint64_t                   n_tension = 0, n_shear = 0;
    double                          bond_strain = 0;
    if (file_version < 3)
      {
        EnergyAccountBeforeBonds old;
        r.value(old);
        accumulated           = EnergyAccount{};
        accumulated.kinetic   = old.kinetic;
        accumulated.strain    = old.strain;
        accumulated.slip      = old.slip;
        accumulated.dashpot   = old.dashpot;
        accumulated.damping   = old.damping;
        accumulated.body_work = old.body_work;
        accumulated.wall_work = old.wall_work;
        c.bonded.assign(c.pairs.n_pairs(), 0);
      }
    else
      {
        StoredEnergyAccount stored;
        r.value(stored);
        accumulated = EnergyAccount{stored.kinetic,   stored.strain,      stored.slip,
                                    stored.dashpot,   stored.damping,     stored.body_work,
                                    stored.wall_work, stored.bond_strain, stored.bond_breakage};
        r.vector(c.bonded);
        for_each_bond_array(bonds, [&](auto &v) { r.vector(v); });
        if (file_version >= 4)
          r.vector(bonds.compression_stiffness);
        else
          bonds.compression_stiffness = bonds.normal_stiffness;
        if (file_version >= 6)
          r.vector(events);
        else
          {
            // Older events: the axis and radius of the crack from the bond
            // list (the axis where the two particles are now).
            std::vector<BreakageEventBeforeGlyphs<dim>> old;
            r.vector(old);
            for (const auto &o : old)
              {
                BreakageEvent<dim> e;
                e.time     = o.time;
                e.position = o.position;
                e.mode     = o.mode;
                e.kind     = o.kind;
                e.id_i     = o.id_i;
                e.id_j     = o.id_j;
                e.bond     = o.bond;
                if (o.bond < bonds.size() && bonds.particle_j[o.bond] < p.position.size())
                  {
                    const std::uint32_t i = bonds.particle_i[o.bond], j = bonds.particle_j[o.bond];
                    const Vector<dim>   d    = p.position[j] - p.position[i];
                    const double        dist = d.norm();
                    if (dist > 0)
                      e.normal = d / dist;
                    e.radius = crack_radius(e.kind, bonds.radius[o.bond], p.radius[i], p.radius[j]);
                  }
                events.push_back(e);
              }
          }
        r.value(n_tension);
        r.value(n_shear);
        r.value(bond_strain);
      }
    ClumpStore<dim> clump_store;
    if (file_version >= 5)
      {
        r.vector(p.clump);
        for_each_clump_array(clump_store, [&](auto &v) { r.vector(v); });
      }
    else
      p.clump.assign(p.position.size(), no_clump);
    if (file_version >= 8)
      {
        r.vector(p.share);
        r.value(accumulated.external_work);
      }
    else
      p.share.assign(p.position.size(), 1.0);
    p.shared = std::any_of(p.share.begin(), p.share.end(), [](const double s) { return s != 1; });
    char tail[8];
    r.value(tail);
    if (std::memcmp(tail, magic, sizeof magic) != 0)
      r.fail("the file is damaged (no end mark)");
    const std::size_t n = p.position.size();
    for (const std::size_t size :
         {p.velocity.size(), p.spin.size(), p.radius.size(), p.mass.size(), p.id.size(), p.material.size(),
          p.fixity.size(), p.groups.size(), p.clump.size(), p.share.size()})
      if (size != n)
        r.fail("the particle arrays differ in length");
    if (c.bonded.size() != c.pairs.n_pairs())
      r.fail("the contact arrays differ in length");
    for (const std::size_t size :
         {bonds.particle_j.size(), bonds.id_i.size(), bonds.state.size(), bonds.compression_stiffness.size(),
          bonds.normal_force.size(), bonds.force.size()})
      if (size != bonds.size())
        r.fail("the bond arrays differ in length");
    for (std::size_t b = 0; b < bonds.size(); ++b)
      if (bonds.particle_i[b] >= n || bonds.particle_j[b] >= n)
        r.fail("a bond refers to a particle that does not exist");

    if (clump_store.pebble_start.empty())
      r.fail("the clump arrays differ in length");
    for (const std::size_t size :
         {clump_store.velocity.size(), clump_store.orientation.size(), clump_store.half_orientation.size(),
          clump_store.spin.size(), clump_store.angular_momentum.size(), clump_store.force.size(),
          clump_store.moment.size(), clump_store.inverse_mass.size(), clump_store.principal_inertia.size(),
          clump_store.fixity.size(), clump_store.id.size(), clump_store.pebble_start.size() - 1})
      if (size != clump_store.size())
        r.fail("the clump arrays differ in length");
    if (clump_store.pebble_start.back() != clump_store.n_pebbles() ||
        clump_store.pebble_offset.size() != clump_store.n_pebbles() ||
        clump_store.pebble_index.size() != clump_store.n_pebbles())
      r.fail("the clump arrays differ in length");
    for (const auto i : clump_store.pebble_index)
      if (i >= n)
        r.fail("a clump refers to a particle that does not exist");

    // All read: take it.
    settings_           = std::move(s);
    materials           = std::move(mats);
    walls               = std::move(ws);
    particles           = std::move(p);
    contacts_           = std::move(c);
    wall_contacts_      = std::move(wc);
    time_               = time;
    dt_                 = dt;
    critical_dt_        = critical_dt;
    skin_               = skin;
    n_steps_            = n_steps;
    n_rebuilds_         = n_rebuilds;
    n_touching_         = n_touching;
    rebuild_requested_  = rebuild_requested;
    initialized_        = initialized;
    particle_travel_    = particle_travel;
    wall_travel_        = wall_travel;
    max_speed_          = max_speed;
    unbalanced_ratio_   = ratio;
    mean_contact_force_ = mean_force;
    strain_energy_      = strain;
    accumulated_        = accumulated;
    bonds_              = std::move(bonds);
    breakage_events_    = std::move(events);
    n_broken_tension_   = n_tension;
    n_broken_shear_     = n_shear;
    bond_strain_energy_ = bond_strain;
    clumps              = std::move(clump_store);
    if (initialized_)
      set_up_force_model();
  }

  template void Simulation<2>::save_checkpoint(const std::string &) const;
  template void Simulation<3>::save_checkpoint(const std::string &) const;
  template void Simulation<2>::restore_checkpoint(const std::string &);
  template void Simulation<3>::restore_checkpoint(const std::string &);
} // namespace dem
