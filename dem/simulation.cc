#include <dem/bonds/bond_forces.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/core/thread_choice.h>
#include <dem/integrate/damping.h>
#include <dem/simulation.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <omp.h>

namespace dem
{
  namespace
  {
    template <int dim>
    std::string describe(const ParticleStore<dim> &p, const std::size_t i)
    {
      std::ostringstream s;
      s << "particle id " << p.id[i] << " at (" << std::setprecision(6);
      for (int d = 0; d < dim; ++d)
        s << (d ? ", " : "") << p.position[i][d];
      s << ") m, radius " << p.radius[i] << " m";
      return s.str();
    }

    /// Sums over particles for the velocity update.
    struct ParticleTotals
    {
      double unbalanced_sum = 0;
      double n_free         = 0;
      double damping        = 0;
      double max_speed2     = 0;
      double bad_particle   = -1; // index of a particle with a non-finite state

      ParticleTotals &operator+=(const ParticleTotals &o)
      {
        unbalanced_sum += o.unbalanced_sum;
        n_free += o.n_free;
        damping += o.damping;
        max_speed2 = std::max(max_speed2, o.max_speed2);
        if (bad_particle < 0)
          bad_particle = o.bad_particle;
        return *this;
      }
    };
  } // namespace

  template <int dim>
  void Simulation<dim>::set_up_force_model()
  {
    particle_materials_.clear();
    wall_materials_.clear();
    for (std::size_t i = 0; i < particles.size(); ++i)
      if (std::find(particle_materials_.begin(), particle_materials_.end(), particles.material[i]) ==
          particle_materials_.end())
        particle_materials_.push_back(particles.material[i]);
    for (const auto &w : walls)
      if (std::find(wall_materials_.begin(), wall_materials_.end(), w.material) == wall_materials_.end())
        wall_materials_.push_back(w.material);
    force_model_ = make_force_model<dim>(settings_.contact_law, materials);
    force_model_->check_pairs(particle_materials_, wall_materials_);
    contacts_.with_rolling      = force_model_->rolling();
    wall_contacts_.with_rolling = force_model_->rolling();
    if (contacts_.record_forces != settings_.record_pair_forces)
      contacts_.set_record_forces(settings_.record_pair_forces);
  }

  template <int dim>
  void Simulation<dim>::initialize()
  {
    const std::size_t n = particles.size();
    if (materials.empty())
      throw std::invalid_argument("the model has no material");
    set_up_force_model();
    for (std::size_t i = 0; i < n; ++i)
      if (!(particles.radius[i] > 0) || !(particles.mass[i] > 0))
        throw std::invalid_argument(describe(particles, i) + ": radius and mass must be positive");
    check_clumps();
    if (!clumps.empty())
      {
        link_pebbles();
        place_pebbles();
      }

    skin_ = settings_.skin;
    if (skin_ <= 0)
      {
        double sum = 0;
        for (std::size_t i = 0; i < n; ++i)
          sum += particles.radius[i];
        skin_ = n ? 0.25 * sum / n : 1e-3;
      }
    particles.shrink_to_fit();
    initialized_ = true;
    max_speed_   = 0;
    for (std::size_t i = 0; i < n; ++i)
      max_speed_ = std::max(max_speed_, particles.velocity[i].norm());
    rebuild();
    choose_time_step();
  }

