// PFC measurement circles (2D) and spheres (3D).
#pragma once

#include <dem/simulation.h>

#include <Eigen/Core>

#include <string>

namespace dem
{
  /// What a measurement region reports. Stress and strain rate take compression
  /// as positive (soil mechanics).
  template <int dim>
  struct RegionMeasurement
  {
    using Tensor = Eigen::Matrix<double, dim, dim>;
    /// Average stress [Pa] (2D: per unit thickness, i.e. N/m^2 for discs of 1 m).
    Tensor stress = Tensor::Zero();
    /// Porosity 1 - V_solid / V_region, solids cut exactly by the region boundary.
    double porosity = 1;
    /// Contacts per particle, over particles with their centre in the region.
    double coordination_number = 0;
    /// Fabric tensor <n_i n_j> of the normals of contacts inside the region.
    Tensor fabric = Tensor::Zero();
    /// Strain rate from a least-squares fit of the particle velocities [1/s].
    Tensor strain_rate = Tensor::Zero();
    /// Velocity of the particles with their centre in the region, weighted by
    /// mass: their momentum over their mass [m/s] (what an accelerometer
    /// there records, once differentiated).
    Vector<dim> velocity    = Vector<dim>::Zero();
    std::size_t n_particles = 0;
    std::size_t n_contacts  = 0;
  };

  /**
   * A measurement circle (2D) or sphere (3D), as in PFC (DESIGN.md section 3):
   *
   *   sigma_ij = -((1 - n) / sum_p V_p) sum_p sum_c (x_c - x_p)_i F_c,j
   *
   * over particles p whose centre lies in the region and their contacts c
   * (particles and walls), F_c the force on p. The volume of each particle
   * inside the region is exact (lens area of two circles, lens volume of two
   * spheres), so the porosity is exact up to particle overlaps.
   */
  template <int dim>
  class MeasurementRegion
  {
  public:
    MeasurementRegion(std::string name, const Vector<dim> &centre, double radius);

    const std::string &name() const { return name_; }
    const Vector<dim> &centre() const { return centre_; }
    double             radius() const { return radius_; }
    /// Area (2D, per unit thickness: m^2 x 1 m) or volume of the region.
    double volume() const { return Dimension<dim>::volume(radius_); }

    RegionMeasurement<dim> measure(const Simulation<dim> &sim) const;

    /// Volume of a particle (centre x, radius r) that lies inside the region.
    double volume_inside(const Vector<dim> &x, double r) const;

  private:
    std::string name_;
    Vector<dim> centre_;
    double      radius_;
  };
} // namespace dem
