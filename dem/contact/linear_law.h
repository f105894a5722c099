// The PFC linear contact model `linear`.
#pragma once

#include <dem/contact/shear_update.h>
#include <dem/core/material.h>

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem
{
  /**
   * Linear spring contact (PFC `linear`, DESIGN.md section 3): F_n = k_n u_n
   * (no tension from the spring), incremental shear spring k_s with Coulomb slip,
   * optional normal and shear dashpots 2 beta sqrt(m_c k) (full mode: the total
   * normal force may become slightly tensile at separation, which is what the
   * closed-form restitution e = exp(-pi beta / sqrt(1 - beta^2)) assumes).
   *
   * Stiffness of a contact, two ways:
   * - stiffness method (PFC 3/4): each body has k_n, k_s; the contact takes the
   *   two springs in series, k = k_a k_b / (k_a + k_b);
   * - deformability method (PFC 5, used when the particle's effective modulus
   *   E* > 0): k_n = A E* / L, k_s = k_n / kappa*, A = 2 r t (2D, t = 1) or
   *   pi r^2 (3D), r = min(R_a, R_b), L = R_a + R_b. Bodies of different moduli
   *   act in series, k_n = A / (R_a/E_a + R_b/E_b); a wall is rigid (L = R_a).
   */
  struct LinearLaw
  {
    static constexpr const char *name = "linear";
    /// No rolling resistance: contacts carry no moment besides the lever of their force.
    static constexpr bool rolling = false;

    /// Deck entries of a material for this law.
    static std::vector<EntrySpec> entries()
    {
      const double inf = std::numeric_limits<double>::max();
      return {
          real_entry("normal stiffness", "1e5", 0, inf, "N/m",
                     "Normal stiffness k_n of the body; a contact takes the two bodies' "
                     "springs in series (PFC 3/4 stiffness method)."),
          real_entry("shear stiffness", "1e5", 0, inf, "N/m",
                     "Shear stiffness k_s of the body, combined in series like k_n."),
          real_entry("effective modulus", "0", 0, inf, "Pa",
                     "PFC deformability method: effective modulus E* (0: use the "
                     "stiffnesses above). k_n = A E*/L."),
          real_entry("stiffness ratio", "1", 1e-6, inf, "-",
                     "PFC deformability method: normal-to-shear stiffness ratio kappa*."),
          real_entry("normal damping ratio", "0", 0, 1, "-",
                     "Normal dashpot as a fraction beta_n of critical damping."),
          real_entry("shear damping ratio", "0", 0, 1, "-",
                     "Shear dashpot as a fraction beta_s of critical damping."),
      };
    }

    /// Parameters of a pair of materials (i, j), computed once at set-up.
    struct PairParameters
    {
      bool   deformability    = false;
      double normal_stiffness = 0, shear_stiffness = 0; // stiffness method
      // Deformability method: compliances 1/E and kappa/E of each side (0 = rigid).
      double normal_compliance_i = 0, normal_compliance_j = 0;
      double shear_compliance_i = 0, shear_compliance_j = 0;
      double friction = 0, normal_damping = 0, shear_damping = 0;
    };

    /// Combine the materials of body i (a particle) and body j (particle or wall).
    static PairParameters combine(const Material &a, const Material &b, const bool b_is_wall)
    {
      PairParameters p;
      p.friction       = std::min(a.friction, b.friction);
      p.normal_damping = 0.5 *
                         (a.contact.get("normal damping ratio") + b.contact.get("normal damping ratio"));
      p.shear_damping = 0.5 * (a.contact.get("shear damping ratio") + b.contact.get("shear damping ratio"));
      const double ea = a.contact.get("effective modulus");
      const double eb = b.contact.get("effective modulus");
      if (ea > 0 || (!b_is_wall && eb > 0))
        {
          if (!b_is_wall && !(ea > 0 && eb > 0))
            throw std::invalid_argument("materials '" + a.name + "' and '" + b.name +
                                        "': either both or neither use the deformability "
                                        "method (effective modulus > 0)");
          p.deformability       = true;
          p.normal_compliance_i = 1.0 / ea;
          p.shear_compliance_i  = a.contact.get("stiffness ratio") / ea;
          if (!b_is_wall)
            {
              p.normal_compliance_j = 1.0 / eb;
              p.shear_compliance_j  = b.contact.get("stiffness ratio") / eb;
            }
          return p;
        }
      p.normal_stiffness = series(a.contact.get("normal stiffness"), b.contact.get("normal stiffness"), a, b,
                                  "normal stiffness");
      p.shear_stiffness  = series(a.contact.get("shear stiffness"), b.contact.get("shear stiffness"), a, b,
                                  "shear stiffness");
      return p;
    }

    /// Normal and shear stiffness of a contact between radii r_i and r_j.
    template <int dim>
    static std::pair<double, double> stiffness(const PairParameters &p, const double r_i, const double r_j)
    {
      if (!p.deformability)
        return {p.normal_stiffness, p.shear_stiffness};
      const double r    = std::min(r_i, r_j);
      const double area = dim == 2 ? 2.0 * r : pi * r * r;
      const double ri   = r_i;
      const double rj   = r_j == wall_radius ? 0.0 : r_j;
      return {area / (ri * p.normal_compliance_i + rj * p.normal_compliance_j),
              area / (ri * p.shear_compliance_i + rj * p.shear_compliance_j)};
    }

    /// Stiffnesses to assume for the time-step estimate (the law is linear).
    template <int dim>
    static std::pair<double, double> reference_stiffness(const PairParameters &p, const double r_i,
                                                         const double r_j)
    {
      return stiffness<dim>(p, r_i, r_j);
    }

    /// The constants of normal_spring(): k_n and k_s (NormalSpring).
    template <int dim>
    static std::array<double, 2> spring_constants(const PairParameters &p, const double r_i, const double r_j)
    {
      const auto [k_n, k_s] = stiffness<dim>(p, r_i, r_j);
      return {k_n, k_s};
    }

    /// F_n = k_n u with the constant stiffnesses c0 = k_n, c1 = k_s.
    DEMFEM_ALWAYS_INLINE static NormalSpring normal_spring(const double k_n, const double k_s, double, double,
                                                           const double u)
    {
      const double f = k_n * u;
      return {f, k_n, k_s, f * f / (2.0 * k_n)};
    }

    /// Force of one contact; `shear_force` is the contact's history.
    template <int dim>
    DEMFEM_ALWAYS_INLINE static ContactOutput<dim>
    evaluate(const PairParameters &p, const ContactInput<dim> &in, Vector<dim> &shear_force)
    {
      const auto         c      = spring_constants<dim>(p, in.radius_i, in.radius_j);
      const NormalSpring spring = normal_spring(c[0], c[1], in.radius_i, in.radius_j, in.overlap);
      const double       k_n = spring.normal_stiffness, k_s = spring.shear_stiffness;
      ContactOutput<dim> out{};
      const double       f_spring = spring.force;
      const double       v_n      = in.relative_velocity.dot(in.normal); // < 0 approaching
      const double       c_n      = dashpot_coefficient(p.normal_damping, in.effective_mass, k_n);
      const double       f_dash   = -c_n * v_n;
      out.force_on_i              = -(f_spring + f_dash) * in.normal;
      out.dashpot_dissipation     = c_n * v_n * v_n * in.dt;
      out.strain_energy           = spring.strain_energy;
      out.normal_stiffness        = k_n;
      out.normal_damping          = c_n;
      update_shear_force(in, k_s, dashpot_coefficient(p.shear_damping, in.effective_mass, k_s), p.friction,
                         f_spring, shear_force, out);
      out.force_magnitude = std::sqrt(f_spring * f_spring + shear_force.squaredNorm());
      return out;
    }

  private:
    static double series(const double ka, const double kb, const Material &a, const Material &b,
                         const char *what)
    {
      if (!(ka > 0 && kb > 0))
        throw std::invalid_argument("materials '" + a.name + "' and '" + b.name + "': " + what +
                                    " must be > 0 for the linear law (or give an effective "
                                    "modulus)");
      return ka * kb / (ka + kb);
    }
  };
} // namespace dem
