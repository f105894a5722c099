#include <fem/meshes.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>

namespace fem
{
  using namespace dealii;

  template <int dim>
  void distribute_coarse_mesh(const Triangulation<dim> &serial, parallel::distributed::Triangulation<dim> &mesh)
  {
    mesh.clear();
    mesh.copy_triangulation(serial);
  }

  void quarter_opening(parallel::distributed::Triangulation<2> &mesh, double a, double outer, unsigned int n_radial,
                       unsigned int n_hoop)
  {
    if (!(a > 0) || !(outer > a) || n_radial == 0 || n_hoop == 0)
      throw std::invalid_argument("quarter_opening: needs 0 < a < outer and at least one cell each way");
    // Cells in (xi, theta) in [0, 1] x [0, pi/2], mapped to r = a (outer/a)^xi.
    Triangulation<2> serial;
    GridGenerator::subdivided_hyper_rectangle(serial, {n_radial, n_hoop}, Point<2>(0, 0),
                                              Point<2>(1, M_PI / 2), true);
    // colorize: 0 xi = 0 (opening), 1 xi = 1 (outer), 2 theta = 0, 3 theta = pi/2
    // (it also numbers the cells' material ids, which are zones here).
    for (auto &cell : serial.active_cell_iterators())
      cell->set_material_id(0);
    GridTools::transform(
      [a, outer](const Point<2> &p) {
        const double r = a * std::pow(outer / a, p[0]);
        return Point<2>(r * std::cos(p[1]), r * std::sin(p[1]));
      },
      serial);
    // Exact values on the axes (cos(pi/2) is not zero in floating point).
    for (auto &cell : serial.active_cell_iterators())
      for (unsigned int v = 0; v < 4; ++v)
        {
          Point<2> &x = cell->vertex(v);
          if (std::abs(x[0]) < 1e-12 * outer)
            x[0] = 0;
          if (std::abs(x[1]) < 1e-12 * outer)
            x[1] = 0;
        }
    distribute_coarse_mesh(serial, mesh);
    mesh.set_all_manifold_ids(0);
    mesh.set_manifold(0, PolarManifold<2>(Point<2>()));
  }

  void slope(parallel::distributed::Triangulation<2> &mesh, double height, double run, double crest,
             double foundation, double toe, double cell)
  {
    if (!(height > 0) || !(run >= 0) || !(crest > 0) || !(foundation >= 0) || !(toe >= 0) || !(cell > 0))
      throw std::invalid_argument("slope: height, crest and cell size must be > 0, run, foundation and toe >= 0");
    if (foundation == 0 && toe > 0)
      throw std::invalid_argument("slope: level ground in front of the toe needs a foundation layer under it");
    const double       right = run + crest;
    const auto         count = [cell](double length) { return std::max(1u, unsigned(std::ceil(length / cell - 1e-9))); };
    const unsigned int nx = count(right), nt = toe > 0 ? count(toe) : 0, ny = count(height),
                       nf = foundation > 0 ? count(foundation) : 0;
    // Columns of vertices: nt + nx + 1 in the foundation, nx + 1 above it.
    std::vector<Point<2>>      vertices;
    std::vector<CellData<2>>   cells;
    std::vector<std::vector<unsigned int>> foundation_index(nf + 1), slope_index(ny + 1);
    for (unsigned int j = 0; j <= nf; ++j)
      {
        const double y = -foundation + foundation * double(j) / std::max(nf, 1u);
        for (unsigned int i = 0; i <= nt + nx; ++i)
          {
            const double x = i < nt ? -toe + toe * double(i) / nt : right * double(i - nt) / nx;
            foundation_index[j].push_back(vertices.size());
            vertices.emplace_back(x, y);
          }
      }
    for (unsigned int j = 0; j <= ny; ++j)
      {
        if (j == 0 && nf > 0)
          {
            // The foundation's top row, from the toe on.
            slope_index[0].assign(foundation_index[nf].begin() + nt, foundation_index[nf].end());
            continue;
          }
        const double y    = height * double(j) / ny;
        const double left = run * y / height;
        for (unsigned int i = 0; i <= nx; ++i)
          {
            slope_index[j].push_back(vertices.size());
            vertices.emplace_back(left + (right - left) * double(i) / nx, y);
          }
      }
    auto add = [&](unsigned int a, unsigned int b, unsigned int c, unsigned int d) {
      CellData<2> data;
      data.vertices    = {a, b, c, d};
      data.material_id = 0;
      cells.push_back(data);
    };
    for (unsigned int j = 0; j < nf; ++j)
      for (unsigned int i = 0; i < nt + nx; ++i)
        add(foundation_index[j][i], foundation_index[j][i + 1], foundation_index[j + 1][i], foundation_index[j + 1][i + 1]);
    for (unsigned int j = 0; j < ny; ++j)
      for (unsigned int i = 0; i < nx; ++i)
        add(slope_index[j][i], slope_index[j][i + 1], slope_index[j + 1][i], slope_index[j + 1][i + 1]);

    Triangulation<2> serial;
    serial.create_triangulation(vertices, cells, SubCellData());
    const double tol = 1e-9 * (right + toe + height + foundation);
    for (auto &c : serial.active_cell_iterators())
      for (const unsigned int f : c->face_indices())
        if (c->face(f)->at_boundary())
          {
            const Point<2> m = c->face(f)->center();
            types::boundary_id id = 3;
            if (std::abs(m[0] - right) < tol)
              id = 1;
            else if (std::abs(m[1] + foundation) < tol)
              id = 2;
            else if (toe > 0 && std::abs(m[0] + toe) < tol)
              id = 0;
            c->face(f)->set_boundary_id(id);
          }
    distribute_coarse_mesh(serial, mesh);
  }

