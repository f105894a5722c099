// Damping of one degree of freedom, shared by particles and clumps.
#pragma once

#include <cmath>

namespace dem
{
  /**
   * Local plus viscous damping of one degree of freedom with unbalanced force
   * (or moment) f and velocity (or spin) v: returns the damping force
   *   F_d = -alpha |f| sign(v) - c m v,
   * PFC's local non-viscous damping with coefficient alpha and mass-proportional
   * viscous damping with coefficient c [1/s] (m: the mass, or the inertia for a
   * rotation; pass 0 to leave the viscous part out).
   */
  inline double damping_force(const double f, const double v, const double mass, const double alpha,
                              const double viscous)
  {
    double d = -viscous * mass * v;
    if (alpha > 0 && v != 0)
      d -= alpha * std::abs(f) * (v > 0 ? 1.0 : -1.0);
    return d;
  }

  /**
   * The damped velocity update of one degree of freedom over dt with force f
   * (or moment), mass m (or inertia) and its inverse:
   * v += (f + F_d) dt / m. Returns the energy the damping took, the damping
   * force's power at the mid-point of the update, as in the kinetic-energy
   * change: -F_d (v_old + v_new) / 2 dt.
   */
  inline double damped_update(const double f, double &v, const double mass, const double inverse_mass,
                              const double alpha, const double viscous, const double dt)
  {
    const double damp  = damping_force(f, v, mass, alpha, viscous);
    const double v_old = v;
    v += (f + damp) * inverse_mass * dt;
    return -damp * 0.5 * (v_old + v) * dt;
  }
} // namespace dem
