// The tangential part shared by the contact laws: incremental spring, Coulomb
// slip and an optional dashpot (PFC linear model; DESIGN.md section 3).
#pragma once

#include <dem/contact/contact_state.h>

namespace dem
{
  /**
   * Update the shear spring force `shear_force` (force on body i, carried as
   * contact history) and add the tangential force to `out.force_on_i`.
   *
   * F_s <- F_s(rotated) + k_s v_t dt; if |F_s| > mu F_n then F_s <- F_s mu F_n / |F_s|
   * (slip, the dashpot is off); otherwise a dashpot c_s v_t acts beside the spring.
   */
  template <int dim>
  DEMFEM_ALWAYS_INLINE void update_shear_force(const ContactInput<dim> &in, const double shear_stiffness,
                                               const double shear_damping, const double friction,
                                               const double normal_spring_force, Vector<dim> &shear_force,
                                               ContactOutput<dim> &out)
  {
    const Vector<dim> v_t       = tangential(in.relative_velocity, in.normal);
    shear_force                 = rotate_into_tangent_plane(shear_force, in.normal);
    const Vector<dim> old_force = shear_force;
    shear_force += shear_stiffness * in.dt * v_t;

    const double limit   = friction * normal_spring_force;
    const double f_norm2 = shear_force.squaredNorm();
    if (f_norm2 > limit * limit)
      {
        const Vector<dim> trial = shear_force;
        shear_force *= limit / std::sqrt(f_norm2);
        // Slip: of the displacement increment dU_s, (trial - new) / k_s slips,
        // under the mean of the old and new spring forces (PFC linear model
        // energies), so that strain energy change + slip = the trapezoidal work
        // (F_old + F_new)/2 . dU_s. (The elastic energy above the limit,
        // (|trial|^2 - limit^2) / (2 k_s), would count k_s dU_s^2 / 2 per step
        // too much: with zero friction, energy that was never stored.)
        out.slip_dissipation += 0.5 * (old_force + shear_force).dot(trial - shear_force) / shear_stiffness;
        out.force_on_i += shear_force;
      }
    else
      {
        const Vector<dim> dashpot = shear_damping * v_t;
        out.dashpot_dissipation += dashpot.dot(v_t) * in.dt;
        out.force_on_i += shear_force + dashpot;
      }
    out.strain_energy += shear_force.squaredNorm() / (2.0 * shear_stiffness);
    out.shear_stiffness = shear_stiffness;
  }

  /// Critical-damping coefficient 2 beta sqrt(m_c k) of a dashpot.
  DEMFEM_ALWAYS_INLINE double dashpot_coefficient(const double ratio, const double effective_mass,
                                                  const double stiffness)
  {
    // Both sides computed, then chosen: no branch in the pair kernel's vector loop.
    const double c = 2.0 * ratio * std::sqrt(effective_mass * stiffness);
    return ratio == 0.0 ? 0.0 : c;
  }
} // namespace dem
