// The contact-force kernels (ForceModel's implementation for each contact law),
// compiled once per instruction set: dem/contact/force_model.cc and
// force_model_variants.cc include this file inside a namespace of their own,
// after every header it needs (contact_laws.h, force_model.h,
// deterministic_reduction.h, thread_shares.h, <algorithm>, <stdexcept>,
// <type_traits>), and force_model_variants.cc puts each copy under a
// `#pragma GCC target` of its instruction set. The library headers above are
// then compiled for the baseline processor; their inline functions, inlined
// into these kernels, take the kernels' instruction set, and their
// out-of-line copies, shared by every copy, run on any x86-64 processor
// (docs/adr/0012-kernel-dispatch.md). No include guard: included once per copy.

/// One table entry: the combined parameters, or why they cannot be combined.
template <typename Law>
struct PairEntry
{
  typename Law::PairParameters parameters{};
  std::string                  error;
};

template <int dim, typename Law>
class ForceModelFor final : public ForceModel<dim>
{
public:
  explicit ForceModelFor(std::vector<Material> materials)
      : materials_(std::move(materials)), n_(materials_.size())
  {
    for (auto &m : materials_)
      m.contact.fill_defaults(Law::entries());
    particle_pairs_.resize(n_ * n_);
    wall_pairs_.resize(n_ * n_);
    for (std::size_t a = 0; a < n_; ++a)
      for (std::size_t b = 0; b < n_; ++b)
        {
          fill(particle_pairs_[a * n_ + b], materials_[a], materials_[b], false);
          fill(wall_pairs_[a * n_ + b], materials_[a], materials_[b], true);
        }
  }

  const char *law_name() const override { return Law::name; }

  bool rolling() const override { return Law::rolling; }

  ContactTotals particle_contacts(const ParticleStore<dim> &p, ContactList<dim> &c, const double dt,
                                  const bool energies, std::vector<Vector<dim>> &force_sum,
                                  std::vector<Rotation<dim>> &moment_sum,
                                  const Vector<dim>          *gravity) const override
  {
    // Four kernels: with or without the energy terms, and with or without
    // the shares of a coupled model (their weights are then dead code).
    if (p.shared)
      return energies ? pair_kernel<true, true>(p, c, dt, force_sum, moment_sum, gravity)
                      : pair_kernel<false, true>(p, c, dt, force_sum, moment_sum, gravity);
    return energies ? pair_kernel<true, false>(p, c, dt, force_sum, moment_sum, gravity)
                    : pair_kernel<false, false>(p, c, dt, force_sum, moment_sum, gravity);
  }

  ContactTotals wall_contacts(const ParticleStore<dim> &p, std::vector<Wall<dim>> &walls,
                              WallContactList<dim> &c, const ContactList<dim> &pairs, const double dt,
                              const bool energies, std::vector<Vector<dim>> &force_sum,
                              std::vector<Rotation<dim>> &moment_sum) const override
  {
    if (p.shared)
      return energies ? wall_kernel<true, true>(p, walls, c, pairs, dt, force_sum, moment_sum)
                      : wall_kernel<false, true>(p, walls, c, pairs, dt, force_sum, moment_sum);
    return energies ? wall_kernel<true, false>(p, walls, c, pairs, dt, force_sum, moment_sum)
                    : wall_kernel<false, false>(p, walls, c, pairs, dt, force_sum, moment_sum);
  }

  /// The kernels, with or without the energy terms (those of the laws'
  /// outputs are then dead code, left out by the compiler).
  template <bool energies, bool weighted>
  ContactTotals pair_kernel(const ParticleStore<dim> &p, ContactList<dim> &c, const double dt,
                            std::vector<Vector<dim>> &force_sum, std::vector<Rotation<dim>> &moment_sum,
                            const Vector<dim> *gravity) const
  {
    // A block writes to its own particles and those of the next block
    // only (ContactList's comment; the order of the blocks below). Each
    // thread takes the blocks of its share (ContactList::thread_shares),
    // whose particles it also updates in the loops over particles.
    const std::size_t                       n_blocks = c.n_blocks();
    thread_local std::vector<ContactTotals> scratch; // kept: no allocation per step
    std::vector<ContactTotals>             &partial = scratch;
    partial.assign(n_blocks, ContactTotals{});
    Vector<dim> *const   f_sum     = force_sum.data();
    Rotation<dim> *const m_sum     = moment_sum.data();
    const auto           run_block = [&](const std::size_t s) {
      const bool even = s % 2 == 0;
      // An even block clears its particles' sums and those of block s + 1
      // before it adds to them: the odd blocks, which run after both even
      // neighbours, add to sums already begun; nothing else writes to them.
      if (even)
        for (std::size_t i = c.block_start[s], end = c.block_start[std::min(s + 2, n_blocks)]; i < end; ++i)
          {
            f_sum[i].setZero();
            m_sum[i].setZero();
          }
      if constexpr (Law::rolling)
        partial[s] = pair_block<energies, weighted>(p, c, dt, c.block_start[s], c.block_start[s + 1], f_sum,
                                                    m_sum);
      else
        partial[s] = pair_lanes<energies, weighted>(p, c, dt, c.block_start[s], c.block_start[s + 1], f_sum,
                                                    m_sum);
      // The particles of block k have their last pair term once blocks k
      // and k - 1 ran: block 0's after it, the others' after the odd one
      // of k and k - 1; their weight then.
      if (gravity && (!even || s == 0))
        for (std::size_t i = c.block_start[s], end = c.block_start[even ? 1 : std::min(s + 2, n_blocks)];
             i < end; ++i)
          if (!p.in_clump(i))
            f_sum[i] += p.mass[i] * *gravity;
    };
    // Each thread runs the blocks of its share (their particles are
    // those it updates in the loops over particles), then takes the end
    // of another share if that share's thread is behind (run_blocks());
    // each block's seconds and work measure the thread's speed.
    const auto &share  = c.thread_shares(omp_get_max_threads()).block;
    const int   shares = static_cast<int>(share.size()) - 1;
    schedule_.start(n_blocks);
#pragma omp parallel num_threads(shares) if (shares > 1 && c.size() > parallel_threshold)
    {
      const int thread = omp_get_thread_num();
      run_blocks(schedule_, share, n_blocks, thread, omp_get_num_threads(), [&](const std::size_t s) {
        const double start = omp_get_wtime();
        run_block(s);
        c.add_thread_work(thread, omp_get_wtime() - start, c.block_work(s));
      });
    }
    if (shares > 1 && c.size() > parallel_threshold)
      c.retune_shares(); // (the threads' speeds, measured above)
    ContactTotals total{};
    for (const auto &t : partial)
      total += t;
    return total;
  }

