#include <dem/bonds/bond_forces.h>
#include <dem/contact/contact_state.h>
#include <dem/core/deterministic_reduction.h>

#include <cmath>

namespace dem
{
  namespace
  {
    /// Geometry and relative motion of the two ends of a bond during the step.
    template <int dim>
    struct BondKinematics
    {
      Vector<dim>   normal;                // from i to j
      double        overlap;               // r_i + r_j - distance (< 0: a gap) [m]
      double        lever_i, lever_j;      // centre to contact point [m]
      Vector<dim>   relative_displacement; // of j relative to i at the contact point [m]
      Rotation<dim> relative_rotation;     // of j relative to i [rad]
    };

    template <int dim>
    BondKinematics<dim> kinematics(const ParticleStore<dim> &p, const std::uint32_t i, const std::uint32_t j,
                                   const double dt)
    {
      BondKinematics<dim> k;
      const Vector<dim>   d    = p.position[j] - p.position[i];
      const double        dist = d.norm();
      k.normal                 = dist > 0 ? Vector<dim>(d / dist) : Vector<dim>::Unit(0);
      k.overlap                = p.radius[i] + p.radius[j] - dist;
      // The contact point in the middle of the gap (or overlap), as for contacts.
      k.lever_i = p.radius[i] - 0.5 * k.overlap;
      k.lever_j = p.radius[j] - 0.5 * k.overlap;
      const Vector<dim> v_rel =
          (p.velocity[j] + Dimension<dim>::cross(p.spin[j], Vector<dim>(-k.lever_j * k.normal))) -
          (p.velocity[i] + Dimension<dim>::cross(p.spin[i], Vector<dim>(k.lever_i * k.normal)));
      k.relative_displacement = v_rel * dt;
      k.relative_rotation     = (p.spin[j] - p.spin[i]) * dt;
      return k;
    }

    /// Moments on i and j of the force f on i acting at the contact point.
    template <int dim>
    void set_force(BondList<dim> &bonds, const std::size_t b, const BondKinematics<dim> &k,
                   const Vector<dim> &f)
    {
      const Rotation<dim> nxf = Dimension<dim>::cross(k.normal, f);
      bonds.force[b]          = f;
      bonds.moment_i[b]       = k.lever_i * nxf;
      bonds.moment_j[b]       = k.lever_j * nxf;
    }

    template <int dim>
    void clear_force(BondList<dim> &bonds, const std::size_t b)
    {
      bonds.force[b].setZero();
      bonds.moment_i[b].setZero();
      bonds.moment_j[b].setZero();
    }

    /// A parallel bond (see compute_bond_forces()).
    template <int dim>
    void parallel_bond(BondList<dim> &bonds, const std::size_t b, const BondKinematics<dim> &k, BondTotals &t)
    {
      const Vector<dim> &n   = k.normal;
      const double       r   = bonds.radius[b];
      const double       a   = Dimension<dim>::bond_area(r);
      const double       in  = Dimension<dim>::bond_inertia(r);
      const double       kn  = bonds.normal_stiffness[b];
      const double       ks  = bonds.shear_stiffness[b];
      const double       mcf = bonds.moment_factor[b];

      // Increments of the step (PFC: dF_n = kn A du_n, dF_s = -ks A du_s on j,
      // dM_b = -kn I dtheta_b, dM_t = -ks J dtheta_t on j; here the state is
      // that on i, so the signs flip).
      const double du_n = k.relative_displacement.dot(n);
      double      &f_n  = bonds.normal_force[b];
      f_n += kn * a * du_n;
      Vector<dim> &f_s = bonds.shear_force[b];
      f_s              = rotate_into_tangent_plane(f_s, n);
      f_s += ks * a * tangential(k.relative_displacement, n);
      Rotation<dim> &m_b   = bonds.bending_moment[b];
      double         twist = 0, polar = 0;
      if constexpr (dim == 3)
        {
          m_b = rotate_into_tangent_plane(Vector<3>(m_b), n);
          m_b += kn * in * tangential(Vector<3>(k.relative_rotation), n);
          polar = Dimension<dim>::bond_polar_inertia(r);
          bonds.twisting_moment[b] += ks * polar * k.relative_rotation.dot(n);
          twist = bonds.twisting_moment[b];
        }
      else
        m_b += kn * in * k.relative_rotation;

      // Largest normal and shear stresses at the rim of the bond.
      const double sigma_n = f_n / a; // tension positive
      const double sigma   = sigma_n + mcf * m_b.norm() * r / in;
      double       tau     = f_s.norm() / a;
      if constexpr (dim == 3)
        tau += mcf * std::abs(twist) * r / polar;
      double energy = f_n * f_n / (2 * kn * a) + f_s.squaredNorm() / (2 * ks * a) +
                      m_b.squaredNorm() / (2 * kn * in);
      if constexpr (dim == 3)
        energy += twist * twist / (2 * ks * polar);

      BreakageMode mode = BreakageMode::none;
      if (sigma > bonds.tensile_strength[b])
        mode = BreakageMode::tension;
      else if (tau > bonds.shear_strength[b] - sigma_n * bonds.friction_tangent[b])
        mode = BreakageMode::shear;
      if (mode != BreakageMode::none)
        {
          bonds.state[b] = bond_state::breaking;
          bonds.mode[b]  = mode;
          clear_force(bonds, b);
          t.released_energy += energy;
          ++t.n_broken;
          return;
        }
      const Vector<dim> f = f_n * n + f_s;
      set_force(bonds, b, k, f);
      bonds.moment_i[b] += m_b;
      bonds.moment_j[b] -= m_b;
      if constexpr (dim == 3)
        {
          bonds.moment_i[b] += twist * n;
          bonds.moment_j[b] -= twist * n;
        }
      t.strain_energy += energy;
      t.force_sum += f.norm();
      ++t.n_loaded;
    }

