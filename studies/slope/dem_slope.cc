#include <dem/generate/relaxation.h>
#include <dem/measure/measurement_region.h>
#include <studies/common/progress.h>
#include <studies/common/stage_loop.h>
#include <studies/slope/dem_slope.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace studies::slope
{
  std::size_t cycle_to_rest(dem::Simulation<2> &sim, const double ratio, const std::size_t min_steps,
                            const std::size_t                               max_steps,
                            const std::function<void(std::size_t, double)> &progress)
  {
    std::size_t steps = 0;
    while (steps < max_steps)
      {
        const std::size_t n = std::min<std::size_t>(100, max_steps - steps);
        sim.run(n);
        steps += n;
        if (progress)
          progress(steps, sim.unbalanced_ratio());
        if (steps >= min_steps && sim.unbalanced_ratio() <= ratio)
          break;
      }
    return steps;
  }

  std::size_t settle(dem::Simulation<2> &sim, const double ratio, const std::size_t max_steps,
                     const std::string &what, const std::string &hint, const std::string &study,
                     const std::function<void(const std::string &)> &progress, const std::string &ratio_key)
  {
    auto              last = std::chrono::steady_clock::now();
    Convergence       convergence;
    StageClock        clock;
    const std::size_t steps =
        cycle_to_rest(sim, ratio, 0, max_steps, [&](const std::size_t n, const double r) {
          if (!progress || r <= ratio ||
              std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count() < 10)
            return;
          last               = std::chrono::steady_clock::now();
          const double share = std::max(convergence.share(r, ratio), static_cast<double>(n) / max_steps);
          std::ostringstream m;
          m << what << ": settling, step " << n << " of at most " << max_steps << ", unbalanced ratio " << r
            << " (to " << ratio << ") | "
            << clock.report({what + ": settling", share, -1, sim.n_steps(), sim.time(), r});
          progress(m.str());
        });
    if (sim.unbalanced_ratio() <= ratio)
      return steps;
    std::ostringstream m;
    m << study << ": " << what << " did not settle to the equilibrium ratio " << ratio << " in " << max_steps
      << " steps (ratio " << sim.unbalanced_ratio() << "; 'settling steps', '" << ratio_key << "')" << hint;
    throw std::runtime_error(m.str());
  }
  std::vector<Point2> highest_tops(const std::vector<dem::Vector<2>> &position,
                                   const std::vector<double> &radius, const double left, const double right,
                                   const double base, const double width)
  {
    const auto          n = std::max<std::size_t>(1, static_cast<std::size_t>((right - left) / width + 1e-9));
    std::vector<Point2> tops(n);
    for (std::size_t k = 0; k < n; ++k)
      tops[k] = {0.5 * (left + k * width + (k + 1 == n ? right : left + (k + 1) * width)), base};
    for (std::size_t i = 0; i < position.size(); ++i)
      {
        const double f = std::floor((position[i][0] - left) / width);
        if (f < 0)
          continue;
        auto &top = tops[std::min(n - 1, static_cast<std::size_t>(f))][1];
        top       = std::max(top, position[i][1] + radius[i]);
      }
    return tops;
  }

  double solid_area(const dem::Simulation<2> &sim)
  {
    const auto &p     = sim.particles;
    double      solid = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!p.in_clump(i))
        solid += dem::pi * p.radius[i] * p.radius[i];
    // A clump's area is its union's (the pebbles overlap): its mass over its density.
    for (std::size_t c = 0; c < sim.clumps.size(); ++c)
      solid += sim.clumps.mass[c] /
               sim.materials.at(p.material[sim.clumps.pebble_index[sim.clumps.pebble_start[c]]]).density;
    return solid;
  }

  std::pair<std::size_t, double> cut_to_surface(dem::Simulation<2> &sim, const SlopeProfile &profile,
                                                const double width, const std::string &what,
                                                const double level)
  {
    auto surface = [&](const double x) { return std::min(profile.surface_at(x), level); };
    // Over each stretch of `width`, the deposit's highest disc top.
    for (const auto &[x, highest] : highest_tops(sim.particles.position, sim.particles.radius, profile.left(),
                                                 profile.right(), profile.base(), width))
      if (highest < surface(x))
        {
          std::ostringstream m;
          m << what << " reaches y = " << highest << " at x = " << x << ", below the "
            << (surface(x) < profile.surface_at(x) ? "layer's top" : "ground surface")
            << " (y = " << surface(x) << "); raise 'fill height' or lower 'porosity'";
          throw std::runtime_error(m.str());
        }
    std::vector<std::size_t> above, clumps_above;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      if (!sim.particles.in_clump(i) && sim.particles.position[i][1] > surface(sim.particles.position[i][0]))
        above.push_back(i);
    for (std::size_t c = 0; c < sim.clumps.size(); ++c)
      if (sim.clumps.position[c][1] > surface(sim.clumps.position[c][0]))
        clumps_above.push_back(c);
    const std::size_t n    = sim.particles.size();
    const double      mass = sim.remove_bodies(clumps_above, above);
    return {n - sim.particles.size(), mass};
  }

  std::uint64_t place_discs(dem::Simulation<2> &sim, const std::uint16_t soil, const dem::Vector<2> &lower,
                            const dem::Vector<2> &upper, const dem::RadiusDistribution &radii,
                            const std::uint64_t seed, const double porosity, const double overlap_limit,
                            const double coarse_diameter, const std::uint16_t coarse_material)
  {
    const auto placed = dem::distribute_with_overlap<2>(porosity, radii, lower, upper, seed, overlap_limit);
    std::uint64_t id  = 0;
    for (const auto i : sim.particles.id)
      id = std::max<std::uint64_t>(id, i);
    const std::uint64_t first = id + 1;
    for (std::size_t i = 0; i < placed.size(); ++i)
      {
        const bool          coarse   = coarse_diameter > 0 && 2 * placed[i].radius >= coarse_diameter;
        const std::uint16_t material = coarse ? coarse_material : soil;
        sim.particles.add(placed[i].centre, placed[i].radius, sim.materials.at(material).density, material,
                          ++id);
      }
    return first;
  }

  namespace
  {
    /// The overlaps of the placed discs relaxed without gravity, then
    /// gravity along -y on; the relaxation's steps.
    template <typename Settings>
    std::size_t relax_with_gravity_off(dem::Simulation<2> &sim, const Settings &s)
    {
      auto settings    = sim.settings();
      settings.gravity = dem::Vector<2>::Zero();
      sim.set_settings(settings);
      sim.initialize();
      const std::size_t steps = dem::relax_overlaps(sim, s.relaxation_tolerance, s.relaxation_steps,
                                                    relaxation_progress("the distributed discs",
                                                                        s.relaxation_tolerance,
                                                                        s.relaxation_steps, 10));
      settings.gravity        = dem::Vector<2>(0, -s.gravity);
      sim.set_settings(settings);
      return steps;
    }

    /// Discs of material `soil` distributed with overlaps over [lower,
    /// upper] as `s` says (PFC's ball distribute), the model initialised
    /// without gravity and the overlaps relaxed, then gravity along -y on;
    /// the relaxation's steps. `s` is a DemSlopeSettings or a HeapSettings.
    template <typename Settings>
    std::size_t distribute_and_relax(dem::Simulation<2> &sim, const std::uint16_t soil,
                                     const dem::Vector<2> &lower, const dem::Vector<2> &upper,
                                     const Settings &s)
    {
      place_discs(sim, soil, lower, upper, s.radii, s.seed, s.porosity, s.overlap_limit);
      return relax_with_gravity_off(sim, s);
    }
  } // namespace

  BuiltSlope build_dem_slope(dem::Simulation<2> &sim, const SlopeProfile &profile, const std::uint16_t soil,
                             const std::uint16_t wall, const DemSlopeSettings &s,
                             const std::function<void(const std::string &)> &progress)
  {
    using Segment     = dem::WallShape<2>::Segment;
    const double left = profile.left(), right = profile.right(), base = profile.base();
    const double fill     = base + s.fill_height * (profile.top() - base);
    const double wall_top = base + 2 * (fill - base);
    BuiltSlope   built;

    // The box: base and sides, higher than the packing.
    const dem::Vector<2> centre(0.5 * (left + right), 0.5 * (base + wall_top));
    sim.walls.emplace_back("slope base", Segment{{left, base}, {right, base}}, centre, wall);
    sim.walls.emplace_back("slope left", Segment{{left, base}, {left, wall_top}}, centre, wall);
    sim.walls.emplace_back("slope right", Segment{{right, base}, {right, wall_top}}, centre, wall);
    // The trials follow the discs by index.
    auto settings             = sim.settings();
    settings.reorder_interval = 0;
    sim.set_settings(settings);
    // The deposits from the bottom up: the main soil, then the layers (given
    // from the top down), each distributed over its thickness times the fill
    // height, relaxed, settled and cut to its top (the last to the surface).
    double depth = 0;
    for (const auto &layer : s.layers)
      {
        depth += layer.thickness;
        if (!(layer.thickness > 0) || !(depth < profile.top() - base))
          throw std::invalid_argument(
              "slope: layers of positive thickness, together thinner than the ground");
      }
    std::vector<std::uint64_t> first_id(s.layers.size(), 0); // of each layer's discs
    double                     bottom       = base;          // of the deposit
    double                     below_radius = 0;             // the largest of the deposit below
    for (std::size_t d = 0; d <= s.layers.size(); ++d)
      {
        const bool        main = d == 0;
        const std::size_t k    = s.layers.size() - d; // the layer (main: none)
        const double      top  = main ? profile.top() - depth : bottom + s.layers[k].thickness;
        const bool        last = d == s.layers.size();
        const std::string what = main ? "the deposit" : "the deposit of layer " + std::to_string(k + 1);
        const std::size_t n    = sim.particles.size();
        const double      mass = sim.total_mass();
        if (main)
          place_discs(sim, soil, {left, base}, {right, base + s.fill_height * (top - base)}, s.radii, s.seed,
                      s.porosity, s.overlap_limit, s.coarse_diameter, s.coarse_material);
        else
          {
            // Clear of the discs below: those cut to `bottom` reach a radius over it.
            const double lower = bottom + below_radius + s.layers[k].radii.maximum;
            first_id[k]        = place_discs(sim, s.layers[k].material, {left, lower},
                                             {right, lower + s.fill_height * (top - bottom)}, s.layers[k].radii,
                                             s.seed + k + 1, s.porosity, s.overlap_limit);
          }
        below_radius = main ? s.radii.maximum : s.layers[k].radii.maximum;
        // A layer's overlaps relaxed with the deposit under it held (at rest,
        // it neither springs back nor moves while gravity is off).
        std::vector<std::uint8_t> held = sim.particles.fixity;
        for (std::size_t i = 0; i < n; ++i)
          {
            sim.particles.fixity[i] = dem::fixity::all;
            sim.particles.velocity[i].setZero();
            sim.particles.spin[i].setZero();
          }
        std::size_t relaxation = relax_with_gravity_off(sim, s);
        held.resize(sim.particles.size(), dem::fixity::none);
        sim.particles.fixity = held;
        if (main && s.coarse_shape)
          {
            // The relaxed coarse discs replaced by clumps of their area (PFC's
            // clump replicate): the pebbles reach out of their discs, so the
            // overlaps are relaxed again, the divergence check's overlap limit
            // raised meanwhile to a pebble's size.
            sim.replace_balls_by_clumps(*s.coarse_shape, s.coarse_seed,
                                        [&](const dem::ParticleStore<2> &p, const std::size_t i) {
                                          return p.material[i] == s.coarse_material && s.coarse(p.radius[i]);
                                        });
            auto         settings      = sim.settings();
            const double limit         = settings.max_overlap_ratio;
            settings.max_overlap_ratio = std::max(limit, 2.0);
            sim.set_settings(settings);
            relaxation += relax_with_gravity_off(sim, s);
            settings                   = sim.settings();
            settings.max_overlap_ratio = limit;
            sim.set_settings(settings);
          }
        built.relaxation_steps += relaxation;
        built.n_distributed += sim.particles.size() - n;
        built.mass_distributed += sim.total_mass() - mass;
        if (progress)
          progress("distributed " + std::to_string(sim.particles.size() - n) + " discs" +
                   (main ? std::string() : " of layer " + std::to_string(k + 1)) + ", relaxed in " +
                   std::to_string(relaxation) + " steps");
        built.deposit_steps += settle(sim, s.equilibrium_ratio, s.max_settle_steps, what, "", "slope",
                                      progress);
        built.deposit_ratio = sim.unbalanced_ratio();
        // The settled deposit must cover the ground surface (or its layer's
        // top); PFC's cut.
        const auto cut = cut_to_surface(sim, profile, 2 * s.radii.maximum,
                                        "slope: the settled " + what.substr(4),
                                        last ? std::numeric_limits<double>::infinity() : top);
        built.n_cut += cut.first;
        built.mass_cut += cut.second;
        bottom = top;
      }
    built.cut_steps   = settle(sim, s.equilibrium_ratio, s.max_settle_steps, "the cut slope",
                               ": does it stand at all?", "slope", progress);
    built.ratio       = sim.unbalanced_ratio();
    built.n_particles = sim.particles.size();
    built.mass        = sim.total_mass();
    built.porosity    = 1 - solid_area(sim) / profile.area();
    // Each layer's base as built: the median of the highest disc tops under
    // it (the main soil and the layers below), over stretches of eight of the
    // main soil's largest radii; its discs.
    const auto &p = sim.particles;
    for (std::size_t k = 0; k < s.layers.size(); ++k)
      {
        std::vector<dem::Vector<2>> position;
        std::vector<double>         radius;
        std::size_t                 own = 0;
        for (std::size_t i = 0; i < p.size(); ++i)
          if (p.id[i] < first_id[k])
            {
              position.push_back(p.position[i]);
              radius.push_back(p.radius[i]);
            }
          else if (k == 0 || p.id[i] < first_id[k - 1])
            ++own;
        std::vector<double> tops;
        for (const auto &t : highest_tops(position, radius, left, right, base, 8 * s.radii.maximum))
          tops.push_back(t[1]);
        std::nth_element(tops.begin(), tops.begin() + tops.size() / 2, tops.end());
        built.layer_base.push_back(tops[tops.size() / 2]);
        built.layer_particles.push_back(own);
      }
    if (s.coarse_shape)
      built.n_coarse = sim.clumps.size();
    else
      for (std::size_t i = 0; i < p.size(); ++i)
        built.n_coarse += p.material[i] == s.coarse_material && s.coarse(p.radius[i]) &&
                          (s.layers.empty() || p.id[i] < first_id.back());
    return built;
  }

  Heap angle_of_repose(dem::Simulation<2> &sim, const std::uint16_t soil, const std::uint16_t wall,
                       const HeapSettings &s, const std::function<void(const std::string &)> &progress)
  {
    using Segment                  = dem::WallShape<2>::Segment;
    const double         w         = s.column_width;
    const double         long_base = 5 * w; // room for a heap of 15 degrees: w / tan(15) < 4 w
    const double         top       = 2 * w;
    const dem::Vector<2> centre(0.5 * long_base, w);
    sim.walls.emplace_back("heap base", Segment{{0, 0}, {long_base, 0}}, centre, wall);
    sim.walls.emplace_back("heap left", Segment{{0, 0}, {0, top}}, centre, wall);
    sim.walls.emplace_back("heap gate", Segment{{w, 0}, {w, top}}, centre, wall);
    sim.walls.emplace_back("heap right", Segment{{long_base, 0}, {long_base, top}}, centre, wall);
    distribute_and_relax(sim, soil, {0, 0}, {w, w}, s);
    Heap heap;
    heap.n_particles = sim.particles.size();
    heap.mass        = sim.total_mass();
    heap.steps       = settle(sim, s.equilibrium_ratio, s.max_settle_steps, "the heap's column", "", "slope",
                              progress);

    // The gate lifted: at once (lift time 0), or steadily by the column's
    // height over the lift time, then out of the way.
    auto &gate = sim.walls[sim.wall_index("heap gate")];
    if (s.lift_time > 0)
      {
        gate.velocity      = dem::Vector<2>(0, w / s.lift_time);
        const double until = sim.time() + s.lift_time;
        while (sim.time() < until)
          {
            sim.run(100);
            heap.steps += 100;
          }
        gate.velocity = dem::Vector<2>::Zero();
      }
    gate.shape  = Segment{{w, 2 * top}, {w, 3 * top}};
    gate.centre = dem::Vector<2>(w, 2.5 * top);
    sim.request_rebuild();
    heap.steps += settle(sim, s.equilibrium_ratio, s.max_settle_steps, "the heap", "", "slope", progress);
    heap.mass_at_rest = sim.total_mass();

    // The face: from the highest top to the foot, the tops between 20 % and
    // 80 % of the height; a least-squares line through them.
    heap.surface        = highest_tops(sim.particles.position, sim.particles.radius, 0, long_base, 0,
                                       4 * s.radii.maximum);
    std::size_t highest = 0;
    for (std::size_t k = 0; k < heap.surface.size(); ++k)
      if (heap.surface[k][1] > heap.surface[highest][1])
        highest = k;
    heap.height = heap.surface[highest][1];
    std::vector<Point2> face;
    for (std::size_t k = highest; k < heap.surface.size(); ++k)
      if (heap.surface[k][1] >= 0.2 * heap.height && heap.surface[k][1] <= 0.8 * heap.height)
        face.push_back(heap.surface[k]);
    heap.n_fitted = face.size();
    if (face.size() < 3)
      throw std::runtime_error("slope: the heap's face holds " + std::to_string(face.size()) +
                               " tops between 20 % and 80 % of its height, too few to fit; widen the column "
                               "('heap width')");
    std::vector<double> x, y;
    for (const auto &p : face)
      {
        x.push_back(p[0]);
        y.push_back(p[1]);
      }
    const auto [intercept, gradient] = fit_line(x, y);
    double mx = 0, sxx = 0, squares = 0;
    for (const double v : x)
      mx += v / x.size();
    for (std::size_t k = 0; k < x.size(); ++k)
      {
        sxx += (x[k] - mx) * (x[k] - mx);
        const double off = (y[k] - intercept - gradient * x[k]) / std::sqrt(1 + gradient * gradient);
        squares += off * off;
      }
    heap.scatter = std::sqrt(squares / face.size());
    // The gradient's standard error from the vertical residuals, through
    // d(atan b) = db / (1 + b^2).
    if (face.size() > 2)
      heap.angle_error = std::sqrt(squares * (1 + gradient * gradient) / (face.size() - 2) / sxx) /
                         (1 + gradient * gradient) * 180 / dem::pi;
    heap.angle     = std::atan(-gradient) * 180 / dem::pi;
    heap.line_from = {x.front(), intercept + gradient * x.front()};
    heap.line_to   = {x.back(), intercept + gradient * x.back()};
    return heap;
  }

  DemStrengthReductionResult
  dem_strength_reduction(dem::Simulation<2> &sim, const SlopeProfile &profile, const std::uint16_t soil,
                         const DemStrengthReductionSettings &s, const std::string &checkpoint,
                         const std::function<void(const DemStrengthReductionTrial &)> &progress)
  {
    if (!(s.displacement_limit > 0) || !(s.surface_layer > 0) || !(s.factor_step > 0) || !(s.tolerance > 0) ||
        !(s.first_factor > 0) || s.check_interval == 0)
      throw std::invalid_argument("DEM strength reduction: needs a displacement limit, a surface layer, a "
                                  "factor step, a tolerance and a first factor above 0");
    const dem::Material original = sim.materials.at(soil);
    const bool          rolling  = original.contact.has("rolling friction");
    sim.save_checkpoint(checkpoint);
    // However this ends: the checkpoint removed, the material as it was.
    struct Restore
    {
      dem::Simulation<2>  &sim;
      std::uint16_t        soil;
      const dem::Material &original;
      const std::string   &file;
      ~Restore()
      {
        sim.materials.at(soil) = original;
        sim.update_materials();
        std::error_code ignored;
        std::filesystem::remove(file, ignored);
      }
    } restore{sim, soil, original, checkpoint};
    // The discs of the surface layer, by index (the order does not change).
    std::vector<std::size_t>    layer;
    std::vector<dem::Vector<2>> start;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      {
        const auto &x = sim.particles.position[i];
        if (x[1] > profile.surface_at(x[0]) - s.surface_layer)
          {
            layer.push_back(i);
            start.push_back(x);
          }
      }
    if (layer.empty())
      throw std::invalid_argument("DEM strength reduction: no disc within the surface layer");

    auto trial = [&](const double factor) {
      sim.restore_checkpoint(checkpoint);
      dem::Material &m = sim.materials.at(soil);
      m.friction       = original.friction / factor;
      if (rolling)
        m.contact.set("rolling friction", original.contact.get("rolling friction") / factor);
      sim.update_materials();
      DemStrengthReductionTrial t;
      t.factor = factor;
      for (;;)
        {
          sim.run(s.check_interval);
          t.steps += s.check_interval;
          double moved = 0;
          for (std::size_t k = 0; k < layer.size(); ++k)
            moved += (sim.particles.position[layer[k]] - start[k]).norm();
          const double before = t.displacement;
          t.displacement      = moved / layer.size();
          t.ratio             = sim.unbalanced_ratio();
          if (t.displacement > s.displacement_limit)
            {
              t.outcome = "displacement limit";
              break;
            }
          // Under local damping a mechanism that slides steadily carries no
          // unbalanced force: equilibrium also needs the surface layer's
          // drift over the last interval, kept up to the step limit, to stay
          // short of the displacement limit.
          // (At least `min_steps` ahead: at the step limit too.)
          const double left = static_cast<double>(
              std::max(s.max_steps > t.steps ? s.max_steps - t.steps : 0, s.min_steps));
          const double drift = (t.displacement - before) * left / s.check_interval;
          if (t.ratio <= s.equilibrium_ratio && t.steps >= s.min_steps &&
              t.displacement + drift <= s.displacement_limit)
            {
              t.stable  = true;
              t.outcome = "equilibrium";
              break;
            }
          if (t.steps >= s.max_steps)
            {
              t.outcome = "step limit";
              break;
            }
        }
      if (progress)
        progress(t);
      return t;
    };

    DemStrengthReductionResult result;
    double                     factor = s.first_factor;
    double                     low = 0, high = 0;
    const auto                 first = trial(factor);
    result.trials.push_back(first);
    for (bool rising = first.stable;;)
      {
        (rising ? low : high) = factor;
        factor = rising ? factor + s.factor_step : std::max(factor - s.factor_step, factor / 2);
        if (factor > 100 || factor < 0.01)
          throw std::runtime_error("DEM strength reduction: no change of outcome between F = 0.01 and 100");
        const auto t = trial(factor);
        result.trials.push_back(t);
        if (t.stable != rising)
          {
            (rising ? high : low) = factor;
            break;
          }
      }
    while (high - low > s.tolerance)
      {
        const double middle = 0.5 * (low + high);
        const auto   t      = trial(middle);
        result.trials.push_back(t);
        (t.stable ? low : high) = middle;
      }
    result.stable_factor    = low;
    result.failed_factor    = high;
    result.factor_of_safety = 0.5 * (low + high);
    return result;
  }

  SlideResult slide(dem::Simulation<2> &sim, const SlopeProfile &profile, const std::uint16_t soil,
                    const SlideSettings &s, const std::function<void(const std::vector<SlideFrame> &)> &frame,
                    const SlideResume *resume)
  {
    if (!(s.strength_factor > 0) || !(s.gravity_factor > 0) || !(s.duration > 0) || !(s.interval > 0) ||
        !(s.moved_threshold > 0))
      throw std::invalid_argument("slide: needs a strength factor, a gravity factor, a duration, an interval "
                                  "and a moved threshold above 0");
    if (resume && resume->frames.empty())
      throw std::invalid_argument("slide: a resumed slide needs the frames recorded before");
    const dem::Material original = resume ? resume->original : sim.materials.at(soil);
    auto                settings = sim.settings();
    if (resume)
      {
        settings.local_damping = resume->local_damping;
        settings.gravity       = resume->gravity;
      }
    struct Restore
    {
      dem::Simulation<2>               &sim;
      std::uint16_t                     soil;
      const dem::Material              &original;
      const dem::SimulationSettings<2> &settings;
      ~Restore()
      {
        sim.materials.at(soil) = original;
        sim.update_materials();
        sim.set_settings(settings);
      }
    } restore{sim, soil, original, settings};
    if (!resume)
      {
        dem::Material &m = sim.materials.at(soil);
        m.friction       = original.friction / s.strength_factor;
        if (original.contact.has("rolling friction"))
          m.contact.set("rolling friction", original.contact.get("rolling friction") / s.strength_factor);
        sim.update_materials();
        auto dynamic          = settings;
        dynamic.local_damping = s.local_damping;
        dynamic.gravity       = s.gravity_factor * settings.gravity;
        sim.set_settings(dynamic);
      }

    SlideResult  r;
    const double t0     = resume ? resume->trigger_time : sim.time();
    auto         record = [&] {
      SlideFrame f;
      f.time      = sim.time() - t0;
      f.energy    = sim.energy();
      f.kinetic   = f.energy.kinetic;
      f.positions = sim.particles.position;
      for (const auto &v : sim.particles.velocity)
        f.largest_speed = std::max(f.largest_speed, v.norm());
      r.frames.push_back(std::move(f));
      if (frame)
        frame(r.frames);
    };
    if (resume)
      r.frames = resume->frames;
    else
      record();
    // Frames at k * interval and at the end; each at the step nearest to it.
    const auto n_frames = static_cast<std::size_t>(std::ceil(s.duration / s.interval - 1e-9));
    for (std::size_t k = r.frames.size(); k <= n_frames; ++k)
      {
        const double next = std::min(s.duration, k * s.interval);
        while (sim.time() - t0 < next - 0.5 * sim.time_step())
          sim.step();
        // A duration within half a step of the last frame's: no second frame.
        if (sim.time() - t0 <= r.frames.back().time)
          continue;
        record();
      }

    // The sliding mass, its path and speed.
    const auto &first = r.frames.front().positions, &last = r.frames.back().positions;
    double      solid = 0;
    for (std::size_t i = 0; i < last.size(); ++i)
      {
        solid += dem::pi * sim.particles.radius[i] * sim.particles.radius[i];
        if ((last[i] - first[i]).norm() > s.moved_threshold)
          r.sliding.push_back(i);
      }
    const double porosity      = s.porosity >= 0 ? s.porosity : 1 - solid / profile.area();
    double       sliding_solid = 0;
    for (const auto i : r.sliding)
      {
        r.sliding_mass += sim.particles.mass[i];
        sliding_solid += dem::pi * sim.particles.radius[i] * sim.particles.radius[i];
      }
    r.sliding_area = sliding_solid / (1 - porosity);
    for (std::size_t k = 0; k < r.frames.size() && r.sliding_mass > 0; ++k)
      {
        dem::Vector<2> c = dem::Vector<2>::Zero();
        for (const auto i : r.sliding)
          c += sim.particles.mass[i] * r.frames[k].positions[i];
        r.centre_path.push_back(c / r.sliding_mass);
        if (k > 0)
          r.peak_speed = std::max(r.peak_speed, (r.centre_path[k] - r.centre_path[k - 1]).norm() /
                                                    (r.frames[k].time - r.frames[k - 1].time));
      }
    double least = std::numeric_limits<double>::infinity();
    for (const auto i : r.sliding)
      least = std::min(least, last[i][0] - sim.particles.radius[i]);
    r.run_out             = r.sliding.empty() ? 0 : std::max(0.0, -least);
    double largest_radius = 0;
    for (const double radius : sim.particles.radius)
      largest_radius = std::max(largest_radius, radius);
    r.deposit = highest_tops(last, sim.particles.radius, profile.left(), profile.right(), profile.base(),
                             4 * largest_radius);
    // The energy since the trigger.
    const auto &a = r.frames.front().energy, &b = r.frames.back().energy;
    r.gravity_work   = b.body_work - a.body_work;
    r.wall_work      = b.wall_work - a.wall_work;
    r.dissipated     = (b.slip - a.slip) + (b.dashpot - a.dashpot) + (b.damping - a.damping);
    r.kinetic_change = b.kinetic - a.kinetic;
    r.strain_change  = b.strain - a.strain;
    r.residual       = r.gravity_work + r.wall_work - r.dissipated - r.kinetic_change - r.strain_change;
    return r;
  }
  std::vector<StressPoint> stress_column(const dem::Simulation<2> &sim, const double x, const double bottom,
                                         const double top, const double bulk_density, const double gravity,
                                         const int n, const double radius)
  {
    std::vector<StressPoint> profile;
    for (int k = 0; k < n; ++k)
      {
        StressPoint p;
        p.y = bottom + radius + (top - bottom - 2 * radius) * (n > 1 ? k / double(n - 1) : 0.5);
        const dem::MeasurementRegion<2> circle("column", dem::Vector<2>(x, p.y), radius);
        const auto                      m = circle.measure(sim);
        p.sxx                             = m.stress(0, 0);
        p.syy                             = m.stress(1, 1);
        p.sxy                             = m.stress(0, 1);
        p.geostatic                       = bulk_density * gravity * (top - p.y);
        p.n_particles                     = static_cast<double>(m.n_particles);
        profile.push_back(p);
      }
    return profile;
  }

  std::string stress_profile_rows(const std::vector<StressPoint> &profile, const std::string &comment,
                                  const std::string &overburden)
  {
    std::ostringstream o;
    o.precision(9);
    o << "# " << comment << "\ny [m],sxx [Pa],syy [Pa],sxy [Pa]," << overburden << " [Pa],K [-],discs\n";
    for (const auto &p : profile)
      o << p.y << "," << p.sxx << "," << p.syy << "," << p.sxy << "," << p.geostatic << ","
        << (p.syy != 0 ? p.sxx / p.syy : 0) << "," << p.n_particles << "\n";
    return o.str();
  }
} // namespace studies::slope
