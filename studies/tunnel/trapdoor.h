// The trapdoor test of arching (Terzaghi 1936, 1943): a granular layer of
// height H on a rough base, a strip of width 2 B in the base lowered
// slowly; the load on the strip falls as the soil above it hangs on the
// soil beside it. Terzaghi's arching formula for the vertical stress on the
// strip, B its half width (Terzaghi, Theoretical Soil Mechanics, 1943,
// section 68; no surcharge, no cohesion):
//
//   sigma_v = gamma B (1 - exp(-K tan(phi) H / B)) / (K tan(phi)).
#pragma once

#include <dem/simulation.h>

#include <functional>
#include <string>
#include <vector>

namespace studies::tunnel
{
  /// Terzaghi's vertical stress on a trapdoor of half width B under a layer
  /// of height H, unit weight gamma, lateral stress ratio K and friction
  /// angle phi [deg] [Pa]. Throws std::invalid_argument for K tan(phi) or a
  /// size not above 0.
  double terzaghi_arching_stress(double unit_weight, double half_width, double height, double k, double phi);

  /// The lateral stress ratios of the arching formula, from phi [deg]:
  /// Jaky's K0 = 1 - sin(phi), Rankine's active (1 - sin) / (1 + sin),
  /// Krynine's (1945) (1 - sin^2) / (1 + sin^2) (a principal stress turned
  /// to the vertical slip surface), or one (Terzaghi's measurement near the
  /// trapdoor). Throws std::invalid_argument for another name.
  double arching_k(const std::string &name, double phi);

  /// How the trapdoor is lowered and its load recorded.
  struct TrapdoorSettings
  {
    double half_width   = 1;     ///< B [m]
    double velocity     = 0.05;  ///< of the trapdoor, down [m/s]
    double displacement = 0.2;   ///< the trapdoor's travel [m]
    double interval     = 0.002; ///< of travel between records [m]
    /// Unbalanced ratio and step cap of the settling after the base is split.
    double      equilibrium_ratio = 1e-4;
    std::size_t max_settle_steps  = 500000;
  };

  /// What lowering the trapdoor measured.
  struct TrapdoorResult
  {
    /// At each record: the trapdoor's travel [m], the mean vertical stress on
    /// it over the steps since the last record and on the base beside it,
    /// within B of its edges [Pa].
    std::vector<double> displacement, door, beside;
    double              at_rest = 0;                 ///< on the trapdoor before it moves [Pa]
    double              minimum = 0, at_minimum = 0; ///< the least stress and the travel there
    double              final = 0;                   ///< the mean over the last tenth of the travel [Pa]
    /// sxx / syy of a measurement circle over the trapdoor at rest.
    double      k_at_rest = 0;
    std::size_t steps     = 0;
  };

  /**
   * Lower a trapdoor in the base of the layer in `sim` (built by
   * slope::build_dem_slope(): its base wall "slope base" spans the box at
   * y = 0; the layer at rest): the base is cut into the trapdoor (|x| < B,
   * wall "trapdoor") and the base beside it, the layer settles again, then
   * the trapdoor moves down at the velocity for its travel. `height` is the
   * layer's, for the circle of K. `progress`, if given, is told the travel
   * every ten seconds. Throws std::runtime_error where the settling does not
   * reach its ratio.
   */
  TrapdoorResult lower_trapdoor(dem::Simulation<2> &sim, double height, const TrapdoorSettings &settings,
                                const std::function<void(double)> &progress = {});
} // namespace studies::tunnel
