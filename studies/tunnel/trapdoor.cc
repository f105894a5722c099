#include <dem/measure/measurement_region.h>
#include <studies/slope/dem_slope.h>
#include <studies/tunnel/trapdoor.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace studies::tunnel
{
  double terzaghi_arching_stress(const double unit_weight, const double half_width, const double height,
                                 const double k, const double phi)
  {
    const double kt = k * std::tan(phi * M_PI / 180);
    if (!(kt > 0) || !(half_width > 0) || !(height > 0) || !(unit_weight > 0))
      throw std::invalid_argument(
          "terzaghi_arching_stress: K tan(phi), the sizes and the unit weight above 0");
    return unit_weight * half_width * (1 - std::exp(-kt * height / half_width)) / kt;
  }

  double arching_k(const std::string &name, const double phi)
  {
    const double s = std::sin(phi * M_PI / 180);
    if (name == "one")
      return 1;
    if (name == "jaky")
      return 1 - s;
    if (name == "rankine active")
      return (1 - s) / (1 + s);
    if (name == "krynine")
      return (1 - s * s) / (1 + s * s);
    throw std::invalid_argument("arching_k: one of one, jaky, rankine active, krynine (got '" + name + "')");
  }

  TrapdoorResult lower_trapdoor(dem::Simulation<2> &sim, const double height, const TrapdoorSettings &s,
                                const std::function<void(double)> &progress)
  {
    using Segment           = dem::WallShape<2>::Segment;
    const std::size_t b     = sim.wall_index("slope base");
    const auto        whole = std::get<Segment>(sim.walls[b].shape);
    const double      B     = s.half_width;
    if (!(whole.a[0] < -B && whole.b[0] > B))
      throw std::invalid_argument("lower_trapdoor: a trapdoor narrower than the base");
    // The base cut in three: beside, the trapdoor, beside.
    const auto material    = sim.walls[b].material;
    sim.walls[b].shape     = Segment{whole.a, {-B, whole.a[1]}};
    sim.walls[b].name      = "base left";
    const std::size_t door = sim.walls.size();
    sim.walls.emplace_back("trapdoor", Segment{{-B, whole.a[1]}, {B, whole.a[1]}},
                           dem::Vector<2>(0, whole.a[1]), material);
    sim.walls.emplace_back("base right", Segment{{B, whole.a[1]}, whole.b},
                           dem::Vector<2>(whole.b[0], whole.b[1]), material);
    sim.initialize();
    TrapdoorResult r;
    r.steps += slope::settle(sim, s.equilibrium_ratio, s.max_settle_steps, "the layer on the split base", "",
                             "trapdoor");
    auto stress_on = [&](const std::size_t w, const double width) { return -sim.walls[w].force[1] / width; };
    // The base beside the trapdoor, within B of its edges: the discs' wall
    // contacts there, from the walls' contact list.
    auto beside = [&] {
      double      load = 0;
      const auto &c    = sim.wall_contacts();
      for (std::size_t k = 0; k < c.size(); ++k)
        if (c.touching[k] && (c.wall[k] == b || c.wall[k] == door + 1))
          {
            const double x = std::abs(c.contact_point[k][0]);
            if (x > B && x <= 2 * B)
              load += c.force[k][1];
          }
      return load / (2 * B);
    };
    r.at_rest = stress_on(door, 2 * B);
    {
      const double radius = 0.8 * std::min(B, 0.5 * height);
      const auto   m = dem::MeasurementRegion<2>("over the trapdoor", dem::Vector<2>(0, 0.5 * height), radius)
                         .measure(sim);
      r.k_at_rest = m.stress(1, 1) != 0 ? m.stress(0, 0) / m.stress(1, 1) : 0;
    }
    sim.walls[door].velocity = dem::Vector<2>(0, -s.velocity);
    const double y0          = whole.a[1];
    auto         travel      = [&] { return y0 - std::get<Segment>(sim.walls[door].shape).a[1]; };
    double       sum_door = 0, sum_beside = 0;
    std::size_t  n    = 0;
    double       next = s.interval;
    auto         last = std::chrono::steady_clock::now();
    while (travel() < s.displacement * (1 - 1e-12))
      {
        sim.step();
        ++r.steps;
        sum_door += stress_on(door, 2 * B);
        sum_beside += beside();
        ++n;
        if (travel() >= next * (1 - 1e-12) || travel() >= s.displacement * (1 - 1e-12))
          {
            r.displacement.push_back(travel());
            r.door.push_back(sum_door / n);
            r.beside.push_back(sum_beside / n);
            sum_door = sum_beside = 0;
            n                     = 0;
            next += s.interval;
          }
        if (progress && std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count() >= 10)
          {
            last = std::chrono::steady_clock::now();
            progress(travel());
          }
      }
    sim.walls[door].velocity = dem::Vector<2>::Zero();
    const auto least         = std::min_element(r.door.begin(), r.door.end());
    r.minimum                = *least;
    r.at_minimum             = r.displacement[least - r.door.begin()];
    double      sum          = 0;
    std::size_t m            = 0;
    for (std::size_t k = 0; k < r.door.size(); ++k)
      if (r.displacement[k] >= 0.9 * s.displacement)
        {
          sum += r.door[k];
          ++m;
        }
    r.final = m ? sum / m : r.door.back();
    return r;
  }
} // namespace studies::tunnel