  /// The pairs of rows [row_begin, row_end), in list order, their forces
  /// and moments added to f_sum and m_sum.
  template <bool energies, bool weighted>
  ContactTotals pair_block(const ParticleStore<dim> &p, ContactList<dim> &c, const double dt,
                           const std::size_t row_begin, const std::size_t row_end, Vector<dim> *const f_sum,
                           Rotation<dim> *const m_sum) const
  {
    // Raw pointers in locals (not members read through `c` and `p`): the
    // stores of the loop (the touching flags are bytes, which may alias
    // anything) then do not make the compiler reload every array's
    // address for the next contact.
    const std::uint32_t *const  row_start    = c.pairs.row_start.data();
    const std::uint32_t *const  column       = c.pairs.column.data();
    const Vector<dim> *const    position     = p.position.data();
    const Vector<dim> *const    velocity     = p.velocity.data();
    const Rotation<dim> *const  spin         = p.spin.data();
    const double *const         radius       = p.radius.data();
    const double *const         mass         = p.mass.data();
    const double *const         inv_mass     = p.inverse_mass.data();
    const std::uint16_t *const  material     = p.material.data();
    const std::uint8_t *const   fixed        = p.fixity.data();
    const std::uint8_t *const   bonded       = c.bonded.data();
    const double *const         part_share   = p.share.data();
    std::uint8_t *const         touching     = c.touching.data();
    Vector<dim> *const          shear        = c.shear_force.data();
    Rotation<dim> *const        rolling      = c.rolling_moment.data();
    Vector<dim> *const          force        = c.record_forces ? c.force.data() : nullptr;
    const PairEntry<Law> *const table        = particle_pairs_.data();
    const std::size_t           n_mat        = n_;
    const double                step         = dt;
    constexpr std::uint8_t      translations = (1u << dim) - 1; // bits of fixity::translation
    ContactTotals               t;
    for (std::size_t i = row_begin; i < row_end; ++i)
      {
        // The row's terms on i summed here, added to f_sum[i] at its end.
        Vector<dim>       f_i = Vector<dim>::Zero();
        Rotation<dim>     m_i = Rotation<dim>::Zero();
        const Vector<dim> x_i = position[i];
        const double      r_i = radius[i];
        for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k)
          {
            const std::uint32_t j     = column[k];
            const Vector<dim>   d     = position[j] - x_i;
            const double        reach = r_i + radius[j];
            const double        dist2 = d.squaredNorm();
            // A pair held by an intact contact bond gets its force from the
            // bond kernel (dem/bonds/bond_forces.h), which then stands for
            // this law; the contact keeps no history meanwhile.
            if (dist2 >= reach * reach || bonded[k])
              {
                touching[k] = bonded[k] && dist2 < reach * reach;
                shear[k].setZero();
                if constexpr (Law::rolling)
                  rolling[k].setZero();
                if (force)
                  force[k].setZero();
                continue;
              }
            const double dist = std::sqrt(dist2);
            Vector<dim>  n    = Vector<dim>::Unit(0);
            if (dist > 0)
              n = d / dist;
            ContactInput<dim> in;
            in.normal   = n;
            in.overlap  = reach - dist;
            in.radius_i = r_i;
            in.radius_j = radius[j];
            in.dt       = step;
            // Contact point in the middle of the overlap; lever arms from each centre.
            const double l_i = r_i - 0.5 * in.overlap;
            const double l_j = radius[j] - 0.5 * in.overlap;
            // (v_j + w_j x (-l_j n)) - (v_i + w_i x (l_i n)) with the two
            // lever arms along n: one cross product.
            in.relative_velocity = (velocity[j] - velocity[i]) -
                                   Dimension<dim>::cross(Rotation<dim>(l_i * spin[i] + l_j * spin[j]), n);
            // m_i m_j / (m_i + m_j), a body whose translations are all fixed
            // counting as infinitely heavy; the masses' own value if both are.
            const double inv = ((fixed[i] & translations) == translations ? 0.0 : inv_mass[i]) +
                               ((fixed[j] & translations) == translations ? 0.0 : inv_mass[j]);
            in.effective_mass = inv > 0 ? 1.0 / inv : mass[i] * mass[j] / (mass[i] + mass[j]);
            // A coupled model's contact carries the mean share of its
            // particles; its history stays that of the whole contact, and
            // the dashpot sees the whole mass (the share divided out).
            const double weight = weighted ? 0.5 * (part_share[i] + part_share[j]) : 1.0;
            (void)weight;
            if constexpr (weighted)
              in.effective_mass /= weight;
            if constexpr (Law::rolling)
              in.relative_spin = spin[j] - spin[i];
            const auto &params = table[material[i] * n_mat + material[j]].parameters;
            auto        out    = Law::evaluate(params, in, shear[k]);
            if constexpr (weighted)
              scale(out, weight);
            touching[k] = 1;
            if (force)
              force[k] = out.force_on_i;
            const Rotation<dim> nxf = Dimension<dim>::cross(n, out.force_on_i);
            Rotation<dim>       mi  = l_i * nxf;
            Rotation<dim>       mj  = l_j * nxf;
            add<energies>(t, out);
            if constexpr (Law::rolling)
              {
                const double f_n = Law::template stiffness<dim>(params, in.radius_i, in.radius_j).first *
                                   in.overlap;
                const auto r = Law::template rolling_moment<dim>(params, in, f_n, rolling[k]);
                mi += weight * rolling[k];
                mj -= weight * rolling[k];
                if constexpr (energies)
                  {
                    t.strain_energy += weight * r.strain_energy;
                    t.slip_dissipation += weight * r.slip_dissipation;
                  }
              }
            f_i += out.force_on_i;
            m_i += mi;
            f_sum[j] -= out.force_on_i;
            m_sum[j] += mj;
          }
        f_sum[i] += f_i;
        m_sum[i] += m_i;
      }
    return t;
  }

  /// Pairs in contact per chunk of pair_lanes(): the chunk's inputs and
  /// outputs, as arrays of one number per pair, stay in the first-level
  /// cache.
  static constexpr std::size_t lanes = 64;
  static constexpr int         n_rot = n_rotations<dim>;
  /// How many pairs ahead pair_lanes() asks for a partner's data.
  static constexpr std::size_t prefetch_distance = 24;

  /// The chunk of pair_lanes(): the pairs' inputs, then their outputs.
  struct Lanes
  {
    std::uint32_t pair[lanes];         // index k in the pair list
    alignas(64) double d[dim][lanes];  // x_j - x_i
    alignas(64) double dv[dim][lanes]; // v_j - v_i
    alignas(64) double w_i[n_rot][lanes], w_j[n_rot][lanes];
    alignas(64) double r_i[lanes], r_j[lanes];
    alignas(64) double inv_mass[lanes]; // 1/m_i + 1/m_j, a fixed body counting 0
    alignas(64) double m_i[lanes], m_j[lanes];
    alignas(64) double c0[lanes], c1[lanes]; // Law::spring_constants
    alignas(64) double friction[lanes], beta_n[lanes], beta_s[lanes];
    alignas(64) double shear[dim][lanes]; // history in, new history out
    alignas(64) double f[dim][lanes];     // force on i
    alignas(64) double moment_i[n_rot][lanes], moment_j[n_rot][lanes];
    alignas(64) double magnitude[lanes];
    alignas(64) double strain[lanes], slip[lanes], dashpot[lanes];
    alignas(64) double weight[lanes]; // mean share of the two particles (coupled models)
  };

  /// w x r (a spin times a lever arm) and r x f (the moment of a force) on
  /// plain arrays, for the vector loop.
  DEMFEM_ALWAYS_INLINE static void spin_cross(const double *w, const double *r, double *out)
  {
    if constexpr (dim == 2)
      {
        out[0] = -w[0] * r[1];
        out[1] = w[0] * r[0];
      }
    else
      {
        out[0] = w[1] * r[2] - w[2] * r[1];
        out[1] = w[2] * r[0] - w[0] * r[2];
        out[2] = w[0] * r[1] - w[1] * r[0];
      }
  }

  DEMFEM_ALWAYS_INLINE static void moment_cross(const double *r, const double *f, double *out)
  {
    if constexpr (dim == 2)
      out[0] = r[0] * f[1] - r[1] * f[0];
    else
      spin_cross(r, f, out);
  }

  /**
   * pair_block() for the laws without rolling resistance, in passes over
   * chunks of up to `lanes` pairs in contact: find the pairs in contact
   * (clearing the history of the others), gather their inputs into
   * arrays, compute their forces in one loop without branches (each
   * choice of the law is computed both ways and selected, so the compiler
   * turns the loop into vector instructions, several pairs at a time),
   * then add the forces to the particles in list order. The formulas are
   * those of Law::evaluate() and update_shear_force(), term by term
   * (tests/dem/pair_kernel_test.cc compares the two).
   */
  template <bool energies, bool weighted>
  ContactTotals pair_lanes(const ParticleStore<dim> &p, ContactList<dim> &c, const double dt,
                           const std::size_t row_begin, const std::size_t row_end, Vector<dim> *const f_sum,
                           Rotation<dim> *const m_sum) const
  {
    const std::uint32_t *const  row_start    = c.pairs.row_start.data();
    const std::uint32_t *const  row_of       = c.pairs.row_of.data();
    const std::uint32_t *const  column       = c.pairs.column.data();
    const Vector<dim> *const    position     = p.position.data();
    const Vector<dim> *const    velocity     = p.velocity.data();
    const Rotation<dim> *const  spin         = p.spin.data();
    const double *const         radius       = p.radius.data();
    const double *const         mass         = p.mass.data();
    const double *const         inv_mass     = p.inverse_mass.data();
    const std::uint16_t *const  material     = p.material.data();
    const std::uint8_t *const   fixed        = p.fixity.data();
    const double *const         part_share   = p.share.data();
    const std::uint8_t *const   bonded       = c.bonded.data();
    std::uint8_t *const         touching     = c.touching.data();
    Vector<dim> *const          shear        = c.shear_force.data();
    Vector<dim> *const          force        = c.record_forces ? c.force.data() : nullptr;
    const PairEntry<Law> *const table        = particle_pairs_.data();
    const std::size_t           n_mat        = n_;
    const double                step         = dt;
    constexpr std::uint8_t      translations = (1u << dim) - 1; // bits of fixity::translation
    Lanes                       L; // on the stack (20 kB in 3D): no allocation per step
    ContactTotals               t;
    const std::size_t           k_end = row_start[row_end];
    for (std::size_t k = row_start[row_begin]; k < k_end;)
      {
        // 1. The next pairs in contact, up to `lanes` of them. Every pair's
        // history is cleared here; those in contact get their new one in
        // step 4. A pair held by an intact contact bond gets its force
        // from the bond kernel (dem/bonds/bond_forces.h), which then stands
        // for this law; the contact keeps no history meanwhile.
        std::size_t m = 0;
        for (; k < k_end && m < lanes; ++k)
          {
            const std::uint32_t i = row_of[k], j = column[k];
            {
              // The partner of a pair further on: its data on their way
              // from memory while these pairs are worked on.
              const std::uint32_t q = column[std::min(k + prefetch_distance, k_end - 1)];
              __builtin_prefetch(&position[q]);
              __builtin_prefetch(&velocity[q]);
              __builtin_prefetch(&spin[q]);
              __builtin_prefetch(&radius[q]);
              __builtin_prefetch(&mass[q]);
              __builtin_prefetch(&inv_mass[q]);
              __builtin_prefetch(&f_sum[q], 1);
              __builtin_prefetch(&m_sum[q], 1);
            }
            double dist2 = 0;
            for (int a = 0; a < dim; ++a)
              {
                const double d = position[j][a] - position[i][a];
                L.d[a][m]      = d;
                L.shear[a][m]  = shear[k][a];
                dist2 += d * d;
              }
            shear[k].setZero();
            if (force)
              force[k].setZero();
            const double   reach  = radius[i] + radius[j];
            const unsigned within = dist2 < reach * reach;
            touching[k]           = static_cast<std::uint8_t>(within);
            L.r_i[m]              = radius[i];
            L.r_j[m]              = radius[j];
            L.pair[m]             = static_cast<std::uint32_t>(k);
            // & of 0/1 integers, not &&: no branch on whether the pair
            // touches (a third of the candidates do not, in no pattern).
            m += within & static_cast<unsigned>(bonded[k] == 0);
          }
        // 2. Gather the rest of their inputs.
        for (std::size_t l = 0; l < m; ++l)
          {
            const std::uint32_t kk = L.pair[l];
            const std::uint32_t i = row_of[kk], j = column[kk];
            for (int a = 0; a < dim; ++a)
              L.dv[a][l] = velocity[j][a] - velocity[i][a];
            for (int a = 0; a < n_rot; ++a)
              {
                L.w_i[a][l] = spin[i][a];
                L.w_j[a][l] = spin[j][a];
              }
            // m_i m_j / (m_i + m_j), a body whose translations are all
            // fixed counting as infinitely heavy (the vector loop).
            L.inv_mass[l] = ((fixed[i] & translations) == translations ? 0.0 : inv_mass[i]) +
                            ((fixed[j] & translations) == translations ? 0.0 : inv_mass[j]);
            L.m_i[l]           = mass[i];
            L.m_j[l]           = mass[j];
            const auto &params = table[material[i] * n_mat + material[j]].parameters;
            const auto  cst    = Law::template spring_constants<dim>(params, L.r_i[l], L.r_j[l]);
            L.c0[l]            = cst[0];
            L.c1[l]            = cst[1];
            L.friction[l]      = params.friction;
            L.beta_n[l]        = params.normal_damping;
            L.beta_s[l]        = params.shear_damping;
            if constexpr (weighted)
              L.weight[l] = 0.5 * (part_share[i] + part_share[j]);
          }
          // 3. The forces, without branches.
#pragma GCC ivdep
        for (std::size_t l = 0; l < m; ++l)
          {
            double d[dim], dv[dim], s[dim];
            double dist2 = 0;
            for (int a = 0; a < dim; ++a)
              {
                d[a]  = L.d[a][l];
                dv[a] = L.dv[a][l];
                s[a]  = L.shear[a][l];
                dist2 += d[a] * d[a];
              }
            const double r_i = L.r_i[l], r_j = L.r_j[l];
            const double reach = r_i + r_j;
            const double dist  = std::sqrt(dist2);
            double       n[dim];
            for (int a = 0; a < dim; ++a)
              {
                const double q = d[a] / dist;
                n[a]           = dist > 0 ? q : (a == 0 ? 1.0 : 0.0);
              }
            const double u = reach - dist;
            // Contact point in the middle of the overlap; lever arms from
            // each centre: (v_j + w_j x (-l_j n)) - (v_i + w_i x (l_i n)).
            const double l_i = r_i - 0.5 * u;
            const double l_j = r_j - 0.5 * u;
            double       w[n_rot], wxn[dim], v[dim];
            for (int a = 0; a < n_rot; ++a)
              w[a] = l_i * L.w_i[a][l] + l_j * L.w_j[a][l];
            spin_cross(w, n, wxn);
            double v_n = 0;
            for (int a = 0; a < dim; ++a)
              {
                v[a] = dv[a] - wxn[a];
                v_n += v[a] * n[a]; // < 0 approaching
              }
            const double       inv     = L.inv_mass[l];
            const double       m_free  = 1.0 / inv;
            const double       m_fixed = L.m_i[l] * L.m_j[l] / (L.m_i[l] + L.m_j[l]);
            const double       m_c     = (inv > 0 ? m_free : m_fixed) / (weighted ? L.weight[l] : 1.0);
            const NormalSpring spring  = Law::normal_spring(L.c0[l], L.c1[l], r_i, r_j, u);
            const double       k_s     = spring.shear_stiffness;
            const double       c_n     = dashpot_coefficient(L.beta_n[l], m_c, spring.normal_stiffness);
            const double       f_dash  = -c_n * v_n;
            double             f[dim];
            for (int a = 0; a < dim; ++a)
              f[a] = -(spring.force + f_dash) * n[a];
            double dashpot = c_n * v_n * v_n * step;
            // Shear (update_shear_force): the history turned into the
            // tangent plane with its magnitude kept, then the increment.
            double v_t[dim], proj[dim];
            double old2 = 0, s_n = 0;
            for (int a = 0; a < dim; ++a)
              {
                v_t[a] = v[a] - v_n * n[a];
                old2 += s[a] * s[a];
                s_n += s[a] * n[a];
              }
            double new2 = 0;
            for (int a = 0; a < dim; ++a)
              {
                proj[a] = s[a] - s_n * n[a];
                new2 += proj[a] * proj[a];
              }
            const double keep = std::sqrt(old2 / new2);
            double       s_old[dim], s_trial[dim];
            double       trial2 = 0;
            for (int a = 0; a < dim; ++a)
              {
                const double turned = new2 == 0.0 ? 0.0 : proj[a] * keep;
                s_old[a]            = old2 == 0.0 ? s[a] : turned;
                s_trial[a]          = s_old[a] + k_s * step * v_t[a];
                trial2 += s_trial[a] * s_trial[a];
              }
            const double limit = L.friction[l] * spring.force;
            const bool   slips = trial2 > limit * limit;
            const double scale = limit / std::sqrt(trial2);
            const double c_s   = dashpot_coefficient(L.beta_s[l], m_c, k_s);
            double       s_new[dim];
            double       slip = 0, dash_work = 0, s2 = 0;
            for (int a = 0; a < dim; ++a)
              {
                s_new[a] = slips ? s_trial[a] * scale : s_trial[a];
                slip += (s_old[a] + s_new[a]) * (s_trial[a] - s_new[a]);
                const double dash = c_s * v_t[a];
                dash_work += dash * v_t[a];
                f[a] += slips ? s_new[a] : s_new[a] + dash;
                s2 += s_new[a] * s_new[a];
              }
            dashpot += slips ? 0.0 : dash_work * step;
            // A coupled model's share of the contact (the history is the
            // whole contact's).
            const double weight = weighted ? L.weight[l] : 1.0;
            if constexpr (weighted)
              for (int a = 0; a < dim; ++a)
                f[a] *= weight;
            double nxf[n_rot];
            moment_cross(n, f, nxf);
            for (int a = 0; a < dim; ++a)
              {
                L.f[a][l]     = f[a];
                L.shear[a][l] = s_new[a];
              }
            for (int a = 0; a < n_rot; ++a)
              {
                L.moment_i[a][l] = l_i * nxf[a];
                L.moment_j[a][l] = l_j * nxf[a];
              }
            L.magnitude[l] = weight * std::sqrt(spring.force * spring.force + s2);
            if constexpr (energies)
              {
                L.strain[l]  = weight * (spring.strain_energy + s2 / (2.0 * k_s));
                L.slip[l]    = weight * (slips ? 0.5 * slip / k_s : 0.0);
                L.dashpot[l] = weight * dashpot;
              }
          }
        // 4. Scatter, in list order (what fixes the order of the terms).
        for (std::size_t l = 0; l < m; ++l)
          {
            const std::uint32_t k = L.pair[l];
            const std::uint32_t i = row_of[k], j = column[k];
            for (int a = 0; a < dim; ++a)
              {
                shear[k][a] = L.shear[a][l];
                f_sum[i][a] += L.f[a][l];
                f_sum[j][a] -= L.f[a][l];
              }
            if (force)
              for (int a = 0; a < dim; ++a)
                force[k][a] = L.f[a][l];
            for (int a = 0; a < n_rot; ++a)
              {
                m_sum[i][a] += L.moment_i[a][l];
                m_sum[j][a] += L.moment_j[a][l];
              }
            t.force_sum += L.magnitude[l];
            if constexpr (energies)
              {
                t.strain_energy += L.strain[l];
                t.slip_dissipation += L.slip[l];
                t.dashpot_dissipation += L.dashpot[l];
              }
          }
        t.n_touching += m;
      }
    return t;
  }

  /// A wall's load from the contacts of one block.
  struct WallLoad
  {
    Vector<dim>   force            = Vector<dim>::Zero();
    Rotation<dim> moment           = Rotation<dim>::Zero();
    double        radial_load      = 0;
    double        normal_stiffness = 0;
    double        normal_damping   = 0;
    std::size_t   n_contacts       = 0;
  };

  template <bool energies, bool weighted>
  ContactTotals wall_kernel(const ParticleStore<dim> &p, std::vector<Wall<dim>> &walls,
                            WallContactList<dim> &c, const ContactList<dim> &pairs, const double dt,
                            std::vector<Vector<dim>> &force_sum, std::vector<Rotation<dim>> &moment_sum) const
  {
    const std::size_t n_blocks = c.n_blocks(), n_walls = walls.size();
    if (n_blocks != pairs.n_blocks())
      throw std::logic_error("the wall contacts are not cut along the pair kernel's blocks "
                             "(WallContactList::index_blocks())");
    // Kept between calls: no allocation per step.
    thread_local std::vector<ContactTotals> totals_scratch;
    thread_local std::vector<WallLoad>      load_scratch;
    std::vector<ContactTotals>             &block_totals = totals_scratch;
    std::vector<WallLoad>                  &block_loads  = load_scratch;
    block_totals.assign(n_blocks, ContactTotals{});
    block_loads.assign(n_blocks * n_walls, WallLoad{});

    const auto run_block = [&](const std::size_t s) {
      // Array addresses in locals, as in pair_kernel().
      const Vector<dim> *const    position    = p.position.data();
      const Vector<dim> *const    velocity    = p.velocity.data();
      const Rotation<dim> *const  spin        = p.spin.data();
      const double *const         radius      = p.radius.data();
      const double *const         mass        = p.mass.data();
      const double *const         part_share  = p.share.data();
      const std::uint16_t *const  material    = p.material.data();
      const std::uint32_t *const  particle    = c.particle.data();
      const std::uint32_t *const  wall_of     = c.wall.data();
      std::uint8_t *const         touching    = c.touching.data();
      Vector<dim> *const          shear       = c.shear_force.data();
      Rotation<dim> *const        rolling     = c.rolling_moment.data();
      Vector<dim> *const          force       = c.force.data();
      Vector<dim> *const          point       = c.contact_point.data();
      double *const               stiffness_n = c.normal_stiffness.data();
      Vector<dim> *const          f_sum       = force_sum.data();
      Rotation<dim> *const        m_sum       = moment_sum.data();
      const Wall<dim> *const      wall_list   = walls.data();
      WallLoad *const             load        = block_loads.data() + s * n_walls;
      const PairEntry<Law> *const table       = wall_pairs_.data();
      const std::size_t           n_mat       = n_;
      const double                step        = dt;
      ContactTotals               t;
      for (std::size_t k = c.block_start[s]; k < c.block_start[s + 1]; ++k)
        {
          const std::uint32_t i    = particle[k];
          const std::uint32_t w    = wall_of[k];
          const Wall<dim>    &wall = wall_list[w];
          const auto          prox = wall.proximity(position[i]);
          const double        u    = radius[i] - prox.distance;
          if (!prox.found || u <= 0)
            {
              touching[k] = 0;
              shear[k].setZero();
              if constexpr (Law::rolling)
                rolling[k].setZero();
              force[k].setZero();
              stiffness_n[k] = 0;
              continue;
            }
          ContactInput<dim> in;
          in.normal                = -prox.normal; // from the particle towards the wall
          in.overlap               = u;
          in.radius_i              = radius[i];
          in.radius_j              = wall_radius;
          in.dt                    = step;
          const double      l      = radius[i] - 0.5 * u;
          const Vector<dim> x_c    = position[i] + l * in.normal;
          const Vector<dim> v_wall = wall.velocity_at(x_c);
          in.relative_velocity     = v_wall -
                                 (velocity[i] + Dimension<dim>::cross(spin[i], Vector<dim>(l * in.normal)));
          // A coupled model's particle: its share of the contact, the
          // dashpot on its whole mass.
          const double weight = weighted ? part_share[i] : 1.0;
          in.effective_mass   = weighted ? mass[i] / weight : mass[i];
          in.relative_spin    = wall.spin - spin[i];
          const auto &params  = table[material[i] * n_mat + wall.material].parameters;
          auto        out     = Law::evaluate(params, in, shear[k]);
          if constexpr (weighted)
            scale(out, weight);
          const Vector<dim> &f = out.force_on_i;
          touching[k]          = 1;
          force[k]             = f;
          point[k]             = x_c;
          stiffness_n[k]       = out.normal_stiffness;
          add<energies>(t, out);
          // The particle's sums (its other terms are in: pairs, bonds,
          // gravity) and the wall's load.
          f_sum[i] += f;
          m_sum[i] += Dimension<dim>::cross(Vector<dim>(x_c - position[i]), f);
          WallLoad &l_w = load[w];
          l_w.force -= f;
          l_w.radial_load -= f.dot(wall.outward_radial(x_c));
          l_w.normal_stiffness += out.normal_stiffness;
          l_w.normal_damping += out.normal_damping;
          ++l_w.n_contacts;
          l_w.moment += Dimension<dim>::cross(Vector<dim>(x_c - wall.centre), Vector<dim>(-f));
          if constexpr (energies)
            t.wall_work += f.dot(v_wall) * step;
          if constexpr (Law::rolling)
            {
              // The moment on the particle is gathered from the history.
              const double f_n = Law::template stiffness<dim>(params, in.radius_i, wall_radius).first * u;
              const auto   r   = Law::template rolling_moment<dim>(params, in, f_n, rolling[k]);
              if constexpr (energies)
                {
                  t.strain_energy += weight * r.strain_energy;
                  t.slip_dissipation += weight * r.slip_dissipation;
                }
              m_sum[i] += weight * rolling[k];
              l_w.moment -= weight * rolling[k];
              if constexpr (energies)
                t.wall_work += weight * rolling[k].dot(wall.spin) * step;
            }
        }
      block_totals[s] = t;
    };
    // Each thread the blocks of its share, whose particles it owns: no
    // two threads add to the same particle.
    const auto &share  = pairs.thread_shares(omp_get_max_threads()).block;
    const int   shares = static_cast<int>(share.size()) - 1;
#pragma omp parallel num_threads(shares) if (shares > 1 && p.size() > parallel_threshold)
    for (int t = omp_get_thread_num(); t < shares; t += omp_get_num_threads())
      for (std::size_t s = share[t]; s < share[t + 1]; ++s)
        run_block(s);

    ContactTotals total{};
    for (const auto &t : block_totals)
      total += t;
    for (std::size_t w = 0; w < n_walls; ++w)
      {
        Wall<dim> &wall       = walls[w];
        wall.force            = Vector<dim>::Zero();
        wall.moment           = Rotation<dim>::Zero();
        wall.radial_load      = 0;
        wall.normal_stiffness = 0;
        wall.normal_damping   = 0;
        wall.n_contacts       = 0;
        for (std::size_t s = 0; s < n_blocks; ++s)
          {
            const WallLoad &l = block_loads[s * n_walls + w];
            wall.force += l.force;
            wall.moment += l.moment;
            wall.radial_load += l.radial_load;
            wall.normal_stiffness += l.normal_stiffness;
            wall.normal_damping += l.normal_damping;
            wall.n_contacts += l.n_contacts;
          }
      }
    return total;
  }

  void add_contact_stiffness(const ParticleStore<dim> &p, const ContactList<dim> &c,
                             const std::vector<Wall<dim>> &walls, const WallContactList<dim> &wc,
                             std::vector<double> &k_tran, std::vector<double> &k_rot) const override
  {
    // Each particle's sums take their terms in the order of the pair
    // list, then of the wall list, whatever the number of threads: the
    // partners of block s's rows lie in blocks s and s + 1
    // (ContactList), so a particle of block s gets the terms of block
    // s - 1 (pass 1, the partners beyond each block), then those of its
    // own block (pass 2, rows and partners inside it), then its walls'.
    const std::size_t n = p.size();
    const bool blocked  = c.n_blocks() > 0 && c.block_start.back() == n && wc.n_blocks() == c.n_blocks();
    if (c.pairs.row_start.empty() && wc.size() == 0)
      return;
    const std::size_t n_blocks = blocked ? c.n_blocks() : 1;
    const auto row_begin = [&](const std::size_t s) -> std::size_t { return blocked ? c.block_start[s] : 0; };
    const auto row_end   = [&](const std::size_t s) -> std::size_t {
      return blocked ? c.block_start[s + 1] : (c.pairs.row_start.empty() ? 0 : c.pairs.row_start.size() - 1);
    };
    // The stiffness terms of pair k, added to the ends `to_i`, `to_j`.
    const auto add_pair = [&](const std::size_t k, const bool to_i, const bool to_j) {
      if (c.bonded[k])
        return; // the bond's stiffness is counted by add_bond_stiffness()
      const std::uint32_t i = c.pairs.row_of[k], j = c.pairs.column[k];
      const double        dist = (p.position[j] - p.position[i]).norm();
      const double        u    = p.radius[i] + p.radius[j] - dist;
      // A pair of the neighbour list that does not touch yet may touch
      // before the next rebuild: count it with the law's reference stiffness.
      const auto &entry = particle_pairs_[p.material[i] * n_ + p.material[j]];
      auto [kn, ks]     = u > 0 ? stiffness(entry, u, p.radius[i], p.radius[j])
                                : Law::template reference_stiffness<dim>(entry.parameters, p.radius[i],
                                                                     p.radius[j]);
      double kr         = 0;
      if constexpr (Law::rolling)
        kr = Law::template rolling_stiffness<dim>(entry.parameters, p.radius[i], p.radius[j]);
      if (p.shared)
        {
          // The contact's share in a coupled model, as in the kernels.
          const double weight = 0.5 * (p.share[i] + p.share[j]);
          kn *= weight;
          ks *= weight;
          kr *= weight;
        }
      if (to_i)
        {
          k_tran[i] += kn + ks;
          k_rot[i] += ks * p.radius[i] * p.radius[i];
          if constexpr (Law::rolling)
            k_rot[i] += kr;
        }
      if (to_j)
        {
          k_tran[j] += kn + ks;
          k_rot[j] += ks * p.radius[j] * p.radius[j];
          if constexpr (Law::rolling)
            k_rot[j] += kr;
        }
    };
    const bool parallel = blocked && c.size() > parallel_threshold;
    if (blocked)
#pragma omp parallel for schedule(static) if (parallel)
      for (std::size_t s = 0; s < n_blocks; ++s)
        for (std::size_t k = c.pairs.row_start[row_begin(s)]; k < c.pairs.row_start[row_end(s)]; ++k)
          if (c.pairs.column[k] >= row_end(s))
            add_pair(k, false, true);
    const std::size_t n_pair_rows = c.pairs.row_start.empty() ? 0 : c.pairs.row_start.size() - 1;
#pragma omp          parallel for schedule(static) if (parallel)
    for (std::size_t s = 0; s < n_blocks; ++s)
      {
                 if (n_pair_rows > 0)
          for (std::size_t k = c.pairs.row_start[row_begin(s)]; k < c.pairs.row_start[row_end(s)]; ++k)
            add_pair(k, true, !blocked || c.pairs.column[k] < row_end(s));
        const std::size_t w_begin = blocked ? wc.block_start[s] : 0;
                 const std::size_t w_end   = blocked ? wc.block_start[s + 1] : wc.size();
                 for (std::size_t k = w_begin; k < w_end; ++k)
          {
                     const std::uint32_t i    = wc.particle[k];
                     const auto          prox = walls[wc.wall[k]].proximity(p.position[i]);
                     const double        u    = p.radius[i] - prox.distance;
                     if (!prox.found)
              continue;
            const auto &entry   = wall_pairs_[p.material[i] * n_ + walls[wc.wall[k]].material];
                     const auto [kn, ks] = u > 0 ? stiffness(entry, u, p.radius[i], wall_radius)
                                                 : Law::template reference_stiffness<dim>(entry.parameters,
                                                                                 p.radius[i], wall_radius);
                     const double weight = p.shared ? p.share[i] : 1.0;
                     k_tran[i] += weight * (kn + ks);
                     k_rot[i] += weight * ks * p.radius[i] * p.radius[i];
                     if constexpr (Law::rolling)
              k_rot[i] += weight *
                          Law::template rolling_stiffness<dim>(entry.parameters, p.radius[i], wall_radius);
          }
      }
  }

  std::pair<double, double> linear_stiffness(const std::uint16_t a, const std::uint16_t b, const double r_a,
                                                      const double r_b) const override
  {
    if constexpr (std::is_base_of_v<LinearLaw, Law>)
      {
                 const auto &entry = particle_pairs_[a * n_ + b];
                 if (!entry.error.empty())
          throw std::invalid_argument(entry.error);
        return Law::template stiffness<dim>(entry.parameters, r_a, r_b);
      }
    else
      throw std::invalid_argument(std::string("the contact law '") + Law::name +
                                           "' has no linear springs (contact bonds need linear or "
                                                    "rrlinear)");
  }

  double reference_stiffness(const std::uint16_t a, const std::uint16_t b, const double r_a, const double r_b,
                                      const bool b_is_wall) const override
  {
    const auto &entry = (b_is_wall ? wall_pairs_ : particle_pairs_)[a * n_ + b];
    if (!entry.error.empty())
      return 0;
    const auto [kn, ks] = Law::template reference_stiffness<dim>(entry.parameters, r_a,
                                                                 b_is_wall ? wall_radius : r_b);
    return kn + ks;
  }

  void check_pairs(const std::vector<std::uint16_t> &particle_materials,
                            const std::vector<std::uint16_t> &wall_materials) const override
  {
    for (const auto a : particle_materials)
      {
                 if (a >= n_)
          throw std::invalid_argument("material index " + std::to_string(a) + " is not defined");
        for (const auto b : particle_materials)
          if (!particle_pairs_[a * n_ + b].error.empty())
            throw std::invalid_argument(particle_pairs_[a * n_ + b].error);
        for (const auto b : wall_materials)
          {
                     if (b >= n_)
              throw std::invalid_argument("wall material index " + std::to_string(b) + " is not defined");
            if (!wall_pairs_[a * n_ + b].error.empty())
              throw std::invalid_argument(wall_pairs_[a * n_ + b].error);
          }
      }
  }

