// Rigid clumps of a Simulation: placing them, gathering their pebbles' forces,
// moving them as rigid bodies (docs/clumps.md).
#include <dem/core/deterministic_reduction.h>
#include <dem/generate/random_stream.h>
#include <dem/integrate/damping.h>
#include <dem/simulation.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace dem
{
  namespace
  {
    template <int dim>
    std::string describe_clump(const ClumpStore<dim> &c, const std::size_t k)
    {
      std::ostringstream s;
      s << "clump id " << c.id[k] << " at (" << std::setprecision(6);
      for (int d = 0; d < dim; ++d)
        s << (d ? ", " : "") << c.position[k][d];
      s << ") m";
      return s.str();
    }

    /// Bits of all rotations of fixity.
    template <int dim>
    constexpr std::uint8_t rotation_bits()
    {
      std::uint8_t b = 0;
      for (int r = 0; r < n_rotations<dim>; ++r)
        b |= fixity::rotation(r);
      return b;
    }

    /// Work of gravity and the largest pebble displacement of a move.
    struct MoveTotals
    {
      double      work = 0, travel = 0;
      MoveTotals &operator+=(const MoveTotals &o)
      {
        work += o.work;
        travel = std::max(travel, o.travel);
        return *this;
      }
    };
  } // namespace

  template <int dim>
  typename Simulation<dim>::ClumpTotals &Simulation<dim>::ClumpTotals::operator+=(const ClumpTotals &o)
  {
    unbalanced_sum += o.unbalanced_sum;
    n_free += o.n_free;
    damping += o.damping;
    max_speed2 = std::max(max_speed2, o.max_speed2);
    if (bad_clump < 0)
      bad_clump = o.bad_clump;
    return *this;
  }

  template <int dim>
  std::size_t Simulation<dim>::add_clump(const ClumpTemplate<dim> &shape, const Vector<dim> &centroid,
                                         const Orientation &orientation, const std::uint16_t material,
                                         const double density, std::uint64_t first_id)
  {
    if (material >= materials.size())
      throw std::invalid_argument("add_clump: material " + std::to_string(material) + " does not exist (" +
                                  std::to_string(materials.size()) + " materials)");
    if (shape.pebbles().empty())
      throw std::invalid_argument("add_clump: the template '" + shape.name() + "' has no pebble");
    const double rho = density > 0 ? density : materials[material].density;
    if (!(rho > 0) || !centroid.allFinite())
      throw std::invalid_argument("add_clump: the density must be positive, the centroid finite");
    if (first_id == 0)
      {
        for (const auto id : particles.id)
          first_id = std::max(first_id, id);
        ++first_id;
      }
    std::uint64_t clump_id = 1;
    for (const auto id : clumps.id)
      clump_id = std::max(clump_id, id + 1);

    const Orientation          q  = RigidRotation<dim>::compose(orientation, shape.reference_orientation());
    const auto                 r  = RigidRotation<dim>::matrix(q);
    const double               m  = rho * shape.volume();
    const Rotation<dim>        in = rho * shape.principal_inertia();
    const auto                 c  = static_cast<std::uint32_t>(clumps.size());
    std::vector<Vector<dim>>   offsets;
    std::vector<std::uint64_t> ids;
    std::vector<std::uint32_t> indices;
    for (std::size_t k = 0; k < shape.pebbles().size(); ++k)
      {
        const auto       &p = shape.pebbles()[k];
        const std::size_t i = particles.add(Vector<dim>(centroid + r * p.centre), p.radius, rho, material,
                                            first_id + k);
        // A pebble carries its clump's mass (the contact dashpots and the time
        // step see the body it belongs to) and smallest principal inertia.
        particles.mass[i]            = m;
        particles.inverse_mass[i]    = 1.0 / m;
        particles.inertia[i]         = in.minCoeff();
        particles.inverse_inertia[i] = 1.0 / in.minCoeff();
        particles.clump[i]           = c;
        offsets.push_back(p.centre);
        ids.push_back(first_id + k);
        indices.push_back(static_cast<std::uint32_t>(i));
      }
    clumps.add(centroid, q, m, in, clump_id, offsets, ids, indices);
    rebuild_requested_ = true;
    return c;
  }

  template <int dim>
  std::size_t Simulation<dim>::replace_balls_by_clumps(
      const ClumpTemplate<dim> &shape, const std::uint64_t seed,
      const std::function<bool(const ParticleStore<dim> &, std::size_t)> &filter)
  {
    std::vector<std::uint32_t> chosen, kept;
    for (std::size_t i = 0; i < particles.size(); ++i)
      {
        if (!particles.in_clump(i) && (!filter || filter(particles, i)))
          chosen.push_back(static_cast<std::uint32_t>(i));
        else
          kept.push_back(static_cast<std::uint32_t>(i));
      }
    std::sort(chosen.begin(), chosen.end(),
              [&](const auto a, const auto b) { return particles.id[a] < particles.id[b]; });
    std::uint64_t next_id = 0;
    for (const auto id : particles.id)
      next_id = std::max(next_id, id);
    ++next_id;

    // The balls to replace, then the store without them.
    ParticleStore<dim> balls = particles;
    balls.permute(chosen);
    particles.permute(kept);
    link_pebbles(); // the clumps already there: their pebbles moved

    RandomStream random(seed);
    for (std::size_t b = 0; b < balls.size(); ++b)
      {
        const double u1 = random.uniform(), u2 = random.uniform(), u3 = random.uniform();
        const double r = balls.radius[b];
        // The ball's density, so that the clump of the ball's volume has its mass.
        const double      rho = balls.mass[b] / Dimension<dim>::volume(r);
        const std::size_t c   = add_clump(shape.with_equivalent_diameter(2.0 * r), balls.position[b],
                                          RigidRotation<dim>::uniform(u1, u2, u3), balls.material[b], rho,
                                          next_id);
        next_id += shape.pebbles().size();
        clumps.velocity[c] = balls.velocity[b];
        clumps.fixity[c]   = balls.fixity[b];
        clumps.set_spin(c, balls.spin[b]);
        for (std::uint32_t k = clumps.pebble_start[c]; k < clumps.pebble_start[c + 1]; ++k)
          particles.groups[clumps.pebble_index[k]] = balls.groups[b];
      }
    place_pebbles();
    // The particles changed even if their number did not (one-pebble clumps):
    // the next rebuild must find bonds by id and carry no pair history by index.
    contacts_.invalidate();
    rebuild_requested_ = true;
    return balls.size();
  }

  template <int dim>
  void Simulation<dim>::link_pebbles()
  {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> by_id(particles.size());
    for (std::size_t i = 0; i < particles.size(); ++i)
      by_id[i] = {particles.id[i], static_cast<std::uint32_t>(i)};
    std::sort(by_id.begin(), by_id.end());
    std::size_t n_in_clumps = 0;
    for (std::size_t i = 0; i < particles.size(); ++i)
      n_in_clumps += particles.in_clump(i);
    if (n_in_clumps != clumps.n_pebbles())
      throw std::logic_error("the clumps have " + std::to_string(clumps.n_pebbles()) + " pebbles but " +
                             std::to_string(n_in_clumps) +
                             " particles are pebbles: pebbles were removed or added by hand");
    for (std::size_t c = 0; c < clumps.size(); ++c)
      for (std::uint32_t k = clumps.pebble_start[c]; k < clumps.pebble_start[c + 1]; ++k)
        {
          const auto it = std::lower_bound(by_id.begin(), by_id.end(),
                                           std::make_pair(clumps.pebble_id[k], std::uint32_t(0)));
          if (it == by_id.end() || it->first != clumps.pebble_id[k] || particles.clump[it->second] != c)
            throw std::logic_error("pebble id " + std::to_string(clumps.pebble_id[k]) + " of " +
                                   describe_clump(clumps, c) + " is not a particle of it");
          clumps.pebble_index[k] = it->second;
        }
  }

  template <int dim>
  void Simulation<dim>::place_pebbles()
  {
    for (std::size_t c = 0; c < clumps.size(); ++c)
      {
        const auto r = clumps.rotation_matrix(c);
        for (std::uint32_t k = clumps.pebble_start[c]; k < clumps.pebble_start[c + 1]; ++k)
          {
            const std::uint32_t i   = clumps.pebble_index[k];
            const Vector<dim>   arm = r * clumps.pebble_offset[k];
            particles.position[i]   = clumps.position[c] + arm;
            particles.velocity[i]   = clumps.velocity[c] + Dimension<dim>::cross(clumps.spin[c], arm);
            particles.spin[i]       = clumps.spin[c];
            particles.fixity[i]     = clumps.fixity[c];
          }
      }
  }

  template <int dim>
  void Simulation<dim>::remove_pairs_within_clumps(PairIndex &index) const
  {
    const std::size_t n     = index.row_start.size() - 1;
    std::size_t       kept  = 0;
    std::uint32_t     begin = 0;
    for (std::size_t i = 0; i < n; ++i)
      {
        const std::uint32_t end = index.row_start[i + 1];
        for (std::uint32_t k = begin; k < end; ++k)
          {
            const std::uint32_t j = index.column[k];
            if (particles.in_clump(i) && particles.clump[i] == particles.clump[j])
              continue;
            index.row_of[kept]   = index.row_of[k];
            index.column[kept++] = j;
          }
        begin                  = end;
        index.row_start[i + 1] = static_cast<std::uint32_t>(kept);
      }
    index.row_of.resize(kept);
    index.column.resize(kept);
  }

  template <int dim>
  double Simulation<dim>::move_clumps(double &travel)
  {
    const double      dt = dt_;
    const Vector<dim> g  = settings_.gravity;
    const auto        t  = deterministic_sum<MoveTotals>(clumps.size(), [&](std::size_t b, std::size_t e) {
      MoveTotals t;
      for (std::size_t c = b; c < e; ++c)
        {
          const Vector<dim> dx = clumps.velocity[c] * dt;
          clumps.position[c] += dx;
          for (int d = 0; d < dim; ++d)
            if (!(clumps.fixity[c] & fixity::translation(d)))
              t.work += clumps.mass[c] * g[d] * dx[d];
          clumps.orientation[c] = RigidRotation<dim>::advance(clumps.principal_inertia[c],
                                                                      clumps.orientation[c],
                                                                      clumps.half_orientation[c],
                                                                      clumps.angular_momentum[c], clumps.spin[c], dt);
          // The pebbles where the rigid body puts them; their velocity is their
          // displacement over the step, what the contact laws integrate.
          const auto r = clumps.rotation_matrix(c);
          for (std::uint32_t k = clumps.pebble_start[c]; k < clumps.pebble_start[c + 1]; ++k)
            {
              const std::uint32_t i    = clumps.pebble_index[k];
              const Vector<dim>   x    = clumps.position[c] + r * clumps.pebble_offset[k];
              const Vector<dim>   move = x - particles.position[i];
              particles.position[i]    = x;
              particles.velocity[i]    = move / dt;
              t.travel                 = std::max(t.travel, move.norm());
            }
        }
      return t;
    });
    travel               = std::max(travel, t.travel);
    return t.work;
  }

  template <int dim>
  void Simulation<dim>::gather_clump_forces()
  {
    const Vector<dim> g = settings_.gravity;
#pragma omp parallel for schedule(static) if (clumps.size() > parallel_threshold)
    for (std::size_t c = 0; c < clumps.size(); ++c)
      {
        // In the fixed order of the clump's pebbles: the result does not
        // depend on the thread count.
        Vector<dim>   f = clumps.mass[c] * g;
        Rotation<dim> m = Rotation<dim>::Zero();
        for (std::uint32_t k = clumps.pebble_start[c]; k < clumps.pebble_start[c + 1]; ++k)
          {
            const std::uint32_t i = clumps.pebble_index[k];
            f += particles.force[i];
            // The pebble's moment about its centre, plus its force's moment
            // about the clump's centroid.
            m += particles.moment[i] +
                 Dimension<dim>::cross(Vector<dim>(particles.position[i] - clumps.position[c]),
                                       particles.force[i]);
          }
        clumps.force[c]  = f;
        clumps.moment[c] = m;
      }
  }

  template <int dim>
  typename Simulation<dim>::ClumpTotals Simulation<dim>::update_clump_velocities()
  {
    const double dt      = dt_;
    const double alpha   = settings_.local_damping;
    const double viscous = settings_.viscous_damping;
    return deterministic_sum<ClumpTotals>(clumps.size(), [&](std::size_t b, std::size_t e) {
      ClumpTotals t;
      for (std::size_t c = b; c < e; ++c)
        {
          Vector<dim>       &v     = clumps.velocity[c];
          const Vector<dim>  f     = clumps.force[c];
          const std::uint8_t fixed = clumps.fixity[c];
          double             f2    = 0;
          bool               free  = false;
          for (int d = 0; d < dim; ++d)
            {
              if (fixed & fixity::translation(d))
                continue;
              free = true;
              f2 += f[d] * f[d];
              t.damping += damped_update(f[d], v[d], clumps.mass[c], clumps.inverse_mass[c], alpha, viscous,
                                         dt);
            }
          const Rotation<dim> &inertia = clumps.principal_inertia[c];
          if (fixed & rotation_bits<dim>())
            RigidRotation<dim>::hold_spin(inertia, clumps.orientation[c], clumps.spin[c], dt,
                                          clumps.angular_momentum[c], clumps.half_orientation[c]);
          else
            {
              free = true;
              // Local damping per world component of the moment against the
              // spin; viscous damping -c L (the mass-proportional -c I w).
              const Rotation<dim> w_old = clumps.spin[c];
              Rotation<dim>       damp;
              for (int r = 0; r < n_rotations<dim>; ++r)
                damp[r] = damping_force(clumps.moment[c][r], w_old[r], 0.0, alpha, 0.0) -
                          viscous * clumps.angular_momentum[c][r];
              RigidRotation<dim>::update_momentum(inertia, clumps.orientation[c],
                                                  Rotation<dim>(clumps.moment[c] + damp), dt,
                                                  clumps.angular_momentum[c], clumps.spin[c],
                                                  clumps.half_orientation[c]);
              t.damping -= damp.dot(0.5 * (w_old + clumps.spin[c])) * dt;
            }
          if (free)
            {
              t.unbalanced_sum += std::sqrt(f2);
              t.n_free += 1;
            }
          if (!v.allFinite() || !clumps.spin[c].allFinite())
            {
              if (t.bad_clump < 0)
                t.bad_clump = static_cast<long>(c);
              continue;
            }
          // The pebbles' velocities and spins at the mid-step (output, the
          // travel bound); the move sets the velocity the contacts use.
          const auto r = clumps.rotation_matrix(c);
          for (std::uint32_t k = clumps.pebble_start[c]; k < clumps.pebble_start[c + 1]; ++k)
            {
              const std::uint32_t i = clumps.pebble_index[k];
              particles.velocity[i] = v + Dimension<dim>::cross(clumps.spin[c],
                                                                Vector<dim>(r * clumps.pebble_offset[k]));
              particles.spin[i]     = clumps.spin[c];
              particles.fixity[i]   = fixed;
              t.max_speed2          = std::max(t.max_speed2, particles.velocity[i].squaredNorm());
            }
        }
      return t;
    });
  }

  template <int dim>
  void Simulation<dim>::clump_time_step(const std::vector<double> &k_tran, const std::vector<double> &k_rot,
                                        double &dt) const
  {
    for (std::size_t c = 0; c < clumps.size(); ++c)
      {
        if ((clumps.fixity[c] & fixity::all) == fixity::all)
          continue;
        // Translational stiffness: the sum over the pebbles; rotational: each
        // pebble's own plus its translational stiffness times the square of
        // the longest lever its contacts can have about the centroid (the
        // distance to the pebble's centre plus its radius). An untouched
        // pebble counts with the stiffness of one contact, as a free particle.
        double kt = 0, kr = 0, kt_ref = 0, kr_ref = 0;
        for (std::uint32_t k = clumps.pebble_start[c]; k < clumps.pebble_start[c + 1]; ++k)
          {
            const std::uint32_t i     = clumps.pebble_index[k];
            const std::uint16_t a     = particles.material[i];
            const double        rad   = particles.radius[i];
            const double        lever = (particles.position[i] - clumps.position[c]).norm() + rad;
            const double        arm2  = lever * lever;
            double              k_ref = force_model_->reference_stiffness(a, a, rad, rad, false);
            for (const auto w : wall_materials_)
              k_ref = std::max(k_ref, force_model_->reference_stiffness(a, w, rad, rad, true));
            kt += k_tran[i];
            kr += k_rot[i] + k_tran[i] * arm2;
            kt_ref = std::max(kt_ref, k_ref);
            kr_ref = std::max(kr_ref, k_ref * arm2);
          }
        kt = std::max(kt, kt_ref);
        kr = std::max(kr, kr_ref);
        // A contact off the centroid moves the body both ways at once: its
        // frequency is sqrt(k/m + k l^2/I), so the two estimates are combined,
        // 1/sqrt(kt/m + kr/I), not taken apart as for a ball.
        const double w2 = kt / clumps.mass[c] + kr / clumps.principal_inertia[c].minCoeff();
        if (w2 > 0)
          dt = std::min(dt, 1.0 / std::sqrt(w2));
      }
  }

  template <int dim>
  void Simulation<dim>::check_clumps() const
  {
    if (clumps.pebble_start.size() != clumps.size() + 1 || clumps.pebble_start.back() != clumps.n_pebbles() ||
        clumps.pebble_offset.size() != clumps.n_pebbles() || clumps.pebble_index.size() != clumps.n_pebbles())
      throw std::logic_error("the clump arrays differ in length");
    for (std::size_t c = 0; c < clumps.size(); ++c)
      {
        if (!(clumps.mass[c] > 0) || !(clumps.principal_inertia[c].minCoeff() > 0))
          throw std::invalid_argument(describe_clump(clumps, c) + ": mass and inertia must be positive");
        const std::uint8_t held = clumps.fixity[c] & rotation_bits<dim>();
        if (held != 0 && held != rotation_bits<dim>())
          throw std::invalid_argument(describe_clump(clumps, c) +
                                      ": the rotations of a clump are held all together or not "
                                      "at all");
      }
  }

  template <int dim>
  double Simulation<dim>::total_mass() const
  {
    double m = 0;
    for (std::size_t i = 0; i < particles.size(); ++i)
      if (!particles.in_clump(i))
        m += particles.mass[i];
    for (const double mc : clumps.mass)
      m += mc;
    return m;
  }

  template <int dim>
  Vector<dim> Simulation<dim>::linear_momentum() const
  {
    Vector<dim> p = Vector<dim>::Zero();
    for (std::size_t i = 0; i < particles.size(); ++i)
      if (!particles.in_clump(i))
        p += particles.mass[i] * particles.velocity[i];
    for (std::size_t c = 0; c < clumps.size(); ++c)
      p += clumps.mass[c] * clumps.velocity[c];
    return p;
  }

#define DEMFEM_INSTANTIATE_CLUMPS(dim)                                                                       \
  template std::size_t Simulation<dim>::add_clump(const ClumpTemplate<dim> &, const Vector<dim> &,           \
                                                  const Orientation &, std::uint16_t, double,                \
                                                  std::uint64_t);                                            \
  template std::size_t Simulation<dim>::replace_balls_by_clumps(                                             \
      const ClumpTemplate<dim> &, std::uint64_t,                                                             \
      const std::function<bool(const ParticleStore<dim> &, std::size_t)> &);                                 \
  template void                         Simulation<dim>::link_pebbles();                                     \
  template void                         Simulation<dim>::place_pebbles();                                    \
  template void                         Simulation<dim>::remove_pairs_within_clumps(PairIndex &) const;      \
  template double                       Simulation<dim>::move_clumps(double &);                              \
  template void                         Simulation<dim>::gather_clump_forces();                              \
  template Simulation<dim>::ClumpTotals Simulation<dim>::update_clump_velocities();                          \
  template void   Simulation<dim>::clump_time_step(const std::vector<double> &, const std::vector<double> &, \
                                                   double &) const;                                          \
  template void   Simulation<dim>::check_clumps() const;                                                     \
  template double Simulation<dim>::total_mass() const;                                                       \
  template Vector<dim>                   Simulation<dim>::linear_momentum() const;                           \
  template Simulation<dim>::ClumpTotals &Simulation<dim>::ClumpTotals::operator+=(const ClumpTotals &);
  DEMFEM_INSTANTIATE_CLUMPS(2)
  DEMFEM_INSTANTIATE_CLUMPS(3)
#undef DEMFEM_INSTANTIATE_CLUMPS
} // namespace dem
