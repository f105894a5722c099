#include <dem/generate/relaxation.h>
#include <dem/measure/measurement_region.h>
#include <dem/walls/servo_controller.h>
#include <studies/common/stage_loop.h>
#include <studies/dam/dem_dam.h>
#include <studies/slope/dem_slope.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace studies::dam
{
  namespace
  {
    using Segment = dem::WallShape<2>::Segment;

    /// Mean and largest of the highest disc tops over [from, to], per stretch of `width`.
    std::pair<double, double> deposit_top(const dem::Simulation<2> &sim, const double from, const double to,
                                          const double width)
    {
      const auto tops = slope::highest_tops(sim.particles.position, sim.particles.radius, from, to, 0, width);
      double     sum = 0, highest = 0;
      for (const auto &t : tops)
        {
          sum += t[1];
          highest = std::max(highest, t[1]);
        }
      return {sum / static_cast<double>(tops.size()), highest};
    }

    /// Put a segment wall at height y across [left, right] (at rest).
    void place_plate(dem::Simulation<2> &sim, const std::size_t w, const double left, const double right,
                     const double y)
    {
      sim.walls[w].shape    = Segment{{left, y}, {right, y}};
      sim.walls[w].centre   = dem::Vector<2>(0.5 * (left + right), y);
      sim.walls[w].velocity = dem::Vector<2>::Zero();
      sim.request_rebuild();
    }
  } // namespace

  BuiltDam build_dem_dam(dem::Simulation<2> &sim, const DamSection &section, const std::uint16_t soil,
                         const std::uint16_t wall, const DemDamSettings &s,
                         const std::function<void(const std::string &)> &progress)
  {
    section.check();
    if (s.lifts < 1)
      throw std::invalid_argument("dam: at least one lift");
    const double         left = section.left(), right = section.right(), H = section.height;
    const double         fill = s.fill_height * H, wall_top = 2 * fill, parked = 4 * fill;
    const double         d = 2 * s.radii.maximum;
    const dem::Vector<2> centre(0.5 * (left + right), 0.5 * wall_top);
    sim.walls.emplace_back("dam base", Segment{{left, 0}, {right, 0}}, centre, wall);
    sim.walls.emplace_back("dam upstream side", Segment{{left, 0}, {left, wall_top}}, centre, wall);
    sim.walls.emplace_back("dam downstream side", Segment{{right, 0}, {right, wall_top}}, centre, wall);
    sim.walls.emplace_back("dam plate", Segment{{left, parked}, {right, parked}},
                           dem::Vector<2>(centre[0], parked), wall);
    const std::size_t plate    = sim.walls.size() - 1;
    auto              settings = sim.settings();
    settings.reorder_interval  = 0; // the shaking follows the discs by index
    sim.set_settings(settings);
    const double density = sim.materials.at(soil).density;

    BuiltDam      built;
    std::uint64_t next_id = 1;
    double        top     = 0; // the highest disc top so far
    for (int k = 0; k < s.lifts; ++k)
      {
        Lift              lift;
        const std::size_t first = sim.particles.size();
        const auto placed = dem::distribute_with_overlap<2>(s.porosity, s.radii, dem::Vector<2>(left, top),
                                                            dem::Vector<2>(right, top + fill / s.lifts),
                                                            s.seed + static_cast<std::uint64_t>(k),
                                                            s.overlap_limit);
        for (const auto &p : placed)
          sim.particles.add(p.centre, p.radius, density, soil, next_id++);
        lift.n_particles = placed.size();
        // The new lift relaxed without gravity, the discs below held.
        std::vector<std::uint8_t> fixity(sim.particles.fixity.begin(), sim.particles.fixity.begin() + first);
        for (std::size_t i = 0; i < first; ++i)
          sim.particles.fixity[i] = dem::fixity::all;
        settings         = sim.settings();
        settings.gravity = dem::Vector<2>::Zero();
        sim.set_settings(settings);
        sim.initialize();
        lift.steps += dem::relax_overlaps(sim, s.relaxation_tolerance, s.relaxation_steps,
                                          relaxation_progress("lift " + std::to_string(k + 1),
                                                              s.relaxation_tolerance, s.relaxation_steps,
                                                              10));
        std::copy(fixity.begin(), fixity.end(), sim.particles.fixity.begin());
        settings.gravity = dem::Vector<2>(0, -s.gravity);
        sim.set_settings(settings);
        const std::string name = "lift " + std::to_string(k + 1);
        lift.steps += slope::settle(sim, s.lift_ratio, s.max_settle_steps, name, "", "dam", progress,
                                    "lift equilibrium ratio");
        lift.top = deposit_top(sim, left, right, d).first;
        if (s.compaction_pressure > 0)
          {
            // The plate just above the lift, pressed down by a servo to the
            // pressure, held until the lift is at rest under it, parked again.
            place_plate(sim, plate, left, right, deposit_top(sim, left, right, d).second + 0.25 * d);
            dem::ServoController<2> servo(
                {plate}, dem::Vector<2>(0, -1), [w = right - left](const dem::Simulation<2> &) { return w; },
                s.compaction_pressure, 2e-3 * d / sim.time_step());
            std::size_t steps = 0, held = 0;
            SettleShare compacted;
            StageClock  clock;
            while (held < 2000)
              {
                sim.step();
                servo.update(sim);
                ++steps;
                held = servo.relative_error() < 0.02 && sim.unbalanced_ratio() < 10 * s.lift_ratio ? held + 1
                                                                                                   : 0;
                if (progress && steps % 20000 == 0)
                  {
                    const double       share = std::max(static_cast<double>(steps) / s.max_settle_steps,
                                                        compacted(sim.unbalanced_ratio(), 10 * s.lift_ratio,
                                                                  servo.relative_error(), 0.02));
                    std::ostringstream m;
                    m << name << ": compacting, step " << steps << ", plate stress "
                      << servo.measured_stress() << " Pa, unbalanced ratio " << sim.unbalanced_ratio()
                      << " | "
                      << clock.report({name + ": compacting", share, -1, sim.n_steps(), sim.time(),
                                       sim.unbalanced_ratio()});
                    progress(m.str());
                  }
                if (steps >= s.max_settle_steps)
                  {
                    std::ostringstream m;
                    m << "dam: the plate did not compact " << name << " to the compaction pressure "
                      << s.compaction_pressure << " Pa in " << s.max_settle_steps << " steps (stress "
                      << servo.measured_stress() << " Pa; 'settling steps', 'compaction pressure')";
                    throw std::runtime_error(m.str());
                  }
              }
            lift.steps += steps;
            place_plate(sim, plate, left, right, parked);
            lift.steps += slope::settle(sim, s.lift_ratio, s.max_settle_steps, name + " after compaction", "",
                                        "dam", progress, "lift equilibrium ratio");
          }
        lift.compacted = deposit_top(sim, left, right, d).first;
        top            = deposit_top(sim, left, right, d).second;
        built.steps += lift.steps;
        built.lifts.push_back(lift);
        if (progress)
          {
            std::ostringstream m;
            m << name << " of " << s.lifts << ": " << lift.n_particles << " discs, top at " << lift.compacted
              << " m (" << lift.steps << " steps)";
            progress(m.str());
          }
      }
    built.n_distributed = sim.particles.size();

    // The lifts must cover the section; the trim to it (the discs whose
    // centres lie above its faces and crest).
    std::tie(built.n_trimmed, built.mass_trimmed) = slope::cut_to_surface(sim, section.profile(), d,
                                                                          "dam: the top of the lifts");
    built.steps += slope::settle(sim, s.equilibrium_ratio, s.max_settle_steps, "the trimmed dam",
                                 ": do its faces stand at all?", "dam", progress);
    built.ratio        = sim.unbalanced_ratio();
    built.n_particles  = sim.particles.size();
    built.mass         = sim.total_mass();
    built.porosity     = 1 - slope::solid_area(sim) / section.area();
    built.bulk_density = built.mass / section.area();
    return built;
  }

  std::vector<StressPoint> axis_stress_profile(const dem::Simulation<2> &sim, const DamSection &section,
                                               const double bulk_density, const double gravity, const int n,
                                               const double radius)
  {
    return slope::stress_column(sim, 0, 0, section.height, bulk_density, gravity, n, radius);
  }

  Instrument make_instrument(const dem::Simulation<2> &sim, const std::string &name,
                             const dem::Vector<2> &centre, const double radius)
  {
    Instrument in{name, centre, {}};
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      if ((sim.particles.position[i] - centre).norm() <= radius)
        in.discs.push_back(i);
    if (in.discs.empty())
      throw std::runtime_error("dam: no disc within the instrument '" + name +
                               "'s circle; widen it ('instrument radius')");
    return in;
  }

  dem::Vector<2> instrument_mean(const dem::Simulation<2> &sim, const Instrument &in,
                                 const std::vector<dem::Vector<2>> &field)
  {
    dem::Vector<2> sum = dem::Vector<2>::Zero();
    double         m   = 0;
    for (const auto i : in.discs)
      {
        sum += sim.particles.mass[i] * field[i];
        m += sim.particles.mass[i];
      }
    return sum / m;
  }

  ShakeResult shake(dem::Simulation<2> &sim, const DamSection &section, const dem::GroundMotion &motion,
                    const ShakeSettings &s, const std::function<void(double, double, double)> &progress,
                    const std::function<void(const ShakeResult &)> &checkpoint,
                    const std::size_t checkpoint_samples, const ShakeResult *resume)
  {
    const auto                     clock_start = std::chrono::steady_clock::now();
    ShakeResult                    r;
    const std::vector<std::size_t> shaken{sim.wall_index("dam base"), sim.wall_index("dam upstream side"),
                                          sim.wall_index("dam downstream side")};
    if (resume)
      r = *resume;
    else
      {
        for (const double h : s.heights)
          {
            const double       y = std::clamp(h, s.radius, section.height - s.radius);
            std::ostringstream name;
            name << "axis at " << h << " m";
            r.instruments.push_back(make_instrument(sim, name.str(), dem::Vector<2>(0, y), s.radius));
          }
        r.velocity_x.resize(r.instruments.size());
        r.displacement_x.resize(r.instruments.size());
        r.displacement_y.resize(r.instruments.size());
        for (const auto &in : r.instruments)
          r.instrument_start.push_back(instrument_mean(sim, in, sim.particles.position));
        r.start_positions = sim.particles.position;
        r.mass_before     = sim.total_mass();
        r.t0              = sim.time();
        r.damping_before  = sim.settings().local_damping;
        r.base_start      = sim.walls[shaken[0]].centre[0];
      }
    const auto &start = r.instrument_start;

    // The damping of the shaking, put back at the end (also on a throw).
    struct Damping
    {
      dem::Simulation<2> &sim;
      double              original;
      ~Damping()
      {
        auto settings          = sim.settings();
        settings.local_damping = original;
        sim.set_settings(settings);
        for (const auto w : {"dam base", "dam upstream side", "dam downstream side"})
          sim.walls[sim.wall_index(w)].velocity = dem::Vector<2>::Zero();
      }
    } restore{sim, r.damping_before};
    auto settings          = sim.settings();
    settings.local_damping = s.local_damping;
    sim.set_settings(settings);

    // The steps and the steps between samples, fixed at the start (the model
    // may choose its time step again as it goes; a restart keeps them).
    const double duration = motion.end_time() - motion.start_time() + s.after;
    if (!resume)
      {
        const double dt = sim.time_step();
        r.every = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(s.sample_interval / dt)));
        r.steps = static_cast<std::size_t>(std::ceil(duration / dt));
        r.dt    = static_cast<double>(r.every) * dt;
      }
    const std::size_t every = r.every, steps = r.steps;
    const double      t0 = r.t0;
    // A sample: where the base and the instruments are, and their velocities
    // as the mean over the interval since the last sample (the change of
    // position over it): a boxcar average, so that the rattle of the contacts,
    // far above the Nyquist frequency of the samples, does not alias into them.
    auto sample = [&] {
      const double t      = sim.time() - t0;
      const double u      = sim.walls[shaken[0]].centre[0] - r.base_start;
      const bool   first  = r.time.empty();
      const double span   = first ? 1.0 : t - r.time.back();
      const double u_last = first ? 0.0 : r.base_displacement.back();
      r.time.push_back(t);
      r.base_velocity.push_back(first ? 0.0 : (u - u_last) / span);
      r.base_displacement.push_back(u);
      r.record_acceleration.push_back(motion.acceleration(motion.start_time() + t));
      for (std::size_t k = 0; k < r.instruments.size(); ++k)
        {
          const dem::Vector<2> x = instrument_mean(sim, r.instruments[k], sim.particles.position) - start[k];
          r.velocity_x[k].push_back(first ? 0.0 : (x[0] - (r.displacement_x[k].back() + u_last)) / span);
          r.displacement_x[k].push_back(x[0] - u);
          r.displacement_y[k].push_back(x[1]);
        }
      r.energy.push_back(sim.energy());
    };
    if (!resume)
      sample();
    for (std::size_t n = r.next_step; n <= steps; ++n)
      {
        // The walls move from t to t + dt at the velocity of t + dt / 2: their
        // displacement follows the record by the midpoint rule.
        const double         t = motion.start_time() + sim.time() - t0 + 0.5 * sim.time_step();
        const dem::Vector<2> v(motion.velocity(t), 0);
        for (const auto w : shaken)
          sim.walls[w].velocity = v;
        sim.step();
        if (n % every == 0)
          {
            sample();
            if (progress && n % (100 * every) == 0)
              progress(sim.time() - t0, duration,
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count());
            if (checkpoint && checkpoint_samples > 0 && n < steps && (n / every) % checkpoint_samples == 0)
              {
                r.next_step = n + 1;
                checkpoint(r);
              }
          }
      }
    r.next_step = steps + 1;
    // The samples' mean spacing (the time step may have changed on the way).
    if (r.time.size() > 1)
      r.dt = (r.time.back() - r.time.front()) / static_cast<double>(r.time.size() - 1);

    // What the shaking left: displacements relative to the base, the sliding mass.
    const double u_end = sim.walls[shaken[0]].centre[0] - r.base_start;
    r.displacement.resize(sim.particles.size());
    double solid = 0;
    bool   first = true;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      {
        r.displacement[i] = sim.particles.position[i] - r.start_positions[i] - dem::Vector<2>(u_end, 0);
        const auto &x     = sim.particles.position[i];
        if (x[0] - u_end < section.upstream_toe() || x[0] - u_end > section.downstream_toe())
          {
            ++r.n_ravelled;
            r.ravelled_mass += sim.particles.mass[i];
          }
        if (x[0] < section.left() + u_end - 1e-9 || x[0] > section.right() + u_end + 1e-9 || x[1] < -1e-9)
          ++r.outside_box;
        if (r.displacement[i].norm() > s.moved_threshold)
          {
            r.sliding.push_back(i);
            r.sliding_mass += sim.particles.mass[i];
            solid += dem::pi * sim.particles.radius[i] * sim.particles.radius[i];
            const auto &p = r.start_positions[i];
            if (first)
              {
                r.slide_x_min = r.slide_x_max = p[0];
                r.slide_y_min = r.slide_y_max = p[1];
                first                         = false;
              }
            r.slide_x_min = std::min(r.slide_x_min, p[0]);
            r.slide_x_max = std::max(r.slide_x_max, p[0]);
            r.slide_y_min = std::min(r.slide_y_min, p[1]);
            r.slide_y_max = std::max(r.slide_y_max, p[1]);
          }
      }
    r.sliding_area = solid / (1 - s.porosity);
    r.mass_after   = sim.total_mass();
    r.wall_clock   = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
    return r;
  }

  PulseTest pulse_test(dem::Simulation<2> &sim, const DamSection &section, const double frequency,
                       const double peak, ShakeSettings s)
  {
    PulseTest t;
    t.frequency = frequency;
    dem::AccelerationRecord pulse;
    for (int k = 0; k <= 200; ++k)
      {
        pulse.time.push_back(k / (200 * frequency));
        pulse.acceleration.push_back(std::sin(2 * M_PI * k / 200.0));
      }
    const dem::GroundMotion motion(pulse, peak, dem::GroundMotion::Baseline::none);
    s.sample_interval = sim.time_step();
    t.r               = shake(sim, section, motion, s);
    const auto &r     = t.r;
    // The arrival: the pulse's front, the first time the velocity passes a
    // quarter of the base's peak velocity (the reflection from the crest
    // comes after the front, and the pulse loses height as it goes up).
    const double front   = 0.25 * *std::max_element(r.base_velocity.begin(), r.base_velocity.end());
    auto         arrival = [&](const std::vector<double> &v) {
      for (std::size_t k = 0; k < v.size(); ++k)
        if (v[k] >= front)
          return r.time[k];
      return std::numeric_limits<double>::quiet_NaN();
    };
    t.heights.push_back(0);
    t.arrivals.push_back(arrival(r.base_velocity));
    for (std::size_t k = 0; k < r.instruments.size(); ++k)
      {
        t.heights.push_back(r.instruments[k].centre[1]);
        t.arrivals.push_back(arrival(r.velocity_x[k]));
      }
    for (std::size_t k = 0; k < t.arrivals.size(); ++k)
      if (!std::isfinite(t.arrivals[k]))
        {
          t.unreached           = k == 0 ? "the base" : r.instruments[k - 1].name;
          t.shear_wave_velocity = t.fit_error = std::numeric_limits<double>::quiet_NaN();
          return t;
        }
    // Height over arrival: V_s the slope, with its standard error.
    const auto [a, b]     = fit_line(t.arrivals, t.heights);
    t.shear_wave_velocity = b;
    double sxx = 0, res = 0, mean = 0;
    for (const double x : t.arrivals)
      mean += x / static_cast<double>(t.arrivals.size());
    for (std::size_t k = 0; k < t.arrivals.size(); ++k)
      {
        sxx += (t.arrivals[k] - mean) * (t.arrivals[k] - mean);
        const double e = t.heights[k] - a - b * t.arrivals[k];
        res += e * e;
      }
    t.fit_error = t.arrivals.size() > 2 && sxx > 0
                      ? std::sqrt(res / static_cast<double>(t.arrivals.size() - 2) / sxx)
                      : 0;
    return t;
  }
} // namespace studies::dam
