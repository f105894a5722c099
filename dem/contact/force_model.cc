#include <dem/contact/contact_laws.h>
#include <dem/contact/force_model.h>
#include <dem/core/deterministic_reduction.h>

#include <algorithm>
#include <stdexcept>
#include <type_traits>

namespace dem
{
  namespace
  {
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

      ContactTotals particle_contacts(const ParticleStore<dim> &p, ContactList<dim> &c,
                                      const double dt, const bool energies,
                                      std::vector<Vector<dim>>   &force_sum,
                                      std::vector<Rotation<dim>> &moment_sum) const override
      {
        return energies ? pair_kernel<true>(p, c, dt, force_sum, moment_sum)
                        : pair_kernel<false>(p, c, dt, force_sum, moment_sum);
      }

      ContactTotals wall_contacts(const ParticleStore<dim> &p, const std::vector<Wall<dim>> &walls,
                                  WallContactList<dim> &c, const double dt,
                                  const bool energies) const override
      {
        return energies ? wall_kernel<true>(p, walls, c, dt) : wall_kernel<false>(p, walls, c, dt);
      }

      /// The kernels, with or without the energy terms (those of the laws'
      /// outputs are then dead code, left out by the compiler).
      template <bool energies>
      ContactTotals pair_kernel(const ParticleStore<dim> &p, ContactList<dim> &c, const double dt,
                                std::vector<Vector<dim>>   &force_sum,
                                std::vector<Rotation<dim>> &moment_sum) const
      {
        // The even blocks, then the odd ones (ContactList's comment): a block
        // writes to its own particles and those of the next block only.
        const std::size_t n_blocks = c.n_blocks();
        thread_local std::vector<ContactTotals> scratch; // kept: no allocation per step
        std::vector<ContactTotals> &partial = scratch;
        partial.assign(n_blocks, ContactTotals{});
        Vector<dim> *const   f_sum = force_sum.data();
        Rotation<dim> *const m_sum = moment_sum.data();
        // Block s of the first phase clears its particles' sums and those of
        // block s + 1 before it adds to them: the second phase adds to sums
        // already begun, nothing else writes to them.
#pragma omp parallel if (n_blocks > 1 && c.size() > parallel_threshold)
        for (std::size_t phase = 0; phase < 2; ++phase)
          {
#pragma omp for schedule(dynamic, 1)
            for (std::size_t s = phase; s < n_blocks; s += 2)
              {
                if (phase == 0)
                  for (std::size_t i = c.block_start[s], end = c.block_start[std::min(s + 2, n_blocks)];
                       i < end; ++i)
                    {
                      f_sum[i].setZero();
                      m_sum[i].setZero();
                    }
                partial[s] = pair_block<energies>(p, c, dt, c.block_start[s], c.block_start[s + 1],
                                                  f_sum, m_sum);
              }
          }
        ContactTotals total{};
        for (const auto &t : partial)
          total += t;
        return total;
      }

