// PFC specimen method 1: radius expansion to a target porosity.
#pragma once

#include <dem/core/material.h>
#include <dem/core/particle_store.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace dem
{
  /// Solid volume of all particles (2D: area x unit thickness) [m^3].
  template <int dim>
  double solid_volume(const ParticleStore<dim> &p)
  {
    double v = 0;
    for (const double r : p.radius)
      v += Dimension<dim>::volume(r);
    return v;
  }

  /**
   * Multiply every radius by the factor that gives porosity `target` in a region
   * of volume `region_volume` (overlaps not counted, as in PFC):
   * m = ((1 - n_target) / (1 - n_now))^(1/dim). Masses and inertias follow the
   * new radii with each particle's material density. Returns m.
   */
  template <int dim>
  double expand_radii_to_porosity(ParticleStore<dim> &p, const std::vector<Material> &materials,
                                  const double region_volume, const double target)
  {
    if (!(target > 0 && target < 1))
      throw std::invalid_argument("the target porosity must be in (0, 1)");
    const double now = 1 - solid_volume(p) / region_volume;
    if (!(now < 1))
      throw std::invalid_argument("radius expansion needs particles in the region");
    const double m = std::pow((1 - target) / (1 - now), 1.0 / dim);
    for (std::size_t i = 0; i < p.size(); ++i)
      p.set_radius(i, p.radius[i] * m, materials[p.material[i]].density);
    return m;
  }
} // namespace dem
