// Materials of particles and walls.
#pragma once

#include <dem/core/parameter_schema.h>

#include <string>

namespace dem
{
  /**
   * A material: what every contact law needs (density, friction) plus the
   * contact law's own per-body parameters (see the law's `entries()`).
   *
   * Walls have materials too; their density is not used.
   */
  struct Material
  {
    std::string name = "default";
    /// Density [kg/m^3]; discs are of unit thickness.
    double density = 2630.0;
    /// Coulomb friction coefficient [-]; a contact takes the smaller of its two
    /// bodies' coefficients (PFC convention).
    double friction = 0.5;
    /// Contact-law parameters by entry name (e.g. "normal stiffness").
    ParameterValues contact;
  };
} // namespace dem
