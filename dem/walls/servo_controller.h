// Servo control of walls: a stress target (PFC) or a strain rate.
#pragma once

#include <dem/simulation.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

namespace dem
{
  /// Set the velocity component along unit `direction` of walls `walls` to v,
  /// keeping the other components.
  template <int dim>
  void set_wall_velocity_along(Simulation<dim> &sim, const std::vector<std::size_t> &walls,
                               const Vector<dim> &direction, const double v)
  {
    for (const auto w : walls)
      {
        Vector<dim> &u = sim.walls[w].velocity;
        u += (v - u.dot(direction)) * direction;
      }
  }

  /**
   * Holds a stress on a group of walls that move together along `direction`
   * (unit, pointing into the specimen), the classic PFC 3/4 servo
   * (DESIGN.md section 3):
   *
   *   v = G (sigma_target - sigma_measured),  G = alpha A / (k_total dt),
   *
   * with sigma_measured the compressive stress the particles put on the walls
   * (their load along -direction over the loaded area A), k_total the sum of the
   * normal stiffnesses of the touching contacts on the walls, alpha about 0.5,
   * and |v| capped by `max_velocity`. Positive v moves the walls into the
   * specimen. With no contact the walls advance at the cap. Only the component
   * of the walls' velocity along `direction` is set.
   *
   * A proportional servo lags while the walls must keep moving (a specimen
   * that dilates or creeps): at wall speed u the stress settles u / G off the
   * target. With integral steps N > 0 an integral term removes that lag (PI
   * control): each update adds G (sigma_target - sigma_measured) / N to a drift
   * velocity v_i, and v = G (sigma_target - sigma_measured) + v_i, capped, with
   * v_i itself capped at the maximum velocity. N of some hundred steps is far
   * slower than the proportional response (a few steps at alpha 0.5), which
   * keeps the loop stable.
   *
   * Use it as an end-of-step hook (after the forces of the step are known).
   */
  template <int dim>
  class ServoController
  {
  public:
    /// The loaded area (3D) or length (2D, unit thickness) now [m^2] or [m].
    using AreaFunction = std::function<double(const Simulation<dim> &)>;

    ServoController(std::vector<std::size_t> walls, const Vector<dim> &direction, AreaFunction area,
                    const double target_stress, const double max_velocity, const double gain_factor = 0.5)
        : walls_(std::move(walls)), direction_(direction.normalized()), area_(std::move(area)),
          target_(target_stress), max_velocity_(max_velocity), alpha_(gain_factor)
    {
      if (walls_.empty())
        throw std::invalid_argument("a servo needs at least one wall");
      if (!(max_velocity > 0))
        throw std::invalid_argument("the servo's maximum velocity must be positive");
    }

    /**
     * A radial servo: holds a stress on cylinder walls by changing their
     * radius (a confining cylinder). The measured stress is the walls' outward
     * radial load (Wall::radial_load) over `area` (the loaded lateral area);
     * positive v shrinks the radius. The gain is the same: a radius change of
     * v dt changes every contact's overlap by v dt.
     */
    static ServoController radial(std::vector<std::size_t> walls, AreaFunction area,
                                  const double target_stress, const double max_velocity,
                                  const double gain_factor = 0.5)
    {
      ServoController s(std::move(walls), Vector<dim>::Unit(0), std::move(area), target_stress, max_velocity,
                        gain_factor);
      s.radial_ = true;
      s.direction_.setZero();
      return s;
    }
    bool is_radial() const { return radial_; }

    void set_target(const double stress) { target_ = stress; }
    /// Integral steps N of the PI control; 0 (the default): proportional only.
    void set_integral_steps(const double n)
    {
      if (!(n >= 0))
        throw std::invalid_argument("the servo's integral steps must not be negative");
      integral_steps_ = n;
      drift_          = 0;
    }
    double integral_steps() const { return integral_steps_; }

    /// What the servo carries from one step to the next (for a restart).
    struct State
    {
      double measured = 0, velocity = 0, drift = 0;
    };
    State state() const { return {measured_, velocity_, drift_}; }
    void  restore(const State &s)
    {
      measured_ = s.measured;
      velocity_ = s.velocity;
      drift_    = s.drift;
    }
    double target() const { return target_; }

    /// Compressive stress on the walls at the last update [Pa].
    double measured_stress() const { return measured_; }
    /// Velocity along `direction` set at the last update [m/s].
    double velocity() const { return velocity_; }
    /// Relative error |sigma - target| / |target| at the last update.
    double relative_error() const
    {
      return target_ != 0 ? std::abs(measured_ - target_) / std::abs(target_) : 0.0;
    }

    /// Measure and set the walls' velocity for the next step.
    void update(Simulation<dim> &sim)
    {
      double load = 0, stiffness = 0;
      for (const auto w : walls_)
        {
          load += radial_ ? sim.walls[w].radial_load : -sim.walls[w].force.dot(direction_);
          // A step's change of the wall's velocity changes its load at once
          // through the dashpots: c / dt beside the springs' k (without it
          // the loop is unstable above a damping ratio of about 0.05).
          stiffness += sim.wall_normal_stiffness(w) + sim.walls[w].normal_damping / sim.time_step();
        }
      const double area = area_(sim);
      measured_         = area > 0 ? load / area : 0.0;
      if (stiffness > 0)
        {
          const double gain         = alpha_ * area / (stiffness * sim.time_step());
          const double proportional = gain * (target_ - measured_);
          if (integral_steps_ > 0)
            drift_ = std::clamp(drift_ + proportional / integral_steps_, -max_velocity_, max_velocity_);
          velocity_ = std::clamp(proportional + drift_, -max_velocity_, max_velocity_);
        }
      else
        velocity_ = target_ > 0 ? max_velocity_ : 0.0;
      if (radial_)
        for (const auto w : walls_)
          sim.walls[w].radial_velocity = -velocity_;
      else
        set_wall_velocity_along(sim, walls_, direction_, velocity_);
    }

  private:
    std::vector<std::size_t> walls_;
    Vector<dim>              direction_;
    AreaFunction             area_;
    double                   target_, max_velocity_, alpha_;
    double                   measured_ = 0, velocity_ = 0;
    double                   integral_steps_ = 0, drift_ = 0;
    bool                     radial_ = false;
  };

  /**
   * Strain-rate control: moves a group of walls along `direction` (unit, into
   * the specimen) at v = share x rate x L, with L the current specimen length
   * along that direction, so that the specimen shortens at the constant
   * (logarithmic) strain rate `rate` [1/s]: dL/dt = -rate L. With two opposite
   * platens each takes share = 1/2. Use it as an end-of-step hook.
   */
  template <int dim>
  class StrainRateController
  {
  public:
    using LengthFunction = std::function<double(const Simulation<dim> &)>;

    StrainRateController(std::vector<std::size_t> walls, const Vector<dim> &direction, LengthFunction length,
                         const double rate, const double share = 1.0)
        : walls_(std::move(walls)), direction_(direction.normalized()), length_(std::move(length)),
          rate_(rate), share_(share)
    {
      if (walls_.empty())
        throw std::invalid_argument("a strain-rate controller needs at least one wall");
    }

    void   set_rate(const double rate) { rate_ = rate; }
    double rate() const { return rate_; }

    /// Set the walls' velocity along `direction` for the next step.
    void update(Simulation<dim> &sim)
    {
      set_wall_velocity_along(sim, walls_, direction_, share_ * rate_ * length_(sim));
    }

  private:
    std::vector<std::size_t> walls_;
    Vector<dim>              direction_;
    LengthFunction           length_;
    double                   rate_, share_;
  };
} // namespace dem
