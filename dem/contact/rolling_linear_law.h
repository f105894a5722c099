// The PFC rolling resistance linear model `rrlinear`.
#pragma once

#include <dem/contact/linear_law.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace dem
{
  /**
   * The linear model with rolling resistance (PFC `rrlinear`; Itasca PFC 5/6
   * documentation, "Rolling Resistance Linear Model"; Iwashita and Oda 1998;
   * Ai et al. 2011, Powder Technology 206, type A):
   *
   * - the force part is `linear` (normal spring, incremental shear spring with
   *   Coulomb slip, dashpots);
   * - a rolling spring of stiffness k_r = k_s R^2, with the effective radius
   *   R = R_i R_j / (R_i + R_j) (R = R_i against a wall), carries a moment
   *   incrementally: M_r <- M_r + k_r dtheta_b, dtheta_b the relative bending
   *   rotation of the step (omega_j - omega_i) dt (in 3D its part in the tangent
   *   plane; twisting is not resisted), M_r the moment on i (j gets -M_r);
   * - the moment is limited to M* = mu_r R F_n (F_n the normal spring force):
   *   beyond it the contact rolls under M*.
   *
   * mu_r, the rolling friction coefficient, is a body property; a contact takes
   * the smaller of its two bodies', like friction. mu_r = 0 is `linear`.
   */
  struct RollingLinearLaw : LinearLaw
  {
    static constexpr const char *name    = "rrlinear";
    static constexpr bool        rolling = true;

    static std::vector<EntrySpec> entries()
    {
      auto e = LinearLaw::entries();
      e.push_back(real_entry("rolling friction", "0", 0, std::numeric_limits<double>::max(), "-",
                             "Rolling friction coefficient mu_r: the rolling moment is at most "
                             "mu_r R F_n, R = R_i R_j / (R_i + R_j). A contact takes the "
                             "smaller of its two bodies' coefficients."));
      return e;
    }

    struct PairParameters : LinearLaw::PairParameters
    {
      double rolling_friction = 0;
    };

    static PairParameters combine(const Material &a, const Material &b, const bool b_is_wall)
    {
      PairParameters p;
      static_cast<LinearLaw::PairParameters &>(p) = LinearLaw::combine(a, b, b_is_wall);
      p.rolling_friction = std::min(a.contact.get("rolling friction"), b.contact.get("rolling friction"));
      return p;
    }

    /// R = R_i R_j / (R_i + R_j); R_i against a wall.
    static double effective_radius(const double r_i, const double r_j)
    {
      return r_j == wall_radius ? r_i : r_i * r_j / (r_i + r_j);
    }

    /// k_r = k_s R^2 [N m / rad].
    template <int dim>
    static double rolling_stiffness(const PairParameters &p, const double r_i, const double r_j)
    {
      const double r = effective_radius(r_i, r_j);
      return stiffness<dim>(p, r_i, r_j).second * r * r;
    }

    /**
     * Update the rolling moment `moment` (on body i, the contact's history) for
     * a contact whose normal spring force is `normal_force`.
     */
    template <int dim>
    static RollingOutput rolling_moment(const PairParameters &p, const ContactInput<dim> &in,
                                        const double normal_force, Rotation<dim> &moment)
    {
      RollingOutput out;
      const double  k_r = rolling_stiffness<dim>(p, in.radius_i, in.radius_j);
      if (!(k_r > 0))
        {
          moment.setZero();
          return out;
        }
      Rotation<dim> w = in.relative_spin;
      if constexpr (dim == 3)
        {
          // Bending only: the part of the relative spin and of the carried moment
          // in the current tangent plane.
          w      = tangential(Vector<3>(w), in.normal);
          moment = rotate_into_tangent_plane(Vector<3>(moment), in.normal);
        }
      const Rotation<dim> old = moment;
      moment += k_r * in.dt * w;
      const double limit = p.rolling_friction * effective_radius(in.radius_i, in.radius_j) * normal_force;
      const double m2    = moment.squaredNorm();
      if (m2 > limit * limit)
        {
          const Rotation<dim> trial = moment;
          moment *= limit / std::sqrt(m2);
          // As for shear slip: the trapezoidal work of the moment over the
          // rotation that slips.
          out.slip_dissipation = 0.5 * (old + moment).dot(trial - moment) / k_r;
        }
      out.strain_energy = moment.squaredNorm() / (2.0 * k_r);
      return out;
    }
  };
} // namespace dem
