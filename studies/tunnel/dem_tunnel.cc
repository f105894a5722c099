#include <dem/measure/measurement_region.h>
#include <studies/tunnel/dem_tunnel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace studies::tunnel
{
  namespace
  {
    dem::Vector<2> axis_of(const TunnelGround &g) { return dem::Vector<2>(0, g.axis_y()); }
  } // namespace

  Excavation excavate(dem::Simulation<2> &sim, const TunnelGround &ground, const double lining_gap,
                      const std::uint16_t wall, const int segments)
  {
    auto                    &p    = sim.particles;
    const dem::Vector<2>     axis = axis_of(ground);
    const std::size_t        n    = p.size();
    std::vector<char>        inside(n, 0);
    std::vector<std::size_t> removed, free, clumps;
    for (std::size_t i = 0; i < n; ++i)
      if (!p.in_clump(i) && (p.position[i] - axis).norm() < ground.radius())
        {
          inside[i] = 1;
          free.push_back(i);
        }
    // A clump with a pebble's centre inside goes whole.
    for (std::size_t c = 0; c < sim.clumps.size(); ++c)
      {
        const auto first = sim.clumps.pebble_start[c], last = sim.clumps.pebble_start[c + 1];
        bool       in = false;
        for (auto k = first; k < last && !in; ++k)
          in = (p.position[sim.clumps.pebble_index[k]] - axis).norm() < ground.radius();
        if (in)
          {
            clumps.push_back(c);
            for (auto k = first; k < last; ++k)
              inside[sim.clumps.pebble_index[k]] = 1;
          }
      }
    for (std::size_t i = 0; i < n; ++i)
      if (inside[i])
        removed.push_back(i);
    if (removed.empty())
      throw std::runtime_error("tunnel: no disc inside the tunnel's outline (a diameter of several discs)");
    // The removed discs' forces and moments on the others at the last step.
    std::vector<dem::Vector<2>> force(n, dem::Vector<2>::Zero());
    std::vector<double>         moment(n, 0);
    std::vector<char>           touched(n, 0);
    const auto                 &c     = sim.contacts();
    const auto                 &pairs = c.pair_forces();
    for (std::size_t k = 0; k < c.size(); ++k)
      {
        const std::size_t i = c.pairs.row_of[k], j = c.pairs.column[k];
        if (!c.touching[k] || inside[i] == inside[j])
          continue;
        const std::size_t    keep = inside[i] ? j : i, gone = inside[i] ? i : j;
        const dem::Vector<2> f = inside[i] ? dem::Vector<2>(-pairs[k]) : pairs[k];
        // The force acts at the contact, a radius from the kept disc's centre.
        const dem::Vector<2> arm = p.radius[keep] * (p.position[gone] - p.position[keep]).normalized();
        force[keep] += f;
        moment[keep] += arm[0] * f[1] - arm[1] * f[0];
        if (c.with_rolling)
          moment[keep] += inside[i] ? -c.rolling_moment[k][0] : c.rolling_moment[k][0];
        touched[keep] = 1;
      }
    Excavation e;
    e.n_removed        = removed.size();
    std::size_t before = 0; // removed discs before index i
    for (std::size_t i = 0; i < n; ++i)
      if (inside[i])
        ++before;
      else if (touched[i])
        {
          e.supported.push_back(i - before);
          e.force.push_back(force[i]);
          e.moment.push_back(moment[i]);
        }
    e.mass_removed = sim.remove_bodies(clumps, free);
    if (lining_gap >= 0)
      {
        double edge = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < p.size(); ++i)
          edge = std::min(edge, (p.position[i] - axis).norm() - p.radius[i]);
        e.lining_radius = edge - lining_gap;
        if (!(e.lining_radius > 0.1 * ground.radius()))
          throw std::invalid_argument("tunnel: a lining gap of " + std::to_string(lining_gap) +
                                      " m leaves no lining (the discs' innermost edge is " +
                                      std::to_string(edge) + " m from the axis)");
        // The chords touch the circle of the lining's radius at their middles.
        const double corner = e.lining_radius / std::cos(M_PI / segments);
        for (int k = 0; k < segments; ++k)
          {
            const double a0 = 2 * M_PI * k / segments, a1 = 2 * M_PI * (k + 1) / segments;
            e.lining_walls.push_back(sim.walls.size());
            sim.walls.emplace_back(
                "lining " + std::to_string(k),
                dem::WallShape<2>::Segment{axis + corner * dem::Vector<2>(std::cos(a0), std::sin(a0)),
                                           axis + corner * dem::Vector<2>(std::cos(a1), std::sin(a1))},
                axis, wall);
          }
        sim.initialize();
      }
    return e;
  }

  std::size_t add_support(dem::Simulation<2> &sim, const Excavation &excavation, const double &factor)
  {
    return sim.add_hook(dem::HookPoint::post_force, [&excavation, &factor](dem::Simulation<2> &s) {
      const double f = factor;
      for (std::size_t k = 0; k < excavation.supported.size(); ++k)
        {
          const std::size_t i = excavation.supported[k];
          s.particles.force[i] += f * excavation.force[k];
          s.particles.moment[i][0] += f * excavation.moment[k];
        }
    });
  }

  dem::Vector<2> mean_position(const dem::ParticleStore<2> &p, const std::vector<std::size_t> &group)
  {
    dem::Vector<2> sum = dem::Vector<2>::Zero();
    for (const auto i : group)
      sum += p.position[i];
    return sum / static_cast<double>(group.size());
  }

  double median_settlement(const dem::ParticleStore<2> &p, const std::vector<std::size_t> &group,
                           const std::vector<double> &start)
  {
    std::vector<double> down;
    for (std::size_t k = 0; k < group.size(); ++k)
      down.push_back(start[k] - p.position[group[k]][1]);
    std::sort(down.begin(), down.end());
    const std::size_t m = down.size() / 2;
    return down.size() % 2 ? down[m] : 0.5 * (down[m - 1] + down[m]);
  }

  Gauges make_gauges(const dem::Simulation<2> &sim, const TunnelGround &ground, const double stretch,
                     const double subsurface_depth, const int sectors)
  {
    const auto          &p       = sim.particles;
    const dem::Vector<2> axis    = axis_of(ground);
    const int            n       = std::max(1, static_cast<int>(std::floor(2 * ground.side / stretch)));
    const double         w       = 2 * ground.side / n;
    double               largest = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      largest = std::max(largest, p.radius[i]);
    Gauges g;
    g.subsurface_y  = ground.height() - subsurface_depth;
    auto stretch_of = [&](const std::size_t i) {
      return std::clamp(static_cast<int>(std::floor((p.position[i][0] + ground.side) / w)), 0, n - 1);
    };
    std::vector<double>      top(n, -std::numeric_limits<double>::infinity());
    std::vector<std::size_t> near(n, p.size());
    std::vector<std::size_t> closest(sectors, p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const auto &x = p.position[i];
        const int   s = stretch_of(i);
        top[s]        = std::max(top[s], x[1] + p.radius[i]);
        if (near[s] == p.size() ||
            std::abs(x[1] - g.subsurface_y) < std::abs(p.position[near[s]][1] - g.subsurface_y))
          near[s] = i;
        const dem::Vector<2> d = x - axis;
        if (d.norm() < ground.radius() + 0.25 * ground.diameter)
          {
            double a = std::atan2(d[1], d[0]);
            if (a < 0)
              a += 2 * M_PI;
            // Sectors centred on the angles 2 pi k / sectors.
            const int k = static_cast<int>(std::floor(a / (2 * M_PI) * sectors + 0.5)) % sectors;
            if (closest[k] == p.size() || d.norm() < (p.position[closest[k]] - axis).norm())
              closest[k] = i;
          }
      }
    std::vector<std::vector<std::size_t>> surface(n), subsurface(n);
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const int s = stretch_of(i);
        if (p.position[i][1] + p.radius[i] >= top[s] - 2 * largest)
          surface[s].push_back(i);
        if (std::abs(p.position[i][1] - g.subsurface_y) <= largest)
          subsurface[s].push_back(i);
      }
    for (int s = 0; s < n; ++s)
      if (!surface[s].empty())
        {
          if (subsurface[s].empty())
            subsurface[s].push_back(near[s]);
          g.surface.push_back(surface[s]);
          g.surface_start.push_back(mean_position(p, surface[s]));
          g.subsurface.push_back(subsurface[s]);
          g.subsurface_start.push_back(mean_position(p, subsurface[s]));
          for (auto [group, y] :
               {std::pair{&surface[s], &g.surface_start_y}, std::pair{&subsurface[s], &g.subsurface_start_y}})
            {
              y->emplace_back();
              for (const auto i : *group)
                y->back().push_back(p.position[i][1]);
            }
        }
    for (int k = 0; k < sectors; ++k)
      if (closest[k] < p.size())
        {
          g.boundary.push_back(closest[k]);
          g.boundary_start.push_back(p.position[closest[k]]);
          g.boundary_angle.push_back(2 * M_PI * k / sectors);
        }
    if (g.surface.size() < 4)
      throw std::runtime_error("tunnel: fewer than four surface gauges (a narrower 'gauge spacing')");
    if (g.boundary.size() < 8)
      throw std::runtime_error("tunnel: fewer than eight sectors of the opening hold a disc (a larger "
                               "diameter over the discs)");
    return g;
  }

  std::vector<dem::Vector<2>> circle_centres(const TunnelGround &ground, const double radius,
                                             std::vector<std::string> &names)
  {
    const double                R = ground.radius(), y = ground.axis_y();
    std::vector<dem::Vector<2>> c{{0, y + R + radius}, {R + radius, y}, {0, y - R - radius}};
    names = {"crown", "springline", "invert"};
    for (int k = 1; y + R + radius + k * radius + radius <= ground.height(); ++k)
      {
        c.emplace_back(0, y + R + radius + k * radius);
        names.push_back("above crown " + std::to_string(k));
      }
    return c;
  }

  std::vector<Circle> measure_circles(const dem::Simulation<2> &sim, const TunnelGround &ground,
                                      const std::vector<dem::Vector<2>> &centres,
                                      const std::vector<std::string> &names, const double radius)
  {
    const dem::Vector<2> axis = axis_of(ground);
    std::vector<Circle>  out;
    for (std::size_t k = 0; k < centres.size(); ++k)
      {
        const dem::MeasurementRegion<2> region(names[k], centres[k], radius);
        const auto                      m = region.measure(sim);
        Circle                          c;
        c.name                 = names[k];
        c.centre               = centres[k];
        const dem::Vector<2> n = (centres[k] - axis).normalized(), t(-n[1], n[0]);
        c.radial               = n.dot(m.stress * n);
        c.hoop                 = t.dot(m.stress * t);
        c.shear                = n.dot(m.stress * t);
        c.porosity             = m.porosity;
        c.n_particles          = m.n_particles;
        // The major principal direction's angle from the x axis, then from the vertical.
        const double angle = 0.5 * std::atan2(2 * m.stress(0, 1), m.stress(0, 0) - m.stress(1, 1));
        c.rotation         = 90 - std::abs(angle) * 180 / M_PI;
        out.push_back(c);
      }
    return out;
  }

  std::vector<dem::Vector<2>> lattice_centres(const TunnelGround &ground, const double radius)
  {
    const dem::Vector<2>        axis = axis_of(ground);
    std::vector<dem::Vector<2>> c;
    const int                   nx = static_cast<int>(std::floor(ground.side / (2 * radius) - 0.5));
    for (double y = radius; y <= ground.height() - 2 * radius; y += 2 * radius)
      for (int i = -nx; i <= nx; ++i)
        {
          const dem::Vector<2> x(2 * radius * i, y);
          if ((x - axis).norm() >= ground.radius() + radius)
            c.push_back(x);
        }
    return c;
  }

  double lattice_dilation(const Stage &stage, const Stage &reference, const double radius)
  {
    double dv = 0;
    for (std::size_t k = 0; k < stage.lattice.size(); ++k)
      dv += 4 * radius * radius * (stage.lattice[k] - reference.lattice[k]) / (1 - stage.lattice[k]);
    return dv;
  }

  Stage measure_stage(const dem::Simulation<2> &sim, const TunnelGround &ground, const Gauges &gauges,
                      const Excavation &excavation, const std::vector<dem::Vector<2>> &centres,
                      const std::vector<std::string> &names, const double circle_radius,
                      const std::vector<dem::Vector<2>> &lattice)
  {
    const auto          &p    = sim.particles;
    const dem::Vector<2> axis = axis_of(ground);
    Stage                s;
    std::vector<double>  x;
    for (std::size_t k = 0; k < gauges.surface.size(); ++k)
      {
        s.surface.push_back(median_settlement(p, gauges.surface[k], gauges.surface_start_y[k]));
        s.subsurface.push_back(median_settlement(p, gauges.subsurface[k], gauges.subsurface_start_y[k]));
        x.push_back(gauges.surface_start[k][0]);
      }
    s.trough_area = trough_area(x, s.surface);
    if (*std::max_element(s.surface.begin(), s.surface.end()) > 0)
      {
        s.trough = fit_gaussian_trough(x, s.surface);
        s.fitted = true;
      }
    const std::size_t m = s.surface.size();
    s.side_settlement   = 0.25 * (s.surface[0] + s.surface[1] + s.surface[m - 1] + s.surface[m - 2]);
    // The opening: inward radial displacements round it, the crown's, the invert's and the springlines'.
    const double sector = 2 * M_PI / gauges.boundary.size();
    for (std::size_t k = 0; k < gauges.boundary.size(); ++k)
      {
        const dem::Vector<2> start = gauges.boundary_start[k], now = p.position[gauges.boundary[k]];
        const double         inward = (start - axis).norm() - (now - axis).norm();
        s.tunnel_loss += inward * ground.radius() * sector;
        const double a = gauges.boundary_angle[k];
        auto at = [&](const double b) { return std::abs(std::remainder(a - b, 2 * M_PI)) < 0.5 * sector; };
        if (at(0.5 * M_PI))
          s.crown = start[1] - now[1];
        if (at(1.5 * M_PI))
          s.invert = now[1] - start[1];
        if (at(0) || at(M_PI))
          s.springline += 0.5 * inward;
      }
    s.circles = measure_circles(sim, ground, centres, names, circle_radius);
    for (const auto &x : lattice)
      s.lattice.push_back(dem::MeasurementRegion<2>("lattice", x, circle_radius).measure(sim).porosity);
    for (const auto w : excavation.lining_walls)
      {
        s.lining_load += sim.walls[w].force.norm();
        s.lining_contacts += sim.walls[w].n_contacts;
      }
    return s;
  }

  namespace
  {
    /// The top over the crown of the highest circle of the column above it,
    /// in a row from the crown, for which `holds` is true.
    template <typename Holds>
    double column_height(const TunnelGround &ground, const Stage &stage, const double radius, Holds holds)
    {
      const double crown  = ground.axis_y() + ground.radius();
      double       height = 0;
      for (std::size_t k = 0; k < stage.circles.size(); ++k)
        {
          const auto &c = stage.circles[k];
          if (c.name != "crown" && c.name.rfind("above crown", 0) != 0)
            continue;
          if (!holds(k))
            break;
          height = c.centre[1] + radius - crown;
        }
      return height;
    }
  } // namespace

  double loosened_height(const TunnelGround &ground, const Stage &stage, const Stage &reference,
                         const double threshold, const double radius)
  {
    return column_height(ground, stage, radius, [&](const std::size_t k) {
      return stage.circles[k].porosity - reference.circles[k].porosity > threshold;
    });
  }

  double arch_height(const TunnelGround &ground, const Stage &stage, const Stage &reference,
                     const double relief, const double radius)
  {
    // Over the crown the radial direction is the vertical.
    return column_height(ground, stage, radius, [&](const std::size_t k) {
      return stage.circles[k].radial < relief * reference.circles[k].radial;
    });
  }

} // namespace studies::tunnel