      /// The pairs of rows [row_begin, row_end), in list order, their forces
      /// and moments added to f_sum and m_sum.
      template <bool energies>
      ContactTotals pair_block(const ParticleStore<dim> &p, ContactList<dim> &c, const double dt,
                               const std::size_t row_begin, const std::size_t row_end,
                               Vector<dim> *const f_sum, Rotation<dim> *const m_sum) const
      {
        // Raw pointers in locals (not members read through `c` and `p`): the
        // stores of the loop (the touching flags are bytes, which may alias
        // anything) then do not make the compiler reload every array's
        // address for the next contact.
        const std::uint32_t *const row_start = c.pairs.row_start.data();
        const std::uint32_t *const column    = c.pairs.column.data();
        const Vector<dim> *const   position  = p.position.data();
        const Vector<dim> *const   velocity  = p.velocity.data();
        const Rotation<dim> *const spin      = p.spin.data();
        const double *const        radius    = p.radius.data();
        const double *const        mass      = p.mass.data();
        const double *const        inv_mass  = p.inverse_mass.data();
        const std::uint16_t *const material  = p.material.data();
        const std::uint8_t *const  fixed     = p.fixity.data();
        const std::uint8_t *const  bonded    = c.bonded.data();
        std::uint8_t *const        touching  = c.touching.data();
        Vector<dim> *const         shear     = c.shear_force.data();
        Rotation<dim> *const       rolling   = c.rolling_moment.data();
        Vector<dim> *const         force     = c.record_forces ? c.force.data() : nullptr;
        const PairEntry<Law> *const table    = particle_pairs_.data();
        const std::size_t           n_mat    = n_;
        const double                step     = dt;
        constexpr std::uint8_t translations = (1u << dim) - 1; // bits of fixity::translation
        ContactTotals t;
        for (std::size_t i = row_begin; i < row_end; ++i)
          {
            // The row's terms on i summed here, added to f_sum[i] at its end.
            Vector<dim>   f_i = Vector<dim>::Zero();
            Rotation<dim> m_i = Rotation<dim>::Zero();
            const Vector<dim>   x_i = position[i];
            const double        r_i = radius[i];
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
                in.relative_velocity =
                  (velocity[j] - velocity[i]) -
                  Dimension<dim>::cross(Rotation<dim>(l_i * spin[i] + l_j * spin[j]), n);
                // m_i m_j / (m_i + m_j), a body whose translations are all fixed
                // counting as infinitely heavy; the masses' own value if both are.
                const double inv = ((fixed[i] & translations) == translations ? 0.0 : inv_mass[i]) +
                                   ((fixed[j] & translations) == translations ? 0.0 : inv_mass[j]);
                in.effective_mass = inv > 0 ? 1.0 / inv : mass[i] * mass[j] / (mass[i] + mass[j]);
                if constexpr (Law::rolling)
                  in.relative_spin = spin[j] - spin[i];
                const auto &params = table[material[i] * n_mat + material[j]].parameters;
                const auto  out    = Law::evaluate(params, in, shear[k]);
                touching[k]        = 1;
                if (force)
                  force[k] = out.force_on_i;
                const Rotation<dim> nxf = Dimension<dim>::cross(n, out.force_on_i);
                Rotation<dim>       mi  = l_i * nxf;
                Rotation<dim>       mj  = l_j * nxf;
                add<energies>(t, out);
                if constexpr (Law::rolling)
                  {
                    const double f_n = Law::template stiffness<dim>(params, in.radius_i, in.radius_j).first * in.overlap;
                    const auto   r   = Law::template rolling_moment<dim>(params, in, f_n, rolling[k]);
                    mi += rolling[k];
                    mj -= rolling[k];
                    if constexpr (energies)
                      {
                        t.strain_energy += r.strain_energy;
                        t.slip_dissipation += r.slip_dissipation;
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

      template <bool energies>
      ContactTotals wall_kernel(const ParticleStore<dim> &p, const std::vector<Wall<dim>> &walls,
                                WallContactList<dim> &c, const double dt) const
      {
        return deterministic_sum<ContactTotals>(c.size(), [&](std::size_t begin,
                                                              std::size_t end) {
          // Array addresses in locals, as in pair_kernel().
          const Vector<dim> *const   position = p.position.data();
          const Vector<dim> *const   velocity = p.velocity.data();
          const Rotation<dim> *const spin     = p.spin.data();
          const double *const        radius   = p.radius.data();
          const double *const        mass     = p.mass.data();
          const std::uint16_t *const material = p.material.data();
          const std::uint32_t *const particle = c.particle.data();
          const std::uint32_t *const wall_of  = c.wall.data();
          std::uint8_t *const        touching = c.touching.data();
          Vector<dim> *const         shear    = c.shear_force.data();
          Rotation<dim> *const       rolling  = c.rolling_moment.data();
          Vector<dim> *const         force    = c.force.data();
          Vector<dim> *const         point    = c.contact_point.data();
          double *const              stiffness_n = c.normal_stiffness.data();
          const Wall<dim> *const     wall_list   = walls.data();
          const PairEntry<Law> *const table      = wall_pairs_.data();
          const std::size_t           n_mat      = n_;
          const double                step       = dt;
          ContactTotals t;
          for (std::size_t k = begin; k < end; ++k)
            {
              const std::uint32_t i    = particle[k];
              const Wall<dim>    &wall = wall_list[wall_of[k]];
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
              in.relative_velocity     = wall.velocity_at(x_c) -
                                     (velocity[i] +
                                      Dimension<dim>::cross(spin[i], Vector<dim>(l * in.normal)));
              in.effective_mass  = mass[i];
              in.relative_spin   = wall.spin - spin[i];
              const auto &params = table[material[i] * n_mat + wall.material].parameters;
              const auto  out    = Law::evaluate(params, in, shear[k]);
              touching[k]         = 1;
              force[k]            = out.force_on_i;
              point[k]    = x_c;
              stiffness_n[k] = out.normal_stiffness;
              add<energies>(t, out);
              if constexpr (Law::rolling)
                {
                  // The moment on the particle is gathered from the history.
                  const double f_n = Law::template stiffness<dim>(params, in.radius_i, wall_radius).first * u;
                  const auto   r   = Law::template rolling_moment<dim>(params, in, f_n, rolling[k]);
                  if constexpr (energies)
                    {
                      t.strain_energy += r.strain_energy;
                      t.slip_dissipation += r.slip_dissipation;
                    }
                }
            }
          return t;
        });
      }

      void add_contact_stiffness(const ParticleStore<dim> &p, const ContactList<dim> &c,
                                 const std::vector<Wall<dim>>  &walls,
                                 const WallContactList<dim> &wc, std::vector<double> &k_tran,
                                 std::vector<double> &k_rot) const override
      {
        for (std::size_t k = 0; k < c.size(); ++k)
          {
            if (c.bonded[k])
              continue; // the bond's stiffness is counted by add_bond_stiffness()
            const std::uint32_t i = c.pairs.row_of[k], j = c.pairs.column[k];
            const double dist  = (p.position[j] - p.position[i]).norm();
            const double u     = p.radius[i] + p.radius[j] - dist;
            // A pair of the neighbour list that does not touch yet may touch
            // before the next rebuild: count it with the law's reference stiffness.
            const auto &entry = particle_pairs_[p.material[i] * n_ + p.material[j]];
            const auto [kn, ks] =
              u > 0 ? stiffness(entry, u, p.radius[i], p.radius[j])
                    : Law::template reference_stiffness<dim>(entry.parameters, p.radius[i], p.radius[j]);
            k_tran[i] += kn + ks;
            k_tran[j] += kn + ks;
            k_rot[i] += ks * p.radius[i] * p.radius[i];
            k_rot[j] += ks * p.radius[j] * p.radius[j];
            if constexpr (Law::rolling)
              {
                const double kr = Law::template rolling_stiffness<dim>(entry.parameters, p.radius[i], p.radius[j]);
                k_rot[i] += kr;
                k_rot[j] += kr;
              }
          }
        for (std::size_t k = 0; k < wc.size(); ++k)
          {
            const std::uint32_t i    = wc.particle[k];
            const auto          prox = walls[wc.wall[k]].proximity(p.position[i]);
            const double        u    = p.radius[i] - prox.distance;
            if (!prox.found)
              continue;
            const auto &entry = wall_pairs_[p.material[i] * n_ + walls[wc.wall[k]].material];
            const auto [kn, ks] =
              u > 0 ? stiffness(entry, u, p.radius[i], wall_radius)
                    : Law::template reference_stiffness<dim>(entry.parameters, p.radius[i], wall_radius);
            k_tran[i] += kn + ks;
            k_rot[i] += ks * p.radius[i] * p.radius[i];
            if constexpr (Law::rolling)
              k_rot[i] += Law::template rolling_stiffness<dim>(entry.parameters, p.radius[i], wall_radius);
          }
      }

      std::pair<double, double> linear_stiffness(const std::uint16_t a, const std::uint16_t b,
                                                 const double r_a, const double r_b) const override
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

      double reference_stiffness(const std::uint16_t a, const std::uint16_t b, const double r_a,
                                 const double r_b, const bool b_is_wall) const override
      {
        const auto &entry = (b_is_wall ? wall_pairs_ : particle_pairs_)[a * n_ + b];
        if (!entry.error.empty())
          return 0;
        const auto [kn, ks] = Law::template reference_stiffness<dim>(
          entry.parameters, r_a, b_is_wall ? wall_radius : r_b);
        return kn + ks;
      }

      void check_pairs(const std::vector<std::uint16_t> &particle_materials,
                       const std::vector<std::uint16_t> &wall_materials) const override
      {
        for (const auto a : particle_materials)
          {
            if (a >= n_)
              throw std::invalid_argument("material index " + std::to_string(a) +
                                          " is not defined");
            for (const auto b : particle_materials)
              if (!particle_pairs_[a * n_ + b].error.empty())
                throw std::invalid_argument(particle_pairs_[a * n_ + b].error);
            for (const auto b : wall_materials)
              {
                if (b >= n_)
                  throw std::invalid_argument("wall material index " + std::to_string(b) +
                                              " is not defined");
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

      std::vector<Material>        materials_;
      std::size_t                  n_;
      std::vector<PairEntry<Law>>  particle_pairs_;
      std::vector<PairEntry<Law>>  wall_pairs_;
    };
  } // namespace

  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_force_model(const std::string           &law,
                                                    const std::vector<Material> &materials)
  {
    std::unique_ptr<ForceModel<dim>> model;
    for_each_contact_law([&](auto l) {
      using Law = decltype(l);
      if (law == Law::name)
        model = std::make_unique<ForceModelFor<dim, Law>>(materials);
    });
    if (!model)
      throw std::invalid_argument("unknown contact law '" + law + "' (expected one of " +
                                  contact_law_names() + ")");
    return model;
  }

  template std::unique_ptr<ForceModel<2>> make_force_model<2>(const std::string &,
                                                              const std::vector<Material> &);
  template std::unique_ptr<ForceModel<3>> make_force_model<3>(const std::string &,
                                                              const std::vector<Material> &);
} // namespace dem
