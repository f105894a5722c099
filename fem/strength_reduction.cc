#include <fem/strength_reduction.h>

#include <cmath>
#include <stdexcept>

namespace fem
{
  Zone reduced_zone(const Zone &zone, double factor)
  {
    Zone z = zone;
    if (!zone.plastic)
      return z;
    z.cohesion       = zone.cohesion / factor;
    z.friction_angle = std::atan(std::tan(zone.friction_angle * M_PI / 180) / factor) * 180 / M_PI;
    z.dilation_angle = std::min(zone.dilation_angle, z.friction_angle);
    if (zone.tensile_strength >= 0)
      z.tensile_strength = zone.tensile_strength / factor;
    return z;
  }

  template <int dim>
  StrengthReductionResult
  strength_reduction(FarField<dim> &field, const std::map<dealii::types::material_id, Zone> &zones,
                     const dealii::Tensor<1, dim> &gravity, const dealii::Point<dim> &monitor,
                     const StrengthReductionSettings                           &settings,
                     const std::function<void(const StrengthReductionTrial &)> &progress)
  {
    if (!(settings.first_factor > 0) || !(settings.tolerance > 0) || settings.gravity_steps == 0)
      throw std::invalid_argument(
          "strength reduction: needs a first factor > 0, a tolerance > 0 and a gravity step");
    auto trial = [&](double factor) {
      field.reset_state();
      for (const auto &[id, zone] : zones)
        field.set_zone(id, reduced_zone(zone, factor));
      StrengthReductionTrial t{factor, true, 0, 0};
      // Gravity in steps; a step without convergence is retried at half the
      // size, and failure is a step 1/8 of the first that still fails.
      const double first_step = 1.0 / settings.gravity_steps;
      double       applied = 0, step = first_step;
      while (applied < 1 - 1e-12)
        {
          const double next = std::min(1.0, applied + step);
          field.set_gravity(gravity * next);
          const SolveReport r = field.solve_static(settings.residual, settings.max_iterations);
          t.newton_iterations += r.newton_iterations;
          if (r.converged)
            applied = next;
          else if ((step /= 2) < first_step / 8)
            {
              t.stable = false;
              break;
            }
        }
      t.displacement = field.displacement_at(monitor).norm();
      if (progress)
        progress(t);
      return t;
    };

    StrengthReductionResult result;
    double                  low = 0, high = 0;
    double                  factor = settings.first_factor;
    // Bracket: step up (or down) by 0.25 until the outcome changes.
    StrengthReductionTrial first = trial(factor);
    result.trials.push_back(first);
    if (first.stable)
      {
        low = factor;
        for (;;)
          {
            factor += 0.25;
            const StrengthReductionTrial t = trial(factor);
            result.trials.push_back(t);
            if (!t.stable)
              {
                high = factor;
                break;
              }
            low = factor;
            if (factor > 100)
              throw std::runtime_error("strength reduction: still stable at F = 100; is anything loaded?");
          }
      }
    else
      {
        high = factor;
        for (;;)
          {
            factor                         = std::max(factor - 0.25, factor / 2);
            const StrengthReductionTrial t = trial(factor);
            result.trials.push_back(t);
            if (t.stable)
              {
                low = factor;
                break;
              }
            high = factor;
            if (factor < 0.01)
              throw std::runtime_error("strength reduction: no equilibrium even at F = 0.01");
          }
      }
    while (high - low > settings.tolerance)
      {
        const double                 middle = (low + high) / 2;
        const StrengthReductionTrial t      = trial(middle);
        result.trials.push_back(t);
        (t.stable ? low : high) = middle;
      }
    result.stable_factor    = low;
    result.failed_factor    = high;
    result.factor_of_safety = (low + high) / 2;
    // Leave the field at the largest stable factor.
    if (result.trials.back().factor != low)
      trial(low);
    for (const auto &[id, zone] : zones)
      field.set_zone(id, zone);
    return result;
  }

  template StrengthReductionResult
  strength_reduction<2>(FarField<2> &, const std::map<dealii::types::material_id, Zone> &,
                        const dealii::Tensor<1, 2> &, const dealii::Point<2> &,
                        const StrengthReductionSettings &,
                        const std::function<void(const StrengthReductionTrial &)> &);
  template StrengthReductionResult
  strength_reduction<3>(FarField<3> &, const std::map<dealii::types::material_id, Zone> &,
                        const dealii::Tensor<1, 3> &, const dealii::Point<3> &,
                        const StrengthReductionSettings &,
                        const std::function<void(const StrengthReductionTrial &)> &);
} // namespace fem
