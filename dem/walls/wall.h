// Rigid walls: geometry, prescribed motion, and the load the particles put on them.
#pragma once

#include <dem/core/dimension.h>
#include <dem/walls/geometry.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <string>
#include <variant>

namespace dem
{
  /// The shapes a wall can have in `dim` dimensions.
  template <int dim>
  struct WallShape;

  /// 2D: a line segment from a to b.
  template <>
  struct WallShape<2>
  {
    struct Segment
    {
      Vector<2> a, b;
    };
    using type = std::variant<Segment>;
  };

  /// 3D: a planar convex facet or a finite cylinder.
  template <>
  struct WallShape<3>
  {
    using type = std::variant<walls::ConvexFacet, walls::Cylinder>;
  };

  /**
   * A rigid wall. It moves with a velocity and a spin about `centre`, which a
   * controller (a servo, a stage) may change at any step. The contact law treats
   * it as an infinite-mass, infinite-radius partner; `force` and `moment` (about
   * `centre`) are the load of the particles on the wall at the last step.
   */
  template <int dim>
  class Wall
  {
  public:
    using Shape = typename WallShape<dim>::type;

    Wall(std::string name, Shape shape, const Vector<dim> &centre, const std::uint16_t material)
        : name(std::move(name)), shape(std::move(shape)), centre(centre), material(material)
    {
    }

    std::string name;
    Shape       shape;
    /// Point about which the wall spins, moving with it [m].
    Vector<dim>   centre;
    std::uint16_t material;
    /// Prescribed motion [m/s], [rad/s].
    Vector<dim>   velocity = Vector<dim>::Zero();
    Rotation<dim> spin     = Rotation<dim>::Zero();
    /// Load of the particles on the wall at the last step [N], [N m].
    Vector<dim>   force  = Vector<dim>::Zero();
    Rotation<dim> moment = Rotation<dim>::Zero();
    /// Sum of the normal stiffnesses and number of the touching contacts at the
    /// last step (what a servo needs) [N/m].
    double normal_stiffness = 0;
    /// Sum of the normal dashpot coefficients of those contacts [N s/m].
    double      normal_damping = 0;
    std::size_t n_contacts     = 0;
    /// Total displacement since the start [m].
    Vector<dim> displacement = Vector<dim>::Zero();
    /// Rate of change of a cylinder's radius [m/s] (a radial servo: a flexible
    /// confining cylinder); other shapes ignore it. The surface then moves
    /// along its radial direction at this speed besides the rigid motion.
    double radial_velocity = 0;
    /// Load of the particles on a cylinder along its outward radial direction,
    /// summed over the contacts at the last step [N] (the net force of a
    /// pressure all round is zero; this is what a radial servo measures).
    double radial_load = 0;
    /// Group membership bits (servo and output act on groups of walls).
    std::uint32_t groups = 0;

    /// Closest point of the wall to x, and the normal from the wall to x.
    walls::WallProximity<dim> proximity(const Vector<dim> &x) const
    {
      return std::visit([&](const auto &s) { return proximity_of(s, x); }, shape);
    }

    /// Velocity of the wall's material point at x.
    Vector<dim> velocity_at(const Vector<dim> &x) const
    {
      Vector<dim> v = velocity + Dimension<dim>::cross(spin, Vector<dim>(x - centre));
      if (radial_velocity != 0.0)
        v += radial_velocity * outward_radial(x);
      return v;
    }

    /// A cylinder's unit radial direction from its axis towards x (zero for
    /// other shapes and on the axis).
    Vector<dim> outward_radial(const Vector<dim> &x) const
    {
      if constexpr (dim == 3)
        if (const auto *c = std::get_if<walls::Cylinder>(&shape))
          {
            const Vector<3> d      = x - c->base_centre;
            const Vector<3> radial = d - d.dot(c->axis) * c->axis;
            const double    rho    = radial.norm();
            return rho > 0 ? Vector<3>(radial / rho) : Vector<3>::Zero();
          }
      return Vector<dim>::Zero();
    }

    /// An upper bound of how far any point within `reach` of the centre moves in dt.
    double max_travel(const double dt, const double reach) const
    {
      return (velocity.norm() + spin.norm() * reach + std::abs(radial_velocity)) * dt;
    }

    /// A radius about the centre that holds the whole wall.
    double extent() const
    {
      return std::visit([&](const auto &s) { return extent_of(s); }, shape);
    }

    /// Advance the wall by its velocity and spin over dt.
    void move(const double dt)
    {
      const Vector<dim> shift = velocity * dt;
      displacement += shift;
      const auto rotation = rotation_over(dt);
      std::visit([&](auto &s) { move_shape(s, shift, rotation); }, shape);
      centre += shift;
      if constexpr (dim == 3)
        if (auto *c = std::get_if<walls::Cylinder>(&shape))
          c->radius += radial_velocity * dt;
    }

  private:
    using RotationMatrix = Eigen::Matrix<double, dim, dim>;

    RotationMatrix rotation_over(const double dt) const
    {
      if constexpr (dim == 2)
        return Eigen::Rotation2D<double>(spin[0] * dt).toRotationMatrix();
      else
        {
          const double angle = spin.norm() * dt;
          if (angle == 0.0)
            return RotationMatrix::Identity();
          return Eigen::AngleAxis<double>(angle, spin.normalized()).toRotationMatrix();
        }
    }

    /// Rotate x about the centre (before the shift), then shift.
    Vector<dim> transform(const Vector<dim> &x, const Vector<dim> &shift, const RotationMatrix &r) const
    {
      return centre + r * (x - centre) + shift;
    }

    static walls::WallProximity<2> proximity_of(const typename WallShape<2>::Segment &s, const Vector<2> &x)
    {
      return walls::segment_proximity(s.a, s.b, x);
    }
    static walls::WallProximity<3> proximity_of(const walls::ConvexFacet &f, const Vector<3> &x)
    {
      return walls::facet_proximity(f, x);
    }
    static walls::WallProximity<3> proximity_of(const walls::Cylinder &c, const Vector<3> &x)
    {
      return walls::cylinder_proximity(c, x);
    }

    double extent_of(const typename WallShape<2>::Segment &s) const
    {
      return std::max((s.a - centre).norm(), (s.b - centre).norm());
    }
    double extent_of(const walls::ConvexFacet &f) const
    {
      double e = 0;
      for (int v = 0; v < f.n_vertices; ++v)
        e = std::max(e, (f.vertices[v] - centre).norm());
      return e;
    }
    double extent_of(const walls::Cylinder &c) const
    {
      return (c.base_centre - centre).norm() + c.height + c.radius;
    }

    void move_shape(typename WallShape<2>::Segment &s, const Vector<dim> &shift,
                    const RotationMatrix &r) const
    {
      s.a = transform(s.a, shift, r);
      s.b = transform(s.b, shift, r);
    }
    void move_shape(walls::ConvexFacet &f, const Vector<dim> &shift, const RotationMatrix &r) const
    {
      for (int v = 0; v < f.n_vertices; ++v)
        f.vertices[v] = transform(f.vertices[v], shift, r);
      f.unit_normal = r * f.unit_normal;
    }
    void move_shape(walls::Cylinder &c, const Vector<dim> &shift, const RotationMatrix &r) const
    {
      c.base_centre = transform(c.base_centre, shift, r);
      c.axis        = r * c.axis;
    }
  };
} // namespace dem