  template <int dim>
  void Simulation<dim>::choose_time_step()
  {
    const auto seconds = [](const double t) {
      std::ostringstream s;
      s << std::setprecision(4) << t << " s";
      return s.str();
    };
    if (settings_.time_step > 0)
      {
        dt_ = settings_.time_step;
        if (!(dt_ >= minimum_time_step) || !std::isfinite(dt_))
          throw std::invalid_argument("the fixed time step " + seconds(dt_) + " is below " +
                                      seconds(minimum_time_step) + ": the run would not advance");
        // Once per fixed step: set_settings() calls this at every change of a stage.
        if (dt_ != checked_time_step_ && particles.size() > 0)
          {
            checked_time_step_ = dt_;
            double critical    = 0;
            try
              {
                critical = estimate_time_step();
              }
            catch (const std::invalid_argument &)
              {
              }
            if (critical > 0 && dt_ > critical)
              {
                std::cerr << "demfem: warning: the fixed time step " << seconds(dt_)
                          << " is above the critical estimate " << seconds(critical)
                          << " (the run may be unstable)\n";
              }
          }
      }
    else
      {
        critical_dt_ = estimate_time_step();
        dt_          = settings_.time_step_safety * critical_dt_;
        if (!(dt_ >= minimum_time_step))
          throw std::invalid_argument("the time step " + seconds(dt_) + " (" + seconds(critical_dt_) +
                                      " critical) is below " + seconds(minimum_time_step) +
                                      ": a stiffness or modulus too large for the particles' mass "
                                      "(check the materials' stiffnesses, moduli and densities)");
      }
  }

  template <int dim>
  void Simulation<dim>::set_settings(SimulationSettings<dim> s)
  {
    if (initialized_ && (s.contact_law != settings_.contact_law || s.skin != settings_.skin))
      throw std::logic_error("the contact law and the Verlet skin of a Simulation cannot change "
                             "after initialize()");
    const bool record_changed = s.record_pair_forces != settings_.record_pair_forces;
    settings_                 = std::move(s);
    if (initialized_ && record_changed)
      contacts_.set_record_forces(settings_.record_pair_forces);
    if (initialized_)
      choose_time_step();
  }

  template <int dim>
  void Simulation<dim>::update_materials()
  {
    if (!initialized_)
      return;
    set_up_force_model();
  }

  template <int dim>
  void Simulation<dim>::step()
  {
    if (!initialized_)
      initialize();
    if (ThreadChooser *chooser = thread_chooser())
      {
        const int threads = chooser->before_step();
        if (threads != omp_get_max_threads())
          omp_set_num_threads(threads);
      }
    move();
    if (needs_rebuild())
      rebuild();
    run_hooks(HookPoint::pre_force);
    compute_forces();
    run_hooks(HookPoint::post_force);
    update_velocities();
    time_ += dt_;
    ++n_steps_;
    run_hooks(HookPoint::end_of_step);
  }

  template <int dim>
  void Simulation<dim>::run_hooks(const HookPoint where)
  {
    for (auto &hook : hooks_[static_cast<int>(where)])
      hook.second(*this);
  }

  template <int dim>
  const std::vector<std::size_t> *Simulation<dim>::particle_shares() const
  {
    if (!contacts_.indexed_for(particles.size()))
      return nullptr;
    return &contacts_.thread_shares(omp_get_max_threads()).row;
  }

  template <int dim>
  void Simulation<dim>::move()
  {
    const std::size_t n      = particles.size();
    const double      dt     = dt_;
    const Vector<dim> g      = settings_.gravity;
    const auto       *shares = particle_shares();
    if (!settings_.track_energies)
      for_each_share(n, shares, [&](const std::size_t b, const std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
          if (!particles.in_clump(i))
            particles.position[i] += particles.velocity[i] * dt;
      });
    else
      accumulated_.body_work += deterministic_sum<double>(n, shares, [&](std::size_t b, std::size_t e) {
        double work = 0;
        for (std::size_t i = b; i < e; ++i)
          {
            if (particles.in_clump(i))
              continue; // moved with its clump
            const Vector<dim> dx = particles.velocity[i] * dt;
            particles.position[i] += dx;
            for (int d = 0; d < dim; ++d)
              if (!(particles.fixity[i] & fixity::translation(d)))
                work += particles.mass[i] * g[d] * dx[d];
          }
        return work;
      });
    double clump_travel = 0;
    if (!clumps.empty())
      accumulated_.body_work += move_clumps(clump_travel);
    double wall_travel = 0;
    for (auto &w : walls)
      {
        wall_travel = std::max(wall_travel, w.max_travel(dt, w.extent()));
        w.move(dt);
      }
    wall_travel_ += wall_travel;
    particle_travel_ += std::max(max_speed_ * dt, clump_travel);
  }