  template <int dim>
  void box(parallel::distributed::Triangulation<dim> &mesh, const Point<dim> &size,
           const std::vector<unsigned int> &cells, double distortion)
  {
    if (cells.size() != dim)
      throw std::invalid_argument("box: one cell count per direction");
    Triangulation<dim> serial;
    GridGenerator::subdivided_hyper_rectangle(serial, cells, Point<dim>(), size, true);
    for (auto &cell : serial.active_cell_iterators())
      cell->set_material_id(0);
    if (distortion > 0)
      {
        // Move interior vertices by up to `distortion` of the smallest cell size.
        double h = std::numeric_limits<double>::max();
        for (unsigned int d = 0; d < dim; ++d)
          h = std::min(h, size[d] / cells[d]);
        std::mt19937_64                        random(20261213);
        std::uniform_real_distribution<double> shift(-distortion * h, distortion * h);
        std::vector<bool>                      on_boundary(serial.n_vertices(), false);
        for (const auto &cell : serial.active_cell_iterators())
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              for (unsigned int v = 0; v < cell->face(f)->n_vertices(); ++v)
                on_boundary[cell->face(f)->vertex_index(v)] = true;
        std::vector<bool> moved(serial.n_vertices(), false);
        for (const auto &cell : serial.active_cell_iterators())
          for (const unsigned int v : cell->vertex_indices())
            {
              const unsigned int k = cell->vertex_index(v);
              if (on_boundary[k] || moved[k])
                continue;
              for (unsigned int d = 0; d < dim; ++d)
                cell->vertex(v)[d] += shift(random);
              moved[k] = true;
            }
      }
    distribute_coarse_mesh(serial, mesh);
  }

  template <int dim>
  void read_gmsh(parallel::distributed::Triangulation<dim> &mesh, const std::string &file)
  {
    std::ifstream in(file);
    if (!in)
      throw std::invalid_argument("mesh file '" + file + "' cannot be read");
    Triangulation<dim> serial;
    GridIn<dim>        grid_in;
    grid_in.attach_triangulation(serial);
    try
      {
        grid_in.read_msh(in);
      }
    catch (const std::exception &e)
      {
        throw std::invalid_argument("mesh file '" + file + "' is not a Gmsh mesh of quadrilaterals/hexahedra: " +
                                    e.what());
      }
    distribute_coarse_mesh(serial, mesh);
  }

  template void distribute_coarse_mesh(const Triangulation<2> &, parallel::distributed::Triangulation<2> &);
  template void distribute_coarse_mesh(const Triangulation<3> &, parallel::distributed::Triangulation<3> &);
  template void box(parallel::distributed::Triangulation<2> &, const Point<2> &, const std::vector<unsigned int> &,
                    double);
  template void box(parallel::distributed::Triangulation<3> &, const Point<3> &, const std::vector<unsigned int> &,
                    double);
  template void read_gmsh(parallel::distributed::Triangulation<2> &, const std::string &);
  template void read_gmsh(parallel::distributed::Triangulation<3> &, const std::string &);
} // namespace fem
