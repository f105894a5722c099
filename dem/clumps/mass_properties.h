// Volume, centroid and inertia of a union of overlapping discs or spheres.
#pragma once

#include <dem/core/dimension.h>

#include <vector>

namespace dem
{
  /// One disc (2D) or sphere (3D) of a clump: its centre and radius [m].
  template <int dim>
  struct Pebble
  {
    Vector<dim> centre;
    double      radius;
  };

  /// Inertia per unit density: 1 x 1 in 2D (about z), 3 x 3 in 3D.
  template <int dim>
  using InertiaTensor = Eigen::Matrix<double, n_rotations<dim>, n_rotations<dim>>;

  /**
   * Mass properties of a solid of unit density: volume [m^3] (in 2D an area
   * times the unit thickness), centroid [m] and the inertia tensor about the
   * centroid [m^5] (2D: the polar moment about z of the unit-thickness slab).
   * Multiply volume and inertia by the density for a mass and an inertia.
   */
  template <int dim>
  struct MassProperties
  {
    double             volume   = 0;
    Vector<dim>        centroid = Vector<dim>::Zero();
    InertiaTensor<dim> inertia  = InertiaTensor<dim>::Zero();
  };

  /// Rows per axis of union_mass_properties() by default: 20000 in 2D, 500 x
  /// 500 in 3D. The relative error of the volume and of the principal moments is
  /// then below 1e-6 (2D) and 1e-4 (3D) for the lens-shaped unions of the tests
  /// (tests/dem/clump_test.cc).
  template <int dim>
  constexpr unsigned int default_mass_resolution = dim == 2 ? 20000 : 500;

  /**
   * Mass properties of the union of `pebbles` (overlaps counted once), by a
   * deterministic quadrature: the bounding box is cut into `resolution` rows
   * along its longest side (and as many of the same width along the others);
   * along each row (a line parallel to x through the row's centre) the union
   * of the pebbles is a union of intervals, which is found exactly (sorted and
   * merged) and integrated exactly (the moments of x, x^2); across the rows
   * the midpoint rule is used, with the exact second moment of a row's
   * width (h^2/12) added. The error comes from the rows that cut the pebbles'
   * edges and falls as resolution^-3/2. Throws std::invalid_argument for no
   * pebble, a radius that is not positive or a resolution below 8.
   */
  template <int dim>
  MassProperties<dim> union_mass_properties(const std::vector<Pebble<dim>> &pebbles,
                                            unsigned int resolution = default_mass_resolution<dim>);
} // namespace dem
