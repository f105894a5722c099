// Material zones of the finite-element far field.
#pragma once

#include <deal.II/base/symmetric_tensor.h>

#include <cmath>
#include <string>

namespace fem
{
  /// Stress in three dimensions: in plane strain the out-of-plane normal
  /// stress is carried with the in-plane ones (tension positive throughout).
  using Stress = dealii::SymmetricTensor<2, 3>;

  /// A linear elastic zone (isotropic); the elastoplastic models extend it.
  struct Zone
  {
    std::string name;
    double      youngs_modulus = 1.0e8; ///< E [Pa]
    double      poisson_ratio  = 0.3;   ///< nu [-]
    double      density        = 2000;  ///< rho [kg/m^3]
    /// Mohr-Coulomb perfect plasticity (else linear elastic).
    bool   plastic          = false;
    double cohesion         = 0;  ///< c [Pa]
    double friction_angle   = 30; ///< phi [degrees]
    double dilation_angle   = 0;  ///< psi [degrees], at most phi
    double tensile_strength = -1; ///< tension cutoff [Pa]; negative: c cot(phi) (the apex)

    double shear_modulus() const { return youngs_modulus / (2 * (1 + poisson_ratio)); }
    double lame_lambda() const
    {
      return youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio));
    }
    double bulk_modulus() const { return youngs_modulus / (3 * (1 - 2 * poisson_ratio)); }
    /// Constrained (oedometric) modulus lambda + 2 G.
    double constrained_modulus() const { return lame_lambda() + 2 * shear_modulus(); }
    double p_wave_speed() const { return std::sqrt(constrained_modulus() / density); }
    double s_wave_speed() const { return std::sqrt(shear_modulus() / density); }

    /// Elastic stress increment of a strain increment (3D, small strain).
    Stress elastic_stress(const Stress &strain) const
    {
      return lame_lambda() * dealii::trace(strain) * dealii::unit_symmetric_tensor<3>() +
             2 * shear_modulus() * strain;
    }
  };
} // namespace fem