  template <int dim>
  bool Simulation<dim>::needs_rebuild() const
  {
    return rebuild_requested_ || !contacts_.indexed_for(particles.size()) ||
           2.0 * particle_travel_ >= skin_ || particle_travel_ + wall_travel_ >= skin_;
  }

  namespace
  {
    std::atomic<std::size_t> largest_model{0};
  } // namespace

  std::size_t largest_particle_count() { return largest_model.load(); }

  void reset_largest_particle_count() { largest_model = 0; }

  template <int dim>
  void Simulation<dim>::rebuild()
  {
    const std::size_t n = particles.size();
    for (std::size_t seen = largest_model.load(); n > seen && !largest_model.compare_exchange_weak(seen, n);)
      {
      }
    std::vector<std::uint32_t>       old_to_new;
    const bool                       same_particles = contacts_.indexed_for(n);
    HistoryRows<dim>                 pair_history;
    std::vector<CarriedHistory<dim>> wall_history;
    if (same_particles)
      {
        if (settings_.reorder_interval > 0 && n_rebuilds_ % settings_.reorder_interval == 0)
          {
            const auto order = NeighbourSearch<dim>::cell_order(particles.position, particles.radius, skin_);
            particles.permute(order);
            old_to_new.resize(n);
            for (std::size_t k = 0; k < n; ++k)
              old_to_new[order[k]] = static_cast<std::uint32_t>(k);
            bonds_.remap(old_to_new);
            for (auto &i : clumps.pebble_index)
              i = old_to_new[i];
          }
        contacts_.touching_rows(old_to_new, pair_history);
        wall_history = wall_contacts_.touching_history(old_to_new);
      }
    else
      {
        // The first list of a large model: put the particles in cell order
        // now rather than at the reorder_interval-th rebuild (the pair
        // kernel's blocks, ContactList, need partners close in index to run
        // in parallel). Bonds and pebbles are found by id below.
        if (n_rebuilds_ == 0 && n > parallel_threshold && settings_.reorder_interval > 0 &&
            carried_pair_history_.empty() && carried_wall_history_.empty())
          particles.permute(NeighbourSearch<dim>::cell_order(particles.position, particles.radius, skin_));
        // Particles were added or removed: find the bonds' ends and the
        // pebbles by id.
        if (!bonds_.empty())
          bonds_.relink(particles.id);
        if (!clumps.empty())
          link_pebbles();
        // What replace_by_fragments() carried over (empty otherwise).
        if (!carried_pair_history_.empty())
          pair_history.assign_sorted(carried_pair_history_, n, contacts_.with_rolling);
        std::vector<CarriedHistory<dim>>().swap(carried_pair_history_);
        wall_history.swap(carried_wall_history_);
        carried_wall_history_.clear();
      }
    // The list is rebuilt in place (its arrays keep their capacity).
    search_.build(particles.position, particles.radius, skin_, contacts_.pairs);
    if (!clumps.empty())
      remove_pairs_within_clumps(contacts_.pairs); // the pebbles of a clump never touch
    contacts_.adopt(pair_history, n);
    if (!bonds_.empty())
      {
        bonds_.index_particles(n);
        mark_bonded_contacts();
      }
    build_wall_candidates();
    wall_contacts_.carry(wall_history);
    wall_contacts_.index_blocks(contacts_.block_start);

    particle_travel_   = 0;
    wall_travel_       = 0;
    rebuild_requested_ = false;
    ++n_rebuilds_;
    check_state();
    if (settings_.time_step <= 0 && n_steps_ > 0)
      choose_time_step();
  }

