// The rotation of a rigid body (a clump) in 2D and 3D: its orientation, the
// body-to-world matrix and the explicit update of the rotational state.
//
// A 2D body turns about z: its orientation is an angle and its inertia one
// number, so I dw/dt = M integrates as the spin of a disc. A 3D body has a
// full inertia tensor; it is held diagonal in the body frame (principal axes)
// and the orientation is a unit quaternion. The 3D update is the leapfrog
// rotational algorithm of Fincham (D. Fincham, "Leapfrog rotational
// algorithms", Molecular Simulation 8, 165-178, 1992), the scheme the YADE
// NewtonIntegrator uses for aspherical bodies: the angular momentum L in the
// world frame is the variable carried at mid-steps (L += dt M, so a torque-free
// body keeps L exactly), and the body-frame angular velocity I^-1 R^T L drives
// the quaternion through dq/dt = q (0, w_body) / 2, with a half-step predictor
// of the orientation that makes the update second order. This is the Euler
// equations I dw/dt + w x I w = M integrated without writing their gyroscopic
// term: it is carried by the rotation of R^T L.
#pragma once

#include <dem/core/dimension.h>

#include <Eigen/Geometry>

#include <cmath>

namespace dem
{
  template <int dim>
  struct RigidRotation;

  template <>
  struct RigidRotation<2>
  {
    /// The angle of the body frame from the world frame about z [rad].
    using Orientation = double;
    using Matrix      = Eigen::Matrix2d;

    static Orientation identity() { return 0.0; }

    /// First b, then a.
    static Orientation compose(const Orientation a, const Orientation b) { return a + b; }

    /// A uniformly random orientation from uniform variates in [0, 1) (u1 only).
    static Orientation uniform(const double u1, double, double) { return 2.0 * pi * u1; }

    /// Body-to-world rotation matrix.
    static Matrix matrix(const Orientation a)
    {
      const double c = std::cos(a), s = std::sin(a);
      Matrix       r;
      r << c, -s, s, c;
      return r;
    }

    /// Angular momentum I w of a body with principal inertia `inertia`.
    static Rotation<2> momentum(const Rotation<2> &inertia, Orientation, const Rotation<2> &spin)
    {
      return Rotation<2>(inertia[0] * spin[0]);
    }

    /// Velocity update with the moment `m` of the step: L += dt m; the spin
    /// at the mid-step is L / I. `half` gets the mid-step orientation.
    static void update_momentum(const Rotation<2> &inertia, const Orientation q, const Rotation<2> &m,
                                const double dt, Rotation<2> &momentum, Rotation<2> &spin, Orientation &half)
    {
      momentum[0] += dt * m[0];
      spin[0] = momentum[0] / inertia[0];
      half    = q + 0.5 * dt * spin[0];
    }

    /// A body whose spin is held: the mid-step orientation and momentum that
    /// go with it.
    static void hold_spin(const Rotation<2> &inertia, const Orientation q, const Rotation<2> &spin,
                          const double dt, Rotation<2> &momentum, Orientation &half)
    {
      momentum[0] = inertia[0] * spin[0];
      half        = q + 0.5 * dt * spin[0];
    }

    /// Position update: the orientation at the next step, a += w dt.
    static Orientation advance(const Rotation<2> &, const Orientation q, Orientation, const Rotation<2> &,
                               const Rotation<2> &spin, const double dt)
    {
      return q + spin[0] * dt;
    }
  };

  template <>
  struct RigidRotation<3>
  {
    /// Unit quaternion of the body-to-world rotation.
    using Orientation = Eigen::Quaterniond;
    using Matrix      = Eigen::Matrix3d;

    static Orientation identity() { return Orientation::Identity(); }

    /// First b, then a.
    static Orientation compose(const Orientation &a, const Orientation &b) { return (a * b).normalized(); }

    /// A uniformly random rotation from three uniform variates in [0, 1)
    /// (K. Shoemake, "Uniform random rotations", Graphics Gems III, 1992).
    static Orientation uniform(const double u1, const double u2, const double u3)
    {
      const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
      return Orientation(b * std::cos(2.0 * pi * u3), a * std::sin(2.0 * pi * u2),
                         a * std::cos(2.0 * pi * u2), b * std::sin(2.0 * pi * u3));
    }

    static Matrix matrix(const Orientation &q) { return q.toRotationMatrix(); }

    /// Angular momentum R I R^T w in the world frame.
    static Rotation<3> momentum(const Rotation<3> &inertia, const Orientation &q, const Rotation<3> &spin)
    {
      const Matrix r = matrix(q);
      return r * inertia.cwiseProduct(r.transpose() * spin);
    }

    /// dq/dt = q (0, w_body) / 2 for the body-frame angular velocity w_body.
    static Orientation rate(const Orientation &q, const Rotation<3> &w_body)
    {
      const Orientation w(0.0, w_body[0], w_body[1], w_body[2]);
      Orientation       d = q * w;
      d.coeffs() *= 0.5;
      return d;
    }

    /// q + h dq.
    static Orientation add(const Orientation &q, const double h, const Orientation &dq)
    {
      Orientation out;
      out.coeffs() = q.coeffs() + h * dq.coeffs();
      out.normalize();
      return out;
    }

    /// Velocity update of Fincham's leapfrog with the world moment `m` of
    /// step n, from the state at n - 1/2 (momentum) and the orientation q at n:
    ///   L_n       = L_{n-1/2} + dt/2 M_n,   w_n = I^-1 R(q_n)^T L_n
    ///   q_{n+1/2} = q_n + dt/2 q_n (0, w_n) / 2            (normalised)
    ///   L_{n+1/2} = L_{n-1/2} + dt M_n,     w_{n+1/2} = I^-1 R(q_{n+1/2})^T L_{n+1/2}
    /// `spin` gets the world angular velocity at n + 1/2, `half` q_{n+1/2}.
    static void update_momentum(const Rotation<3> &inertia, const Orientation &q, const Rotation<3> &m,
                                const double dt, Rotation<3> &momentum, Rotation<3> &spin, Orientation &half)
    {
      const Rotation<3> l_n = momentum + 0.5 * dt * m;
      const Rotation<3> w_n = (matrix(q).transpose() * l_n).cwiseQuotient(inertia);
      half                  = add(q, 0.5 * dt, rate(q, w_n));
      momentum += dt * m;
      const Matrix r = matrix(half);
      spin           = r * (r.transpose() * momentum).cwiseQuotient(inertia);
    }

    /// A body whose world spin is held: the mid-step orientation (predicted
    /// with that spin) and the momentum that goes with it.
    static void hold_spin(const Rotation<3> &inertia, const Orientation &q, const Rotation<3> &spin,
                          const double dt, Rotation<3> &momentum, Orientation &half)
    {
      half     = add(q, 0.5 * dt, rate(q, matrix(q).transpose() * spin));
      momentum = RigidRotation<3>::momentum(inertia, half, spin);
    }

    /// Position update: q_{n+1} = q_n + dt q_{n+1/2} (0, w_{n+1/2}) / 2
    /// (normalised), w_{n+1/2} = I^-1 R(q_{n+1/2})^T L_{n+1/2}.
    static Orientation advance(const Rotation<3> &inertia, const Orientation &q, const Orientation &half,
                               const Rotation<3> &momentum, const Rotation<3> &, const double dt)
    {
      const Rotation<3> w = (matrix(half).transpose() * momentum).cwiseQuotient(inertia);
      return add(q, dt, rate(half, w));
    }
  };
} // namespace dem
