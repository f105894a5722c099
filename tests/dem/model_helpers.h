// Small models for the DEM unit tests.
#pragma once

#include <dem/contact/contact_laws.h>
#include <dem/simulation.h>

#include <omp.h>

#include <string>
#include <vector>

namespace dem::testing
{
  /// A material for the linear law.
  inline Material linear_material(const double kn, const double ks, const double friction,
                                  const double damping_ratio = 0.0, const double density = 2630)
  {
    Material m;
    m.name     = "linear";
    m.density  = density;
    m.friction = friction;
    m.contact.set("normal stiffness", kn);
    m.contact.set("shear stiffness", ks);
    m.contact.set("normal damping ratio", damping_ratio);
    m.contact.set("shear damping ratio", damping_ratio);
    m.contact.fill_defaults(LinearLaw::entries());
    return m;
  }

  /// A material for the Hertz law.
  inline Material hertz_material(const double shear_modulus, const double poisson, const double friction,
                                 const double density = 2630)
  {
    Material m;
    m.name     = "hertz";
    m.density  = density;
    m.friction = friction;
    m.contact.set("shear modulus", shear_modulus);
    m.contact.set("poisson ratio", poisson);
    m.contact.fill_defaults(HertzLaw::entries());
    return m;
  }

  /// A horizontal floor through the origin, wide enough for the tests.
  template <int dim>
  Wall<dim> floor_wall(const double half_width, const std::uint16_t material);

  template <>
  inline Wall<2> floor_wall<2>(const double half_width, const std::uint16_t material)
  {
    return Wall<2>("floor", WallShape<2>::Segment{Vector<2>(-half_width, 0), Vector<2>(half_width, 0)},
                   Vector<2>::Zero(), material);
  }

  template <>
  inline Wall<3> floor_wall<3>(const double half_width, const std::uint16_t material)
  {
    const double h = half_width;
    return Wall<3>("floor",
                   walls::make_convex_facet(
                       {Vector<3>(-h, -h, 0), Vector<3>(h, -h, 0), Vector<3>(h, h, 0), Vector<3>(-h, h, 0)}),
                   Vector<3>::Zero(), material);
  }

  /// The centres of a square (2D) or cubic (3D) lattice of n_side sites per
  /// side, `first` from the origin along each axis and `spacing` apart, in
  /// order of the axes (the last varying fastest).
  template <int dim>
  std::vector<Vector<dim>> lattice_sites(const int n_side, const double first, const double spacing)
  {
    std::vector<Vector<dim>> sites;
    for (int a = 0; a < n_side; ++a)
      for (int b = 0; b < n_side; ++b)
        for (int c = 0; c < (dim == 2 ? 1 : n_side); ++c)
          {
            const int   k[3] = {a, b, c};
            Vector<dim> x;
            for (int d = 0; d < dim; ++d)
              x[d] = first + k[d] * spacing;
            sites.push_back(x);
          }
    return sites;
  }

  /// The vertical axis: y in 2D, z in 3D.
  template <int dim>
  constexpr int up = dim - 1;
  /// Sets the OpenMP thread count for a scope, and puts the old one back.
  class ThreadCount
  {
  public:
    explicit ThreadCount(const int n) : old_(omp_get_max_threads()), old_dynamic_(omp_get_dynamic())
    {
      omp_set_dynamic(0);
      omp_set_num_threads(n);
    }
    ~ThreadCount()
    {
      omp_set_num_threads(old_);
      omp_set_dynamic(old_dynamic_);
    }

    /// The number of threads a parallel region gets now.
    static int in_parallel()
    {
      int n = 0;
#pragma omp parallel
      {
#pragma omp single
        n = omp_get_num_threads();
      }
      return n;
    }

  private:
    int old_, old_dynamic_;
  };
} // namespace dem::testing
