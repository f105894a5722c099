#include <dem/measure/measurement_region.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dem
{
  namespace
  {
    /// Area common to two circles of radii a and b whose centres are d apart.
    double lens_area(const double a, const double b, const double d)
    {
      if (d >= a + b)
        return 0;
      if (d <= std::abs(a - b))
        return pi * std::pow(std::min(a, b), 2);
      // Sum of the two circular segments (e.g. Weisstein, "Circle-Circle Intersection").
      const double alpha = std::acos(std::clamp((d * d + a * a - b * b) / (2 * d * a), -1.0, 1.0));
      const double beta  = std::acos(std::clamp((d * d + b * b - a * a) / (2 * d * b), -1.0, 1.0));
      return a * a * (alpha - 0.5 * std::sin(2 * alpha)) + b * b * (beta - 0.5 * std::sin(2 * beta));
    }

    /// Volume common to two spheres of radii a and b whose centres are d apart:
    /// pi (a + b - d)^2 (d^2 + 2 d b - 3 b^2 + 2 d a + 6 b a - 3 a^2) / (12 d)
    /// (Weisstein, "Sphere-Sphere Intersection").
    double lens_volume(const double a, const double b, const double d)
    {
      if (d >= a + b)
        return 0;
      if (d <= std::abs(a - b))
        return 4.0 / 3.0 * pi * std::pow(std::min(a, b), 3);
      return pi * std::pow(a + b - d, 2) *
             (d * d + 2 * d * b - 3 * b * b + 2 * d * a + 6 * b * a - 3 * a * a) / (12 * d);
    }
  } // namespace

  template <int dim>
  MeasurementRegion<dim>::MeasurementRegion(std::string name, const Vector<dim> &centre, const double radius)
      : name_(std::move(name)), centre_(centre), radius_(radius)
  {
    if (!(radius > 0))
      throw std::invalid_argument("measurement region '" + name_ + "': the radius must be > 0");
  }

  template <int dim>
  double MeasurementRegion<dim>::volume_inside(const Vector<dim> &x, const double r) const
  {
    const double d = (x - centre_).norm();
    return dim == 2 ? lens_area(radius_, r, d) : lens_volume(radius_, r, d);
  }

  template <int dim>
  RegionMeasurement<dim> MeasurementRegion<dim>::measure(const Simulation<dim> &sim) const
  {
    using Tensor        = typename RegionMeasurement<dim>::Tensor;
    const auto  &p      = sim.particles;
    const double r2     = radius_ * radius_;
    auto         inside = [&](const Vector<dim> &x) { return (x - centre_).squaredNorm() <= r2; };

    RegionMeasurement<dim> m;
    double                 solid = 0, particle_volume = 0, mass = 0;
    Vector<dim>            mean_x = Vector<dim>::Zero(), mean_v = Vector<dim>::Zero();
    std::vector<char>      in(p.size(), 0);
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        solid += volume_inside(p.position[i], p.radius[i]);
        if (inside(p.position[i]))
          {
            in[i] = 1;
            ++m.n_particles;
            particle_volume += Dimension<dim>::volume(p.radius[i]);
            mean_x += p.position[i];
            mean_v += p.velocity[i];
            m.velocity += p.mass[i] * p.velocity[i];
            mass += p.mass[i];
          }
      }
    m.porosity = 1 - solid / volume();
    if (m.n_particles == 0)
      return m;
    mean_x /= static_cast<double>(m.n_particles);
    mean_v /= static_cast<double>(m.n_particles);
    m.velocity /= mass;

    // Contact sums: sum_c (x_c - x_p) F_c over the particles inside.
    Tensor      moment_sum         = Tensor::Zero();
    std::size_t contacts_of_inside = 0;
    const auto &c                  = sim.contacts();
    const auto &force              = c.pair_forces();
    for (std::size_t k = 0; k < c.size(); ++k)
      {
        if (!c.touching[k])
          continue;
        const std::uint32_t i = c.pairs.row_of[k], j = c.pairs.column[k];
        const Vector<dim>   d    = p.position[j] - p.position[i];
        const double        dist = d.norm();
        const Vector<dim>   n    = d / dist;
        const double        u    = p.radius[i] + p.radius[j] - dist;
        const Vector<dim>   x_c  = p.position[i] + (p.radius[i] - 0.5 * u) * n;
        if (in[i])
          {
            moment_sum += (x_c - p.position[i]) * force[k].transpose();
            ++contacts_of_inside;
          }
        if (in[j])
          {
            moment_sum -= (x_c - p.position[j]) * force[k].transpose();
            ++contacts_of_inside;
          }
        if (inside(x_c))
          {
            m.fabric += n * n.transpose();
            ++m.n_contacts;
          }
      }
    const auto &w = sim.wall_contacts();
    for (std::size_t k = 0; k < w.size(); ++k)
      if (w.touching[k] && in[w.particle[k]])
        {
          const std::uint32_t i = w.particle[k];
          moment_sum += (w.contact_point[k] - p.position[i]) * w.force[k].transpose();
          ++contacts_of_inside;
        }
    m.stress = -((1 - m.porosity) / particle_volume) * moment_sum;
    // The average is symmetric in equilibrium; report the symmetric part.
    m.stress              = 0.5 * (m.stress + m.stress.transpose()).eval();
    m.coordination_number = static_cast<double>(contacts_of_inside) / m.n_particles;
    if (m.n_contacts > 0)
      m.fabric /= static_cast<double>(m.n_contacts);

    // Velocity gradient L minimising sum |v - mean_v - L (x - mean_x)|^2.
    Tensor xx = Tensor::Zero(), vx = Tensor::Zero();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (in[i])
        {
          const Vector<dim> dx = p.position[i] - mean_x;
          xx += dx * dx.transpose();
          vx += (p.velocity[i] - mean_v) * dx.transpose();
        }
    if (m.n_particles > static_cast<std::size_t>(dim) && std::abs(xx.determinant()) > 0)
      {
        const Tensor l = vx * xx.inverse();
        m.strain_rate  = -0.5 * (l + l.transpose()); // compression positive
      }
    return m;
  }

  template class MeasurementRegion<2>;
  template class MeasurementRegion<3>;
} // namespace dem
