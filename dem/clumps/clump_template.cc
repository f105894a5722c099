#include <dem/clumps/clump_template.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>

namespace dem
{
  template <int dim>
  ClumpTemplate<dim>::ClumpTemplate(const std::vector<Pebble<dim>> &reference_pebbles,
                                    const unsigned int resolution, std::string name)
      : name_(std::move(name))
  {
    set_frame(reference_pebbles, union_mass_properties(reference_pebbles, resolution));
  }

  template <int dim>
  ClumpTemplate<dim>::ClumpTemplate(const std::vector<Pebble<dim>> &reference_pebbles,
                                    const MassProperties<dim> &given, std::string name)
      : name_(std::move(name))
  {
    if (reference_pebbles.empty())
      throw std::invalid_argument("clump template '" + name_ + "': no pebble");
    for (const auto &p : reference_pebbles)
      if (!(p.radius > 0) || !p.centre.allFinite())
        throw std::invalid_argument("clump template '" + name_ + "': a pebble radius must be positive");
    if (!(given.volume > 0) || !given.centroid.allFinite())
      throw std::invalid_argument("clump template '" + name_ +
                                  "': the given volume must be positive, the centroid finite");
    if (!given.inertia.allFinite() ||
        (given.inertia - given.inertia.transpose()).norm() > 1e-12 * given.inertia.norm())
      throw std::invalid_argument("clump template '" + name_ +
                                  "': the given inertia tensor must be symmetric");
    set_frame(reference_pebbles, given);
  }

  template <int dim>
  void ClumpTemplate<dim>::set_frame(const std::vector<Pebble<dim>> &reference_pebbles,
                                     const MassProperties<dim>      &properties)
  {
    volume_ = properties.volume;
    pebbles_.clear();
    if constexpr (dim == 2)
      {
        if (!(properties.inertia(0, 0) > 0))
          throw std::invalid_argument("clump template '" + name_ + "': the inertia must be positive");
        principal_inertia_[0]  = properties.inertia(0, 0);
        reference_orientation_ = 0.0;
        for (const auto &p : reference_pebbles)
          pebbles_.push_back({Vector<2>(p.centre - properties.centroid), p.radius});
      }
    else
      {
        // Principal axes: the eigenvectors of the symmetric tensor, moments in
        // ascending order; the third axis is flipped if needed for a proper
        // rotation (det +1).
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(properties.inertia);
        if (eigen.info() != Eigen::Success || !(eigen.eigenvalues().minCoeff() > 0))
          throw std::invalid_argument("clump template '" + name_ +
                                      "': the inertia tensor must be positive definite");
        Eigen::Matrix3d axes = eigen.eigenvectors();
        if (axes.determinant() < 0)
          axes.col(2) = -axes.col(2);
        principal_inertia_     = eigen.eigenvalues();
        reference_orientation_ = Eigen::Quaterniond(axes).normalized();
        for (const auto &p : reference_pebbles)
          pebbles_.push_back({Vector<3>(axes.transpose() * (p.centre - properties.centroid)), p.radius});
      }
  }

  template <int dim>
  double ClumpTemplate<dim>::equivalent_diameter() const
  {
    // 2D: pi d^2 / 4 = A; 3D: pi d^3 / 6 = V.
    if constexpr (dim == 2)
      return 2.0 * std::sqrt(volume_ / pi);
    else
      return std::cbrt(6.0 * volume_ / pi);
  }

  template <int dim>
  double ClumpTemplate<dim>::bounding_radius() const
  {
    double r = 0;
    for (const auto &p : pebbles_)
      r = std::max(r, p.centre.norm() + p.radius);
    return r;
  }

  template <int dim>
  ClumpTemplate<dim> ClumpTemplate<dim>::scaled(const double factor) const
  {
    if (!(factor > 0) || !std::isfinite(factor))
      throw std::invalid_argument("clump template '" + name_ + "': the scale factor must be positive");
    ClumpTemplate out = *this;
    for (auto &p : out.pebbles_)
      {
        p.centre *= factor;
        p.radius *= factor;
      }
    out.volume_            = volume_ * std::pow(factor, dim);
    out.principal_inertia_ = principal_inertia_ * std::pow(factor, dim + 2);
    return out;
  }

  template class ClumpTemplate<2>;
  template class ClumpTemplate<3>;
} // namespace dem
