// What a contact law receives and returns for one contact.
#pragma once

#include <dem/core/dimension.h>

#include <limits>

/// For the small functions of the per-contact kernels: inlined whatever the
/// compiler's size heuristics say, so that the kernel keeps its contact in
/// registers instead of passing structures through memory.
#if defined(__GNUC__)
#define DEMFEM_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define DEMFEM_ALWAYS_INLINE inline
#endif

namespace dem
{
  /// Radius of a wall seen as a contact partner: a flat surface.
  constexpr double wall_radius = std::numeric_limits<double>::infinity();

  /**
   * Kinematics of one contact between body i (always a particle) and body j (a
   * particle, or a wall as an infinite-mass, infinite-radius partner).
   */
  template <int dim>
  struct ContactInput
  {
    /// Unit normal from i towards j.
    Vector<dim> normal;
    /// Overlap u_n = r_i + r_j - distance (> 0 in contact) [m].
    double overlap;
    /// Velocity of j relative to i at the contact point [m/s].
    Vector<dim> relative_velocity;
    /// Angular velocity of j relative to i [rad/s] (rolling laws).
    Rotation<dim> relative_spin = Rotation<dim>::Zero();
    /// m_i m_j / (m_i + m_j); m_i for a wall or a fixed partner [kg].
    double effective_mass;
    /// Radii of i and j (wall_radius for a wall) [m].
    double radius_i;
    double radius_j;
    /// Time step [s].
    double dt;
  };

  /// Result of the rolling part of a contact law for one contact.
  struct RollingOutput
  {
    double strain_energy    = 0; ///< in the rolling spring after the step [J]
    double slip_dissipation = 0; ///< by rolling slip during the step [J]
  };

  /// Result of a contact law for one contact.
  template <int dim>
  struct ContactOutput
  {
    /// Total force on body i (body j gets the opposite) [N].
    Vector<dim> force_on_i;
    /// Elastic energy stored in the contact springs after the step [J].
    double strain_energy;
    /// Energy dissipated by Coulomb slip during the step [J].
    double slip_dissipation;
    /// Energy dissipated by the contact dashpots during the step [J].
    double dashpot_dissipation;
    /// Normal and tangential (tangent) stiffness, for the time-step estimate [N/m].
    double normal_stiffness;
    double shear_stiffness;
    /// Coefficient of the normal dashpot c_n [N s/m] (what a wall's servo
    /// must take into account beside the stiffness).
    double normal_damping;
    /// Magnitude of the contact force without dashpots [N].
    double force_magnitude;
  };

  /**
   * The normal spring of a contact law at overlap u: what the vectorised pair
   * kernel (force_model.cc) asks of a law, next to its evaluate(). A law gives
   * spring_constants(params, r_i, r_j), two numbers per pair found before the
   * kernel's vector loop, and normal_spring(c0, c1, r_i, r_j, u), without
   * branches, inside it; evaluate() uses the same two functions.
   */
  struct NormalSpring
  {
    double force;            ///< spring force F_n (> 0 in compression) [N]
    double normal_stiffness; ///< tangent k_n [N/m]
    double shear_stiffness;  ///< tangent k_s [N/m]
    double strain_energy;    ///< energy in the normal spring [J]
  };

  /// Tangential part of v: v - (v.n) n.
  template <int dim>
  DEMFEM_ALWAYS_INLINE Vector<dim> tangential(const Vector<dim> &v, const Vector<dim> &n)
  {
    return v - v.dot(n) * n;
  }

  /**
   * Carry the shear force of the previous step into the current tangent plane:
   * remove its normal component and keep its magnitude (the contact normal has
   * turned a little during the step).
   */
  template <int dim>
  DEMFEM_ALWAYS_INLINE Vector<dim> rotate_into_tangent_plane(const Vector<dim> &shear_force,
                                                             const Vector<dim> &n)
  {
    const double old_norm2 = shear_force.squaredNorm();
    if (old_norm2 == 0.0)
      return shear_force;
    Vector<dim>  projected = tangential(shear_force, n);
    const double new_norm2 = projected.squaredNorm();
    if (new_norm2 == 0.0)
      return Vector<dim>::Zero();
    return projected * std::sqrt(old_norm2 / new_norm2);
  }
} // namespace dem
