// The 2D/3D differences of the DEM core, gathered in one place.
//
// Everything else in dem/ is written once as `template <int dim>` and asks this
// header for the type of a spin, the cross products, and the mass and inertia of
// a disc (unit thickness) or a sphere.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace dem
{
  /// Number of rotational degrees of freedom: 1 in 2D (spin about z), 3 in 3D.
  template <int dim>
  constexpr int n_rotations = dim == 2 ? 1 : 3;

  /// A position, velocity or force.
  template <int dim>
  using Vector = Eigen::Matrix<double, dim, 1>;

  /// A spin or a moment: a 1-vector (z component) in 2D, a 3-vector in 3D.
  template <int dim>
  using Rotation = Eigen::Matrix<double, n_rotations<dim>, 1>;

  constexpr double pi = 3.14159265358979323846;

  /// Geometry and rigid-body quantities that differ between discs and spheres.
  template <int dim>
  struct Dimension;

  template <>
  struct Dimension<2>
  {
    /// Volume of a disc of unit thickness (an area times 1 m).
    static double volume(const double radius) { return pi * radius * radius; }

    /// Moment of inertia of a solid disc about its axis: m r^2 / 2.
    static double inertia(const double mass, const double radius) { return 0.5 * mass * radius * radius; }

    /// spin x r: the velocity of a point at offset r of a body with spin w.
    static Vector<2> cross(const Rotation<2> &w, const Vector<2> &r)
    {
      return Vector<2>(-w[0] * r[1], w[0] * r[0]);
    }

    /// r x F: the moment of force F applied at offset r.
    static Rotation<2> cross(const Vector<2> &r, const Vector<2> &f)
    {
      return Rotation<2>(r[0] * f[1] - r[1] * f[0]);
    }

    /// Cross-section of a bond of radius R (a rectangle 2R x 1 m, unit
    /// thickness; PFC 2D parallel bond): area A = 2R [m^2].
    static double bond_area(const double r) { return 2.0 * r; }

    /// Its second moment of area about the out-of-plane axis: I = 2R^3/3 [m^4].
    static double bond_inertia(const double r) { return 2.0 * r * r * r / 3.0; }

    /// No twist in 2D: polar moment 0.
    static double bond_polar_inertia(double) { return 0.0; }
  };

  template <>
  struct Dimension<3>
  {
    /// Volume of a sphere: 4/3 pi r^3.
    static double volume(const double radius) { return 4.0 / 3.0 * pi * radius * radius * radius; }

    /// Moment of inertia of a solid sphere: 2/5 m r^2.
    static double inertia(const double mass, const double radius) { return 0.4 * mass * radius * radius; }

    static Vector<3> cross(const Vector<3> &a, const Vector<3> &b) { return a.cross(b); }

    /// Cross-section of a bond of radius R (a disc; PFC 3D parallel bond):
    /// area A = pi R^2 [m^2].
    static double bond_area(const double r) { return pi * r * r; }

    /// Its second moment of area about a diameter: I = pi R^4/4 [m^4].
    static double bond_inertia(const double r) { return 0.25 * pi * r * r * r * r; }

    /// Its polar moment of area: J = pi R^4/2 [m^4].
    static double bond_polar_inertia(const double r) { return 0.5 * pi * r * r * r * r; }
  };
} // namespace dem
