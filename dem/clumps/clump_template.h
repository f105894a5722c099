// A clump template: the shape of a rigid clump of pebbles, scalable to a size.
#pragma once

#include <dem/clumps/mass_properties.h>
#include <dem/clumps/rigid_rotation.h>

#include <string>
#include <vector>

namespace dem
{
  /**
   * The shape of a clump (PFC `clump template`): pebbles given in a reference
   * frame, and the mass properties of their union per unit density.
   *
   * The template keeps its pebbles in the body frame, the frame of the
   * principal axes of inertia with the origin at the centroid (3D: the
   * principal moments in ascending order, the axes right-handed), so that a
   * clump's inertia is diagonal in its body frame.
   * reference_orientation() is the rotation from the body frame to the
   * reference frame: a clump placed with orientation q in the reference
   * frame's sense has the body orientation q * reference_orientation().
   *
   * Scaling multiplies every length by a factor s: the volume by s^dim and the
   * inertia by s^(dim+2), from the template's own numbers (no new
   * integration), so clumps of one template at any size have exactly
   * proportional masses.
   */
  template <int dim>
  class ClumpTemplate
  {
  public:
    using Orientation = typename RigidRotation<dim>::Orientation;

    ClumpTemplate() = default;

    /// Pebbles in the reference frame; the mass properties of their union by
    /// union_mass_properties() at `resolution` rows per axis.
    explicit ClumpTemplate(const std::vector<Pebble<dim>> &reference_pebbles,
                           unsigned int                    resolution = default_mass_resolution<dim>,
                           std::string                     name       = "clump");

    /// Pebbles in the reference frame with mass properties given by the user
    /// (per unit density, in the reference frame: PFC lets the user give
    /// them instead of computing them). Throws std::invalid_argument unless the
    /// volume is positive and the inertia symmetric positive definite.
    ClumpTemplate(const std::vector<Pebble<dim>> &reference_pebbles, const MassProperties<dim> &given,
                  std::string name = "clump");

    const std::string &name() const { return name_; }

    /// The pebbles in the body frame (centroid at the origin, principal axes).
    const std::vector<Pebble<dim>> &pebbles() const { return pebbles_; }

    /// Volume of the union [m^3] (2D: area x unit thickness).
    double volume() const { return volume_; }

    /// Principal moments of inertia per unit density [m^5], in the body frame.
    const Rotation<dim> &principal_inertia() const { return principal_inertia_; }

    /// Body frame to reference frame.
    const Orientation &reference_orientation() const { return reference_orientation_; }

    /// Diameter of the disc (2D) or sphere (3D) of the same volume [m].
    double equivalent_diameter() const;

    /// Largest distance of a pebble's surface from the centroid [m].
    double bounding_radius() const;

    /// The template with every length multiplied by `factor` > 0.
    ClumpTemplate scaled(double factor) const;

    /// The template scaled to the volume-equivalent diameter `diameter` (PFC
    /// `clump replicate ... diameter`): a clump of it has the volume, and with
    /// the same density the mass, of a ball of that diameter.
    ClumpTemplate with_equivalent_diameter(double diameter) const
    {
      return scaled(diameter / equivalent_diameter());
    }

  private:
    /// Shift to the centroid, rotate to the principal axes.
    void set_frame(const std::vector<Pebble<dim>> &reference_pebbles, const MassProperties<dim> &properties);

    std::string              name_ = "clump";
    std::vector<Pebble<dim>> pebbles_;
    double                   volume_                = 0;
    Rotation<dim>            principal_inertia_     = Rotation<dim>::Zero();
    Orientation              reference_orientation_ = RigidRotation<dim>::identity();
  };
} // namespace dem
