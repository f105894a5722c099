// Meshes made in code for the far field, and meshes read from Gmsh. Each
// names its boundaries with ids (documented per function) and its zones with
// material ids (0 unless said).
#pragma once

#include <deal.II/distributed/tria.h>
#include <deal.II/grid/tria.h>

#include <string>
#include <vector>

namespace fem
{
  /// Copy a coarse serial mesh (with its boundary and material ids) into the
  /// distributed one.
  template <int dim>
  void distribute_coarse_mesh(const dealii::Triangulation<dim>                  &serial,
                              dealii::parallel::distributed::Triangulation<dim> &mesh);

  /// A quarter of the plane around a circular opening of radius `a`, out to
  /// radius `outer` (plane strain, symmetry about x = 0 and y = 0), on
  /// polar cells graded geometrically in radius (square-ish cells):
  /// `n_radial` x `n_hoop` coarse cells. Boundary ids: 0 the opening,
  /// 1 the outer arc, 2 the x axis (y = 0), 3 the y axis (x = 0). The arcs
  /// follow a polar manifold, also under refinement.
  void quarter_opening(dealii::parallel::distributed::Triangulation<2> &mesh, double a, double outer,
                       unsigned int n_radial, unsigned int n_hoop);

  /// A slope of height `height` and run `run` (toe at the origin, crest at
  /// (run, height)) with `crest` of level ground behind the crest and a
  /// foundation layer of depth `foundation` under it all (0: the base at the
  /// toe) and `toe` of level ground in front of the toe. Structured cells,
  /// about `cell` in size. Boundary ids: 0 the left side, 1 the right side,
  /// 2 the base, 3 the ground surface (level ground, face and crest).
  void slope(dealii::parallel::distributed::Triangulation<2> &mesh, double height, double run, double crest,
             double foundation, double toe, double cell);

  /// Half of a plane-strain ground with a level surface (y = 0) and a
  /// circular tunnel of radius `a` whose centre lies at depth `depth` on the
  /// symmetry line x = 0; the model reaches x = `width` and y = -`bottom`.
  /// Around the tunnel an O-grid block of half side b = a + min(a, (depth -
  /// a) / 2): `n_hoop` cells (a multiple of 4) around the half circle, cells
  /// graded from circle to square; outside it rectangles growing by `growth`
  /// per cell to the sides. With `interior` the tunnel's cells are meshed too
  /// (material id 1, for excavation by removing cells); otherwise the
  /// opening is a boundary. Boundary ids: 0 x = 0, 1 x = width, 2 the base,
  /// 3 the ground surface, 4 the opening (without the interior). Cell edges
  /// are straight (the opening is a polygon of `n_hoop` sides).
  void shallow_opening(dealii::parallel::distributed::Triangulation<2> &mesh, double a, double depth,
                       double width, double bottom, unsigned int n_hoop, bool interior, double growth = 1.15);

  /// Layered level ground from x = -`half_width` to `half_width`, with
  /// `layers` thicknesses from the surface down (material ids 0, 1, ... from
  /// the top), and optionally a symmetric embankment on it (material id =
  /// number of layers): `height` over the ground, `crest` wide at the top,
  /// faces running `run` horizontally each. Structured cells about `cell`
  /// in size; every layer boundary is a row of vertices. Boundary ids: 0 the
  /// left side, 1 the right side, 2 the base, 3 the surface (ground and
  /// embankment). With half_width = cell / 2 and no embankment: a column.
  void layered_ground(dealii::parallel::distributed::Triangulation<2> &mesh, double half_width,
                      const std::vector<double> &layers, double cell, double height = 0, double crest = 0,
                      double run = 0);

  /// A box [0, size] subdivided into `cells` per direction. Boundary ids:
  /// 0 x = 0, 1 x = size_x, 2 y = 0, 3 y = size_y (, 4 z = 0, 5 z = size_z).
  /// With `distortion` > 0 the interior vertices are moved at random by up to
  /// that fraction of the local cell size (seeded: the same mesh every run).
  template <int dim>
  void box(dealii::parallel::distributed::Triangulation<dim> &mesh, const dealii::Point<dim> &size,
           const std::vector<unsigned int> &cells, double distortion = 0);

  /// A mesh from a Gmsh .msh file: physical tags of lines/surfaces become
  /// boundary ids, of the cells material ids. Throws with the file name.
  template <int dim>
  void read_gmsh(dealii::parallel::distributed::Triangulation<dim> &mesh, const std::string &file);
} // namespace fem
