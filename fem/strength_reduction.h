// Factor of safety by strength reduction: the largest factor F by which the
// strengths can be divided (c / F, tan(phi) / F) with the model still in
// equilibrium under gravity.
#pragma once

#include <fem/far_field.h>

#include <functional>
#include <map>
#include <vector>

namespace fem
{
  struct StrengthReductionSettings
  {
    double       first_factor   = 1.0;  ///< the first trial
    double       tolerance      = 0.01; ///< width of the final bracket [-]
    unsigned int gravity_steps  = 4;    ///< gravity applied in this many steps (halved where needed)
    unsigned int max_iterations = 60;   ///< Newton iterations per step before "no equilibrium"
    double       residual       = 1e-5; ///< out-of-balance force that is equilibrium (of the weight)
  };

  /// One trial factor.
  struct StrengthReductionTrial
  {
    double       factor;
    bool         stable;            ///< every gravity step converged
    unsigned int newton_iterations; ///< all steps
    double       displacement;      ///< at the monitor point after the last converged step [m]
  };

  struct StrengthReductionResult
  {
    double                              factor_of_safety = 0; ///< middle of the final bracket
    double                              stable_factor    = 0; ///< largest factor found stable
    double                              failed_factor    = 0; ///< smallest factor found unstable
    std::vector<StrengthReductionTrial> trials;
  };

  /// The zone with strengths divided by `factor`: c / F, tan(phi) / F, and the
  /// dilation angle at most the reduced friction angle.
  Zone reduced_zone(const Zone &zone, double factor);

  /**
   * Strength reduction on `field` (set up, with its boundary conditions):
   * each trial starts from no stress, reduces the strengths of `zones`, and
   * applies `gravity` in steps; no convergence within the iteration limit is
   * failure (Griffiths and Lane, Slope stability analysis by finite elements,
   * Geotechnique 49(3), 1999). Factors are raised by 0.25 from the first
   * trial until one fails, then the bracket is bisected. The field is left in
   * the state of the largest stable factor (its plastic strain shows the
   * mechanism). `progress` is told of every trial.
   */
  template <int dim>
  StrengthReductionResult
  strength_reduction(FarField<dim> &field, const std::map<dealii::types::material_id, Zone> &zones,
                     const dealii::Tensor<1, dim> &gravity, const dealii::Point<dim> &monitor,
                     const StrengthReductionSettings                           &settings,
                     const std::function<void(const StrengthReductionTrial &)> &progress = {});
} // namespace fem
