// GCC 12 warns of an uninitialised lane inside Eigen's AVX-512 kernels of the
// eigenvalue solver when built with -march=native: a false positive in the
// intrinsics header, reported where the solver is inlined into this file.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <dem/crushing/crushing_criterion.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace dem
{
  namespace
  {
    /// SplitMix64 (Steele, Lea & Flood 2014): a well-mixed 64-bit hash.
    std::uint64_t mix(std::uint64_t x)
    {
      x += 0x9e3779b97f4a7c15ull;
      x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
      x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
      return x ^ (x >> 31);
    }
  } // namespace

  double grain_strength(const CrushingCriterion &c, const double diameter, const std::uint64_t id)
  {
    if (!(c.weibull_modulus > 0))
      return c.strength;
    // U in (0, 1) from 53 bits of the hash of (seed, id).
    const std::uint64_t h = mix(mix(c.seed) ^ id);
    const double        u = (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;
    const double        m = c.weibull_modulus;
    return c.strength * std::pow(diameter / c.reference_diameter, -c.size_exponent / m) *
           std::pow(-std::log(u), 1.0 / m);
  }

  template <int dim>
  std::vector<StressTensor<dim>> particle_stresses(const Simulation<dim> &sim)
  {
    const auto                    &p = sim.particles;
    std::vector<StressTensor<dim>> sum(p.size(), StressTensor<dim>::Zero());
    const auto                    &c     = sim.contacts();
    const auto                    &force = c.pair_forces();
    for (std::size_t k = 0; k < c.size(); ++k)
      {
        if (!c.touching[k])
          continue;
        const std::size_t i = c.pairs.row_of[k], j = c.pairs.column[k];
        Vector<dim>       n        = p.position[j] - p.position[i];
        const double      distance = n.norm();
        if (!(distance > 0))
          continue;
        n /= distance;
        const double overlap = p.radius[i] + p.radius[j] - distance;
        // The middle of the overlap, from each centre.
        const Vector<dim> branch_i = (p.radius[i] - 0.5 * overlap) * n;
        const Vector<dim> branch_j = -(p.radius[j] - 0.5 * overlap) * n;
        sum[i] += branch_i * force[k].transpose();
        sum[j] -= branch_j * force[k].transpose();
      }
    const auto &w = sim.wall_contacts();
    for (std::size_t k = 0; k < w.size(); ++k)
      if (w.touching[k])
        {
          const std::size_t i = w.particle[k];
          sum[i] += (w.contact_point[k] - p.position[i]) * w.force[k].transpose();
        }
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const double volume = Dimension<dim>::volume(p.radius[i]);
        sum[i]              = (-0.5 / volume) * (sum[i] + sum[i].transpose()).eval();
      }
    return sum;
  }

  template <int dim>
  std::vector<double> max_contact_forces(const Simulation<dim> &sim)
  {
    std::vector<double> f(sim.particles.size(), 0.0);
    const auto         &c     = sim.contacts();
    const auto         &force = c.pair_forces();
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c.touching[k])
        {
          const double a       = force[k].norm();
          f[c.pairs.row_of[k]] = std::max(f[c.pairs.row_of[k]], a);
          f[c.pairs.column[k]] = std::max(f[c.pairs.column[k]], a);
        }
    const auto &w = sim.wall_contacts();
    for (std::size_t k = 0; k < w.size(); ++k)
      if (w.touching[k])
        f[w.particle[k]] = std::max(f[w.particle[k]], w.force[k].norm());
    return f;
  }

  template <int dim>
  std::vector<double> characteristic_stresses(const Simulation<dim>           &sim,
                                              const CrushingCriterion::Measure measure)
  {
    const auto         &p = sim.particles;
    std::vector<double> out(p.size(), 0.0);
    if (measure == CrushingCriterion::Measure::max_contact_force)
      {
        const auto f = max_contact_forces(sim);
        for (std::size_t i = 0; i < p.size(); ++i)
          out[i] = f[i] / std::pow(2.0 * p.radius[i], dim - 1);
        return out;
      }
    const auto s = particle_stresses(sim);
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const StressTensor<dim> dev = s[i] - (s[i].trace() / dim) * StressTensor<dim>::Identity();
        // 3D: sqrt(s:s/3), the octahedral shear stress; 2D: sqrt(s:s/2) =
        // (sigma_1 - sigma_2)/2.
        out[i] = std::sqrt(dev.squaredNorm() / (dim == 3 ? 3.0 : 2.0));
      }
    return out;
  }

  template <int dim>
  std::vector<std::size_t> particles_to_crush(const Simulation<dim> &sim, const CrushingCriterion &criterion)
  {
    const auto              &p      = sim.particles;
    const auto               stress = characteristic_stresses(sim, criterion.measure);
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const double d = 2.0 * p.radius[i];
        if (p.in_clump(i) || d <= criterion.minimum_diameter || !(stress[i] > 0))
          continue;
        if (stress[i] >= grain_strength(criterion, d, p.id[i]))
          out.push_back(i);
      }
    std::sort(out.begin(), out.end(),
              [&](const std::size_t a, const std::size_t b) { return p.id[a] < p.id[b]; });
    return out;
  }

  template <int dim>
  std::vector<Vector<dim>> minor_principal_directions(const Simulation<dim>          &sim,
                                                      const std::vector<std::size_t> &indices)
  {
    const auto               s = particle_stresses(sim);
    std::vector<Vector<dim>> out;
    for (const auto i : indices)
      {
        if (s[i].isZero(0.0))
          {
            out.push_back(Vector<dim>::UnitX());
            continue;
          }
        // Eigenvalues ascending: the first vector is the minor direction.
        Eigen::SelfAdjointEigenSolver<StressTensor<dim>> eig(s[i]);
        out.push_back(eig.eigenvectors().col(0));
      }
    return out;
  }

  template <int dim>
  std::size_t crush_particles(Simulation<dim> &sim, const CrushingCriterion &criterion,
                              const unsigned int n_fragments)
  {
    const auto chosen = particles_to_crush(sim, criterion);
    if (chosen.empty())
      return 0;
    sim.replace_by_fragments(chosen, n_fragments, minor_principal_directions(sim, chosen));
    return chosen.size();
  }

#define DEMFEM_INSTANTIATE_CRUSHING(dim)                                                                     \
  template std::vector<StressTensor<dim>> particle_stresses(const Simulation<dim> &);                        \
  template std::vector<double>            max_contact_forces(const Simulation<dim> &);                       \
  template std::vector<double> characteristic_stresses(const Simulation<dim> &, CrushingCriterion::Measure); \
  template std::vector<std::size_t> particles_to_crush(const Simulation<dim> &, const CrushingCriterion &);  \
  template std::vector<Vector<dim>> minor_principal_directions(const Simulation<dim> &,                      \
                                                               const std::vector<std::size_t> &);            \
  template std::size_t crush_particles(Simulation<dim> &, const CrushingCriterion &, unsigned int);
  DEMFEM_INSTANTIATE_CRUSHING(2)
  DEMFEM_INSTANTIATE_CRUSHING(3)
#undef DEMFEM_INSTANTIATE_CRUSHING
} // namespace dem
