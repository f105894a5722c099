#include <dem/generate/agglomerate.h>
#include <dem/generate/random_stream.h>
#include <dem/simulation.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace dem
{
  void AgglomerateParameters::check() const
  {
    if (!(pebbles_per_diameter >= 2) || !std::isfinite(pebbles_per_diameter))
      throw std::invalid_argument("agglomerates: the pebbles per diameter must be at least 2");
    if (!(radius_variation >= 0 && radius_variation < 0.5))
      throw std::invalid_argument("agglomerates: the pebble radius variation must be in [0, 0.5)");
  }

  namespace
  {
    /// The points of a close-packed lattice of nearest-neighbour distance
    /// `spacing` through the origin within `reach` of it, in a fixed order.
    std::vector<Vector<2>> lattice_points(const Vector<2> &, const double spacing, const double reach)
    {
      // Hexagonal: i a1 + j a2, a1 = s (1, 0), a2 = s (1/2, sqrt(3)/2).
      std::vector<Vector<2>> out;
      const int              n = static_cast<int>(std::ceil(reach / spacing)) + 2;
      for (int j = -n; j <= n; ++j)
        for (int i = -2 * n; i <= 2 * n; ++i)
          {
            const Vector<2> x(spacing * (i + 0.5 * j), spacing * 0.5 * std::sqrt(3.0) * j);
            if (x.norm() <= reach)
              out.push_back(x);
          }
      return out;
    }

    std::vector<Vector<3>> lattice_points(const Vector<3> &, const double spacing, const double reach)
    {
      // Face-centred cubic: a cube of side a = sqrt(2) s and its four-point basis.
      const double                   a     = std::sqrt(2.0) * spacing;
      const std::array<Vector<3>, 4> basis = {Vector<3>(0, 0, 0), Vector<3>(0.5 * a, 0.5 * a, 0),
                                              Vector<3>(0.5 * a, 0, 0.5 * a), Vector<3>(0, 0.5 * a, 0.5 * a)};
      std::vector<Vector<3>>         out;
      const int                      n = static_cast<int>(std::ceil(reach / a)) + 2;
      for (int l = -n; l <= n; ++l)
        for (int j = -n; j <= n; ++j)
          for (int i = -n; i <= n; ++i)
            for (const auto &b : basis)
              {
                const Vector<3> x = Vector<3>(i * a, j * a, l * a) + b;
                if (x.norm() <= reach)
                  out.push_back(x);
              }
      return out;
    }

    /// A rotation drawn from `stream`: an angle in 2D, a uniform unit
    /// quaternion in 3D (four normal draws, normalised).
    Eigen::Matrix2d random_rotation(const Vector<2> &, RandomStream &stream)
    {
      return Eigen::Rotation2Dd(2 * pi * stream.uniform()).toRotationMatrix();
    }

    Eigen::Matrix3d random_rotation(const Vector<3> &, RandomStream &stream)
    {
      Eigen::Quaterniond q(stream.normal(), stream.normal(), stream.normal(), stream.normal());
      q.normalize();
      return q.toRotationMatrix();
    }
  } // namespace

  template <int dim>
  ParticleStore<dim> build_agglomerates(const ParticleStore<dim>    &grains,
                                        const AgglomerateParameters &parameters, AgglomerateMap &map)
  {
    parameters.check();
    map = AgglomerateMap();
    std::vector<std::size_t> order(grains.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(),
              [&](const std::size_t a, const std::size_t b) { return grains.id[a] < grains.id[b]; });
    RandomStream       stream(parameters.seed);
    ParticleStore<dim> out;
    std::uint64_t      next_id = 1;
    for (const std::size_t g : order)
      {
        if (grains.in_clump(g))
          throw std::invalid_argument("agglomerates: particle " + std::to_string(grains.id[g]) +
                                      " is a pebble of a clump");
        const double R = grains.radius[g], r = R / parameters.pebbles_per_diameter;
        // Lattice points within R - r (a relative tolerance keeps the rings
        // that touch the grain's surface exactly).
        const auto          points   = lattice_points(Vector<dim>(), 2 * r, (R - r) * (1 + 1e-12));
        const auto          rotation = random_rotation(Vector<dim>(), stream);
        std::vector<double> radii(points.size());
        double              volume = 0;
        for (auto &x : radii)
          {
            x = r * (1 - parameters.radius_variation * stream.uniform());
            volume += Dimension<dim>::volume(x);
          }
        // One density for the agglomerate: the grain's mass over the pebbles' volume.
        const double density = grains.mass[g] / volume;
        const auto   a       = static_cast<std::uint32_t>(map.grain_id.size());
        map.grain_id.push_back(grains.id[g]);
        map.grain_radius.push_back(R);
        map.grain_mass.push_back(grains.mass[g]);
        map.pebble_radius.push_back(r);
        for (std::size_t k = 0; k < points.size(); ++k)
          {
            const Vector<dim> offset = rotation * points[k];
            const std::size_t i = out.add(grains.position[g] + offset, radii[k], density, grains.material[g],
                                          next_id);
            // The grain's rigid-body velocity at the pebble's centre.
            out.velocity[i] = grains.velocity[g] + Dimension<dim>::cross(grains.spin[g], offset);
            out.spin[i]     = grains.spin[g];
            out.groups[i]   = grains.groups[g];
            out.fixity[i]   = grains.fixity[g];
            if (map.agglomerate_of.size() <= next_id)
              map.agglomerate_of.resize(next_id + 1, AgglomerateMap::none);
            map.agglomerate_of[next_id] = a;
            ++next_id;
          }
      }
    return out;
  }

  template <int dim>
  std::size_t install_agglomerate_bonds(Simulation<dim> &sim, const AgglomerateMap &map,
                                        const ParallelBondParameters &bond, const double radius_variation)
  {
    BondSelection<dim> selection;
    // Lattice neighbours sit 2r apart: their gap is at most 2 delta r, i.e.
    // 2 delta / (1 - delta) of the smaller radius; the next lattice shell is
    // 2 (sqrt(3) - 1) r away in 2D (2 (sqrt(2) - 1) r in 3D), far beyond.
    selection.gap_ratio   = 2 * radius_variation / (1 - radius_variation) + 1e-9;
    selection.pair_filter = [&map](const ParticleStore<dim> &p, const std::size_t i, const std::size_t j) {
      const auto a = map.of(p.id[i]);
      return a != AgglomerateMap::none && a == map.of(p.id[j]);
    };
    return sim.install_parallel_bonds(bond, selection);
  }

  template ParticleStore<2> build_agglomerates<2>(const ParticleStore<2> &, const AgglomerateParameters &,
                                                  AgglomerateMap &);
  template ParticleStore<3> build_agglomerates<3>(const ParticleStore<3> &, const AgglomerateParameters &,
                                                  AgglomerateMap &);
  template std::size_t      install_agglomerate_bonds<2>(Simulation<2> &, const AgglomerateMap &,
                                                    const ParallelBondParameters &, double);
  template std::size_t      install_agglomerate_bonds<3>(Simulation<3> &, const AgglomerateMap &,
                                                    const ParallelBondParameters &, double);
} // namespace dem
