// Mohr-Coulomb perfect plasticity with non-associated flow: the stress update
// (return mapping in principal stresses) and its consistent tangent.
#pragma once

#include <fem/zone.h>

#include <deal.II/base/symmetric_tensor.h>

namespace fem
{
  /// What a stress update did at one point.
  struct StressUpdate
  {
    Stress stress;           ///< the admissible stress
    Stress plastic_strain;   ///< plastic strain increment
    bool   plastic  = false; ///< the trial stress was outside the yield surface
    int    surfaces = 0;     ///< 0 elastic, 1 a face, 2 an edge, 3 the apex
  };

  /**
   * Return of the elastic trial stress `trial` (tension positive) onto the
   * Mohr-Coulomb surface f = (s1 - s3) + (s1 + s3) sin(phi) - 2 c cos(phi)
   * (s1 >= s2 >= s3) with the plastic potential g of the same form with the
   * dilation angle psi, as in de Souza Neto, Peric and Owen, Computational
   * Methods for Plasticity, 2008, section 8.2: first onto the face, then onto
   * the edge the face return overshoots, then onto the apex (s = c cot phi).
   * A tension cutoff (zone.tensile_strength) caps every principal stress.
   * An elastic zone (zone.plastic false) returns the trial stress.
   */
  StressUpdate mohr_coulomb_update(const Stress &trial, const Zone &zone);

  /// The consistent tangent d stress / d strain of the update from `start`
  /// with the strain increment `strain` (forward differences; exact elastic
  /// stiffness where the update is elastic), in `dim` dimensions (plane strain
  /// for 2).
  template <int dim>
  dealii::SymmetricTensor<4, dim> mohr_coulomb_tangent(const Stress &start, const Stress &strain,
                                                       const Zone &zone, const StressUpdate &update);
} // namespace fem