  template <int dim>
  void Simulation<dim>::build_wall_candidates()
  {
    const std::size_t                       n = particles.size();
    std::vector<std::vector<std::uint32_t>> by_thread;
#pragma omp parallel if (n > parallel_threshold)
    {
#pragma omp single
      by_thread.resize(omp_get_num_threads());
      auto &found = by_thread[omp_get_thread_num()];
      found.clear();
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t w = 0; w < walls.size(); ++w)
          {
            const auto prox = walls[w].proximity(particles.position[i]);
            if (prox.found && prox.distance < particles.radius[i] + skin_)
              {
                found.push_back(static_cast<std::uint32_t>(i));
                found.push_back(static_cast<std::uint32_t>(w));
              }
          }
    }
    wall_contacts_.particle.clear();
    wall_contacts_.wall.clear();
    for (const auto &f : by_thread)
      for (std::size_t k = 0; k < f.size(); k += 2)
        {
          wall_contacts_.particle.push_back(f[k]);
          wall_contacts_.wall.push_back(f[k + 1]);
        }
  }

  template <int dim>
  void Simulation<dim>::compute_forces()
  {
    const std::size_t n        = particles.size();
    const bool        energies = settings_.track_energies;
    if (!contacts_.indexed_for(n))
      rebuild(); // a pre-force hook added or removed particles
    // The pairs' forces and moments are summed straight into the particles'
    // (ContactList's blocks fix the order of the terms; the kernel clears
    // the sums first), then gravity: by the kernel, unless the bonds' forces
    // come first (in the loop below).
    const bool with_bonds = !bonds_.empty();
    const auto tp = force_model_->particle_contacts(particles, contacts_, dt_, energies, particles.force,
                                                    particles.moment,
                                                    with_bonds ? nullptr : &settings_.gravity);
    // Bonds after the contacts: the contact bonds stand in for the contacts
    // they hold (flagged in contacts_.bonded, skipped by the contact law).
    BondTotals tb;
    if (with_bonds)
      tb = compute_bond_forces(particles, bonds_, dt_);

    // The bonds' forces and gravity, per particle in a fixed order.
    if (with_bonds)
      for_each_share(n, particle_shares(), [&](const std::size_t begin, const std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
          {
            Vector<dim>   f = particles.force[i];
            Rotation<dim> m = particles.moment[i];
            for (std::uint32_t e = bonds_.particle_start[i]; e < bonds_.particle_start[i + 1]; ++e)
              {
                const std::uint32_t b = bonds_.particle_entries[e] >> 1;
                if (bonds_.particle_entries[e] & 1u)
                  {
                    f -= bonds_.force[b];
                    m += bonds_.moment_j[b];
                  }
                else
                  {
                    f += bonds_.force[b];
                    m += bonds_.moment_i[b];
                  }
              }
            // Gravity on a pebble acts on its clump (gather_clump_forces()).
            if (!particles.in_clump(i))
              f += particles.mass[i] * settings_.gravity;
            particles.force[i]  = f;
            particles.moment[i] = m;
          }
      });

    // The walls' contacts last, into the particles' sums and the walls' loads.
    const auto tw = force_model_->wall_contacts(particles, walls, wall_contacts_, contacts_, dt_, energies,
                                                particles.force, particles.moment);

    strain_energy_      = tp.strain_energy + tw.strain_energy;
    bond_strain_energy_ = tb.strain_energy;
    accumulated_.bond_breakage += tb.released_energy;
    accumulated_.slip += tp.slip_dissipation + tw.slip_dissipation;
    accumulated_.dashpot += tp.dashpot_dissipation + tw.dashpot_dissipation;
    accumulated_.wall_work += tw.wall_work;
    n_touching_ = tp.n_touching + tw.n_touching;
    // The mean contact force of the unbalanced ratio counts the intact bonds too.
    const std::size_t n_loaded = n_touching_ + tb.n_loaded;
    mean_contact_force_        = n_loaded ? (tp.force_sum + tw.force_sum + tb.force_sum) / n_loaded : 0.0;
    if (tb.n_broken > 0)
      record_breakages();
  }

  template <int dim>
  void Simulation<dim>::update_velocities()
  {
    const std::size_t n       = particles.size();
    const double      dt      = dt_;
    const double      alpha   = settings_.local_damping;
    const double      viscous = settings_.viscous_damping;
    const bool        damped  = alpha > 0 || viscous != 0;
    // The clumps' force and moment after the post-force hooks, which may add
    // forces to pebbles.
    if (!clumps.empty())
      gather_clump_forces();
    auto t = deterministic_sum<ParticleTotals>(n, particle_shares(), [&](std::size_t b, std::size_t e) {
      ParticleTotals t;
      for (std::size_t i = b; i < e; ++i)
        {
          if (particles.in_clump(i))
            continue; // a pebble moves with its clump
          // Updated in locals and stored once: the norms below read them
          // from registers (a vector load of a just-stored component stalls).
          Vector<dim>         v     = particles.velocity[i];
          Rotation<dim>       w     = particles.spin[i];
          const Vector<dim>   f     = particles.force[i];
          const Rotation<dim> m     = particles.moment[i];
          const std::uint8_t  fixed = particles.fixity[i];
          if (fixed == fixity::none && !damped)
            {
              // The common case without branches. Without damping the general
              // path below adds a damping force of +-0 and a damping work of 0,
              // which change no bit of v and w: left out.
              const double inv_m = particles.inverse_mass[i], inv_i = particles.inverse_inertia[i];
              double       f2 = 0;
              for (int d = 0; d < dim; ++d)
                {
                  f2 += f[d] * f[d];
                  v[d] += f[d] * inv_m * dt;
                }
              for (int r = 0; r < n_rotations<dim>; ++r)
                w[r] += m[r] * inv_i * dt;
              t.unbalanced_sum += std::sqrt(f2);
              t.n_free += 1;
            }
          else
            {
              double f2   = 0;
              bool   free = false;
              for (int d = 0; d < dim; ++d)
                {
                  if (fixed & fixity::translation(d))
                    continue;
                  free = true;
                  f2 += f[d] * f[d];
                  t.damping += damped_update(f[d], v[d], particles.mass[i], particles.inverse_mass[i], alpha,
                                             viscous, dt);
                }
              for (int r = 0; r < n_rotations<dim>; ++r)
                {
                  if (fixed & fixity::rotation(r))
                    continue;
                  free = true;
                  t.damping += damped_update(m[r], w[r], particles.inertia[i], particles.inverse_inertia[i],
                                             alpha, viscous, dt);
                }
              if (free)
                {
                  t.unbalanced_sum += std::sqrt(f2);
                  t.n_free += 1;
                }
            }
          particles.velocity[i] = v;
          particles.spin[i]     = w;
          const double speed2   = v.squaredNorm();
          if (!std::isfinite(speed2) || !std::isfinite(w.squaredNorm()))
            {
              if (t.bad_particle < 0)
                t.bad_particle = static_cast<double>(i);
            }
          else
            t.max_speed2 = std::max(t.max_speed2, speed2);
        }
      return t;
    });
    if (!clumps.empty())
      {
        const ClumpTotals tc = update_clump_velocities();
        if (tc.bad_clump >= 0)
          throw DivergenceError("the run diverged at step " + std::to_string(n_steps_) + ", time " +
                                std::to_string(time_) + " s: clump id " +
                                std::to_string(clumps.id[tc.bad_clump]) +
                                " has a non-finite velocity or spin (time step too large for "
                                "the stiffness, or a bad input)");
        t.unbalanced_sum += tc.unbalanced_sum;
        t.n_free += tc.n_free;
        t.damping += tc.damping;
        t.max_speed2 = std::max(t.max_speed2, tc.max_speed2);
      }
    if (t.bad_particle >= 0)
      throw DivergenceError("the run diverged at step " + std::to_string(n_steps_) + ", time " +
                            std::to_string(time_) +
                            " s: " + describe(particles, static_cast<std::size_t>(t.bad_particle)) +
                            " has a non-finite velocity or spin (time step too large for the "
                            "stiffness, or a bad input)");
    accumulated_.damping += t.damping;
    max_speed_                   = std::sqrt(t.max_speed2);
    const double mean_unbalanced = t.n_free > 0 ? t.unbalanced_sum / t.n_free : 0.0;
    if (mean_contact_force_ > 0)
      unbalanced_ratio_ = mean_unbalanced / mean_contact_force_;
    else
      unbalanced_ratio_ = mean_unbalanced > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  }

  template <int dim>
  double Simulation<dim>::estimate_time_step() const
  {
    const std::size_t   n = particles.size();
    std::vector<double> k_tran(n, 0.0), k_rot(n, 0.0);
    force_model_->add_contact_stiffness(particles, contacts_, walls, wall_contacts_, k_tran, k_rot);
    if (!bonds_.empty())
      add_bond_stiffness(particles, bonds_, k_tran, k_rot);
    double dt = std::numeric_limits<double>::infinity();
    // (A minimum: the same whatever the number of threads.)
#pragma omp parallel for schedule(static) reduction(min : dt) if (n > parallel_threshold)
    for (std::size_t i = 0; i < n; ++i)
      {
        if ((particles.fixity[i] & fixity::all) == fixity::all || particles.in_clump(i))
          continue;
        const std::uint16_t a = particles.material[i];
        const double        r = particles.radius[i];
        // A body not yet touching anything still gets the stiffness of one contact
        // with its own kind or with a wall.
        double k_ref = force_model_->reference_stiffness(a, a, r, r, false);
        for (const auto w : wall_materials_)
          k_ref = std::max(k_ref, force_model_->reference_stiffness(a, w, r, r, true));
        const double kt = std::max(k_tran[i], k_ref);
        const double kr = std::max(k_rot[i], 0.5 * k_ref * r * r);
        if (kt > 0)
          dt = std::min(dt, std::sqrt(particles.mass[i] / kt));
        if (kr > 0)
          dt = std::min(dt, std::sqrt(particles.inertia[i] / kr));
      }
    clump_time_step(k_tran, k_rot, dt);
    if (!std::isfinite(dt))
      throw std::invalid_argument("no time step can be estimated: no free particle with a "
                                  "contact stiffness; give a fixed time step");
    return dt;
  }

  template <int dim>
  void Simulation<dim>::check_state() const
  {
    // The first bad particle and the first bad pair (minima: the same report
    // whatever the number of threads), then the report.
    const std::size_t n    = particles.size();
    const auto        left = [&](const std::size_t i) {
      if (settings_.check_domain)
        for (int d = 0; d < dim; ++d)
          if (particles.position[i][d] < settings_.domain_lower[d] ||
              particles.position[i][d] > settings_.domain_upper[d])
            return true;
      return false;
    };
    std::size_t bad = n;
#pragma omp parallel for schedule(static) reduction(min : bad) if (n > parallel_threshold)
    for (std::size_t i = 0; i < n; ++i)
      if (!particles.position[i].allFinite() || left(i))
        bad = std::min(bad, i);
    if (bad < n)
      {
        if (!particles.position[bad].allFinite())
          throw DivergenceError("the run diverged at step " + std::to_string(n_steps_) + ": " +
                                describe(particles, bad) + " has a non-finite position");
        throw DivergenceError("at step " + std::to_string(n_steps_) + ", time " + std::to_string(time_) +
                              " s, " + describe(particles, bad) + " left the domain");
      }
    // Pairs held by an intact contact bond are the bond's: its spring carries
    // them whatever their overlap (a bonded chain shortening).
    const auto overlap = [&](const std::size_t k) {
      const std::uint32_t i = contacts_.pairs.row_of[k], j = contacts_.pairs.column[k];
      return particles.radius[i] + particles.radius[j] -
             (particles.position[j] - particles.position[i]).norm();
    };
    const auto limit = [&](const std::size_t k) {
      return settings_.max_overlap_ratio * std::min(particles.radius[contacts_.pairs.row_of[k]],
                                                    particles.radius[contacts_.pairs.column[k]]);
    };
    const std::size_t m        = contacts_.size();
    std::size_t       bad_pair = m;
#pragma omp parallel for schedule(static) reduction(min : bad_pair) if (m > parallel_threshold)
    for (std::size_t k = 0; k < m; ++k)
      if (!contacts_.bonded[k] && overlap(k) > limit(k))
        bad_pair = std::min(bad_pair, k);
    if (bad_pair < m)
      {
        const std::uint32_t i = contacts_.pairs.row_of[bad_pair], j = contacts_.pairs.column[bad_pair];
        const double        r = std::min(particles.radius[i], particles.radius[j]);
        throw DivergenceError("at step " + std::to_string(n_steps_) + ", time " + std::to_string(time_) +
                              " s, the overlap of " + describe(particles, i) + " and " +
                              describe(particles, j) + " is " + std::to_string(overlap(bad_pair) / r) +
                              " of the smaller radius (limit " + std::to_string(settings_.max_overlap_ratio) +
                              "): the time step is too large or the stiffness too small");
      }
  }

  template <int dim>
  EnergyAccount Simulation<dim>::energy() const
  {
    if (!settings_.track_energies)
      throw std::logic_error("the energy account is off (SimulationSettings::track_energies)");
    EnergyAccount e = accumulated_;
    e.strain        = strain_energy_;
    e.bond_strain   = bond_strain_energy_;
    e.kinetic       = kinetic_energy();
    return e;
  }

  template <int dim>
  double Simulation<dim>::kinetic_energy() const
  {
    double k = deterministic_sum<double>(particles.size(), [&](std::size_t b, std::size_t end) {
      double k = 0;
      for (std::size_t i = b; i < end; ++i)
        if (!particles.in_clump(i))
          k += 0.5 * (particles.mass[i] * particles.velocity[i].squaredNorm() +
                      particles.inertia[i] * particles.spin[i].squaredNorm());
      return k;
    });
    k += deterministic_sum<double>(clumps.size(), [&](std::size_t b, std::size_t end) {
      double k = 0;
      for (std::size_t c = b; c < end; ++c)
        k += clumps.kinetic_energy(c);
      return k;
    });
    return k;
  }

  template <int dim>
  double Simulation<dim>::coordination_number() const
  {
    if (particles.size() == 0)
      return 0;
    std::size_t pairs = 0, on_walls = 0;
    for (const auto t : contacts_.touching)
      pairs += t;
    for (const auto t : wall_contacts_.touching)
      on_walls += t;
    return (2.0 * pairs + on_walls) / particles.size();
  }

  template <int dim>
  typename Simulation<dim>::MemoryUse Simulation<dim>::memory_use() const
  {
    MemoryUse m;
    m.particles        = particles.memory_bytes();
    m.pair_contacts    = contacts_.memory_bytes();
    m.wall_contacts    = wall_contacts_.memory_bytes();
    m.search           = search_.memory_bytes();
    m.bonds_and_clumps = bonds_.memory_bytes() + clumps.memory_bytes();
    return m;
  }

  template <int dim>
  std::size_t Simulation<dim>::wall_index(const std::string &name) const
  {
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (walls[w].name == name)
        return w;
    throw std::out_of_range("no wall named '" + name + "'");
  }

  template class Simulation<2>;
  template class Simulation<3>;
} // namespace dem