    /// A contact bond (see compute_bond_forces()).
    template <int dim>
    void contact_bond(BondList<dim> &bonds, const std::size_t b, const BondKinematics<dim> &k, BondTotals &t)
    {
      const Vector<dim> &n  = k.normal;
      const double       kn = bonds.normal_stiffness[b];
      const double       ks = bonds.shear_stiffness[b];
      // The linear normal spring, in tension too (compression positive here),
      // with its own stiffness in compression.
      const double shortening  = k.overlap - bonds.reference_overlap[b];
      const double k_normal    = shortening > 0 ? bonds.compression_stiffness[b] : kn;
      const double compression = k_normal * shortening;
      bonds.normal_force[b]    = -compression;
      Vector<dim> &f_s         = bonds.shear_force[b];
      f_s                      = rotate_into_tangent_plane(f_s, n);
      f_s += ks * tangential(k.relative_displacement, n); // no slip while bonded
      const double energy = 0.5 * k_normal * shortening * shortening + f_s.squaredNorm() / (2 * ks);

      BreakageMode mode = BreakageMode::none;
      if (-compression > bonds.tensile_strength[b])
        mode = BreakageMode::tension;
      else if (f_s.norm() > bonds.shear_strength[b])
        mode = BreakageMode::shear;
      if (mode == BreakageMode::none)
        {
          set_force(bonds, b, k, Vector<dim>(-compression * n + f_s));
          t.strain_energy += energy;
          t.force_sum += std::sqrt(compression * compression + f_s.squaredNorm());
          ++t.n_loaded;
          return;
        }
      bonds.state[b] = bond_state::breaking;
      bonds.mode[b]  = mode;
      ++t.n_broken;
      if (mode == BreakageMode::shear && k.overlap > 0)
        {
          // The ordinary linear contact takes over at once with the bond's shear force.
          const double f_contact = kn * k.overlap;
          set_force(bonds, b, k, Vector<dim>(-f_contact * n + f_s));
          // What the contact keeps is held by the pair in this step (counted
          // here, as the contact law skipped the pair) and by the contact from
          // the next step on.
          const double kept = f_contact * f_contact / (2 * kn) + f_s.squaredNorm() / (2 * ks);
          t.strain_energy += kept;
          t.released_energy += energy - kept;
        }
      else
        {
          clear_force(bonds, b);
          t.released_energy += energy;
        }
    }
  } // namespace

  template <int dim>
  BondTotals compute_bond_forces(const ParticleStore<dim> &particles, BondList<dim> &bonds, const double dt)
  {
    return deterministic_sum<BondTotals>(bonds.size(), [&](std::size_t begin, std::size_t end) {
      BondTotals t;
      for (std::size_t b = begin; b < end; ++b)
        {
          if (bonds.state[b] != bond_state::intact)
            {
              clear_force(bonds, b);
              continue;
            }
          const auto k = kinematics(particles, bonds.particle_i[b], bonds.particle_j[b], dt);
          if (bonds.kind[b] == BondKind::parallel)
            parallel_bond(bonds, b, k, t);
          else
            contact_bond(bonds, b, k, t);
        }
      return t;
    });
  }

  template <int dim>
  void add_bond_stiffness(const ParticleStore<dim> &p, const BondList<dim> &bonds,
                          std::vector<double> &k_tran, std::vector<double> &k_rot)
  {
    for (std::size_t b = 0; b < bonds.size(); ++b)
      {
        if (bonds.state[b] != bond_state::intact)
          continue;
        const std::uint32_t i = bonds.particle_i[b], j = bonds.particle_j[b];
        const double        u   = p.radius[i] + p.radius[j] - (p.position[j] - p.position[i]).norm();
        const double        l_i = p.radius[i] - 0.5 * u, l_j = p.radius[j] - 0.5 * u;
        double              kn = bonds.normal_stiffness[b], ks = bonds.shear_stiffness[b];
        double              k_bend = 0;
        if (bonds.kind[b] == BondKind::parallel)
          {
            const double r = bonds.radius[b];
            const double a = Dimension<dim>::bond_area(r);
            k_bend = kn * Dimension<dim>::bond_inertia(r) + ks * Dimension<dim>::bond_polar_inertia(r);
            kn *= a;
            ks *= a;
          }
        k_tran[i] += kn + ks;
        k_tran[j] += kn + ks;
        k_rot[i] += ks * l_i * l_i + k_bend;
        k_rot[j] += ks * l_j * l_j + k_bend;
      }
  }

  template BondTotals compute_bond_forces<2>(const ParticleStore<2> &, BondList<2> &, double);
  template BondTotals compute_bond_forces<3>(const ParticleStore<3> &, BondList<3> &, double);
  template void add_bond_stiffness<2>(const ParticleStore<2> &, const BondList<2> &, std::vector<double> &,
                                      std::vector<double> &);
  template void add_bond_stiffness<3>(const ParticleStore<3> &, const BondList<3> &, std::vector<double> &,
                                      std::vector<double> &);
} // namespace dem
