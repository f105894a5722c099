// The Hertz-Mindlin contact model `hertz`.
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
   * Hertz-Mindlin contact (PFC `hertz`, no-slip Mindlin tangential stiffness):
   *
   *   F_n = 4/3 E* sqrt(R*) u_n^(3/2),   k_n = dF_n/du_n = 2 E* sqrt(R* u_n),
   *   k_s = 8 G* sqrt(R* u_n),
   *   1/E* = (1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b,  1/G* = (2 - nu_a)/G_a + (2 - nu_b)/G_b,
   *   R* = R_a R_b / (R_a + R_b) (R_a at a wall), E = 2 G (1 + nu).
   *
   * For two bodies of one material this is PFC's
   * F_n = 2 G sqrt(2 R~) / (3 (1 - nu)) u_n^(3/2) with R~ = 2 R_a R_b / (R_a + R_b)
   * (K. L. Johnson, Contact Mechanics, 1985, ch. 4 and 7). A wall material with
   * shear modulus 0 is rigid. Shear: incremental with the current k_s, Coulomb
   * slip; dashpots 2 beta sqrt(m_c k) with the tangent stiffnesses.
   */
  struct HertzLaw
  {
    static constexpr const char *name = "hertz";
    /// No rolling resistance: contacts carry no moment besides the lever of their force.
    static constexpr bool rolling = false;

    /// Deck entries of a material for this law.
    static std::vector<EntrySpec> entries()
    {
      const double inf = std::numeric_limits<double>::max();
      return {
          real_entry("shear modulus", "1e8", 0, inf, "Pa",
                     "Shear modulus G of the body (0 on a wall: rigid)."),
          real_entry("poisson ratio", "0.3", -0.99, 0.5, "-", "Poisson's ratio nu of the body."),
          real_entry("normal damping ratio", "0", 0, 1, "-",
                     "Normal dashpot as a fraction beta_n of critical damping."),
          real_entry("shear damping ratio", "0", 0, 1, "-",
                     "Shear dashpot as a fraction beta_s of critical damping."),
      };
    }

    /// Parameters of a pair of materials, computed once at set-up.
    struct PairParameters
    {
      double effective_modulus = 0, effective_shear_modulus = 0;
      double friction = 0, normal_damping = 0, shear_damping = 0;
    };

    static PairParameters combine(const Material &a, const Material &b, const bool b_is_wall)
    {
      PairParameters p;
      p.friction       = std::min(a.friction, b.friction);
      p.normal_damping = 0.5 *
                         (a.contact.get("normal damping ratio") + b.contact.get("normal damping ratio"));
      p.shear_damping = 0.5 * (a.contact.get("shear damping ratio") + b.contact.get("shear damping ratio"));
      const double ga = a.contact.get("shear modulus"), na = a.contact.get("poisson ratio");
      const double gb = b.contact.get("shear modulus"), nb = b.contact.get("poisson ratio");
      if (!(ga > 0) || (!b_is_wall && !(gb > 0)))
        throw std::invalid_argument("materials '" + a.name + "' and '" + b.name +
                                    "': shear modulus must be > 0 for the hertz law "
                                    "(0 is allowed on walls only)");
      double inv_e = (1.0 - na * na) / (2.0 * ga * (1.0 + na));
      double inv_g = (2.0 - na) / ga;
      if (gb > 0)
        {
          inv_e += (1.0 - nb * nb) / (2.0 * gb * (1.0 + nb));
          inv_g += (2.0 - nb) / gb;
        }
      p.effective_modulus       = 1.0 / inv_e;
      p.effective_shear_modulus = 1.0 / inv_g;
      return p;
    }

    DEMFEM_ALWAYS_INLINE static double effective_radius(const double r_i, const double r_j)
    {
      // Both sides computed, then chosen: no branch in the vector loop.
      const double pair = r_i * r_j / (r_i + r_j);
      return r_j == wall_radius ? r_i : pair;
    }

    /// Tangent stiffnesses at 1 % overlap of R*, for the time-step estimate of
    /// bodies that do not touch yet.
    template <int dim>
    static std::pair<double, double> reference_stiffness(const PairParameters &p, const double r_i,
                                                         const double r_j)
    {
      const double r = effective_radius(r_i, r_j);
      const double a = std::sqrt(r * 0.01 * r);
      return {2.0 * p.effective_modulus * a, 8.0 * p.effective_shear_modulus * a};
    }

    /// The constants of normal_spring(): E* and G*.
    template <int dim>
    static std::array<double, 2> spring_constants(const PairParameters &p, double, double)
    {
      return {p.effective_modulus, p.effective_shear_modulus};
    }

    /// F_n = 4/3 E* a u with a = sqrt(R* u); k_n = 2 E* a, k_s = 8 G* a.
    DEMFEM_ALWAYS_INLINE static NormalSpring normal_spring(const double e_star, const double g_star,
                                                           const double r_i, const double r_j, const double u)
    {
      const double a = std::sqrt(effective_radius(r_i, r_j) * u);
      const double f = 4.0 / 3.0 * e_star * a * u;
      return {f, 2.0 * e_star * a, 8.0 * g_star * a, 0.4 * f * u}; // integral of F_n du_n
    }

    template <int dim>
    DEMFEM_ALWAYS_INLINE static ContactOutput<dim>
    evaluate(const PairParameters &p, const ContactInput<dim> &in, Vector<dim> &shear_force)
    {
      ContactOutput<dim> out{};
      const auto         c        = spring_constants<dim>(p, in.radius_i, in.radius_j);
      const NormalSpring spring   = normal_spring(c[0], c[1], in.radius_i, in.radius_j, in.overlap);
      const double       f_spring = spring.force;
      const double       k_n      = spring.normal_stiffness;
      const double       k_s      = spring.shear_stiffness;
      const double       v_n      = in.relative_velocity.dot(in.normal);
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
  };
} // namespace dem