private:
           static void fill(PairEntry<Law> &e, const Material &a, const Material &b, const bool wall)
  {
             try
      {
                 e.parameters = Law::combine(a, b, wall);
      }
             catch (const std::exception &x)
      {
                 e.error = std::string(Law::name) + " law: " + x.what();
      }
  }

           /// Tangent stiffnesses at overlap u, through the law itself (no history change).
  std::pair<double, double> stiffness(const PairEntry<Law> &e, const double u, const double r_i,
                                               const double r_j) const
  {
             ContactInput<dim> in{};
             in.normal            = Vector<dim>::Unit(0);
             in.overlap           = u;
             in.relative_velocity = Vector<dim>::Zero();
             in.effective_mass    = 1;
             in.radius_i          = r_i;
             in.radius_j          = r_j;
             in.dt                = 0;
             Vector<dim> shear    = Vector<dim>::Zero();
             const auto  out      = Law::evaluate(e.parameters, in, shear);
             return {out.normal_stiffness, out.shear_stiffness};
  }

  /// A contact's output times a coupled model's share of it.
  static void scale(ContactOutput<dim> &out, const double weight)
  {
             out.force_on_i *= weight;
             out.strain_energy *= weight;
             out.slip_dissipation *= weight;
             out.dashpot_dissipation *= weight;
             out.normal_stiffness *= weight;
             out.shear_stiffness *= weight;
             out.normal_damping *= weight;
             out.force_magnitude *= weight;
  }

  template <bool energies>
  static void add(ContactTotals &t, const ContactOutput<dim> &out)
  {
             if constexpr (energies)
      {
                 t.strain_energy += out.strain_energy;
                 t.slip_dissipation += out.slip_dissipation;
                 t.dashpot_dissipation += out.dashpot_dissipation;
      }
    t.force_sum += out.force_magnitude;
             ++t.n_touching;
  }

  std::vector<Material>       materials_;
  std::size_t                 n_;
  std::vector<PairEntry<Law>> particle_pairs_;
  std::vector<PairEntry<Law>> wall_pairs_;
  /// Which of the pair kernel's blocks are claimed and done (run_blocks()).
  mutable BlockSchedule schedule_;
};

/// The force model of contact law `law` with these kernels; null for an
/// unknown law.
template <int dim>
std::unique_ptr<ForceModel<dim>> make_model(const std::string &law, const std::vector<Material> &materials)
{
  std::unique_ptr<ForceModel<dim>> model;
  for_each_contact_law([&](auto l) {
    using Law = decltype(l);
    if (law == Law::name)
      model = std::make_unique<ForceModelFor<dim, Law>>(materials);
  });
  return model;
}
