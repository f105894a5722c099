#include <dem/generate/relaxation.h>

#include <algorithm>
#include <limits>
#include <vector>

namespace dem
{
  template <int dim>
  double largest_overlap_ratio(const Simulation<dim> &sim, const bool skip_held)
  {
    const auto &p       = sim.particles;
    auto        held    = [&](const std::size_t i) { return skip_held && p.fixity[i] == fixity::all; };
    const auto &pairs   = sim.contacts().pairs;
    double      largest = 0;
    for (std::size_t k = 0; k < pairs.n_pairs(); ++k)
      {
        const auto i = pairs.row_of[k], j = pairs.column[k];
        if (held(i) && held(j))
          continue;
        const double overlap = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).norm();
        largest              = std::max(largest, overlap / std::min(p.radius[i], p.radius[j]));
      }
    const auto &w = sim.wall_contacts();
    for (std::size_t k = 0; k < w.particle.size(); ++k)
      {
        const auto i = w.particle[k];
        if (held(i))
          continue;
        const auto near = sim.walls[w.wall[k]].proximity(p.position[i]);
        if (near.found)
          largest = std::max(largest, (p.radius[i] - near.distance) / p.radius[i]);
      }
    return largest;
  }

  template <int dim>
  OverlapRatios particle_overlap_ratios(const Simulation<dim> &sim)
  {
    const auto   &p     = sim.particles;
    const auto   &pairs = sim.contacts().pairs;
    OverlapRatios r;
    double        sum = 0;
    for (std::size_t k = 0; k < pairs.n_pairs(); ++k)
      {
        const auto   i = pairs.row_of[k], j = pairs.column[k];
        const double overlap = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).norm();
        if (overlap <= 0)
          continue;
        const double ratio = overlap / std::min(p.radius[i], p.radius[j]);
        sum += ratio;
        r.largest = std::max(r.largest, ratio);
        ++r.contacts;
      }
    r.mean = r.contacts > 0 ? sum / static_cast<double>(r.contacts) : 0.0;
    return r;
  }

  template <int dim>
  std::size_t relax_overlaps(Simulation<dim> &sim, const double tolerance, const std::size_t max_steps,
                             const std::function<void(std::size_t, double)> &progress)
  {
    auto       settings        = sim.settings();
    const auto original        = settings;
    settings.max_overlap_ratio = std::numeric_limits<double>::infinity();
    settings.local_damping     = std::max(settings.local_damping, 0.7);
    sim.set_settings(settings);
    std::vector<double> friction;
    for (auto &m : sim.materials)
      {
        friction.push_back(m.friction);
        m.friction = 0;
      }
    sim.update_materials();
    auto calm = [](Simulation<dim> &s) {
      for (std::size_t i = 0; i < s.particles.size(); ++i)
        {
          s.particles.velocity[i].setZero();
          s.particles.spin[i].setZero();
        }
      for (std::size_t c = 0; c < s.clumps.size(); ++c)
        {
          s.clumps.velocity[c].setZero();
          s.clumps.set_spin(c, Rotation<dim>::Zero());
        }
    };
    std::size_t steps = 0;
    while (steps < max_steps)
      {
        sim.step();
        ++steps;
        if (steps % 10 == 0)
          {
            calm(sim);
            const double largest = largest_overlap_ratio(sim, true);
            if (progress)
              progress(steps, largest);
            if (largest <= tolerance)
              break;
          }
      }
    calm(sim);
    sim.set_settings(original);
    for (std::size_t m = 0; m < friction.size(); ++m)
      sim.materials[m].friction = friction[m];
    sim.update_materials();
    return steps;
  }

  template double        largest_overlap_ratio<2>(const Simulation<2> &, bool);
  template double        largest_overlap_ratio<3>(const Simulation<3> &, bool);
  template OverlapRatios particle_overlap_ratios<2>(const Simulation<2> &);
  template OverlapRatios particle_overlap_ratios<3>(const Simulation<3> &);
  template std::size_t   relax_overlaps<2>(Simulation<2> &, double, std::size_t,
                                         const std::function<void(std::size_t, double)> &);
  template std::size_t   relax_overlaps<3>(Simulation<3> &, double, std::size_t,
                                         const std::function<void(std::size_t, double)> &);
} // namespace dem
