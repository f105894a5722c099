#include <fem/meshes.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>

namespace fem
{
  using namespace dealii;

  template <int dim>
  void distribute_coarse_mesh(const Triangulation<dim>                  &serial,
                              parallel::distributed::Triangulation<dim> &mesh)
  {
    mesh.clear();
    mesh.copy_triangulation(serial);
  }

  namespace
  {
    /// Offsets 0 < x_1 < ... < x_n = length of cells starting at `first` and
    /// growing by `growth` each, scaled to end exactly at `length`.
    std::vector<double> graded_offsets(double first, double length, double growth)
    {
      std::vector<double> sizes;
      double              total = 0, h = first;
      while (total < length * (1 - 1e-9))
        {
          sizes.push_back(h);
          total += h;
          h *= growth;
        }
      // The last cell is shortened (or merged where it would be a sliver).
      if (sizes.size() > 1 && total - length > 0.5 * sizes.back())
        {
          total -= sizes.back();
          sizes.pop_back();
        }
      std::vector<double> offsets;
      double              x = 0;
      for (const double s : sizes)
        offsets.push_back(x += s * length / total);
      if (!offsets.empty())
        offsets.back() = length;
      return offsets;
    }

    /// A serial mesh from vertices and cells (deal.II vertex order), checking
    /// that every cell has a positive area.
    void create_checked(Triangulation<2> &serial, const std::vector<Point<2>> &vertices,
                        const std::vector<CellData<2>> &cells, const char *who)
    {
      for (const auto &c : cells)
        {
          const Point<2> &p0 = vertices[c.vertices[0]], &p1 = vertices[c.vertices[1]],
                         &p2 = vertices[c.vertices[2]], &p3 = vertices[c.vertices[3]];
          // Shoelace over the cycle 0 1 3 2.
          const double area = 0.5 * ((p0[0] * p1[1] - p1[0] * p0[1]) + (p1[0] * p3[1] - p3[0] * p1[1]) +
                                     (p3[0] * p2[1] - p2[0] * p3[1]) + (p2[0] * p0[1] - p0[0] * p2[1]));
          if (!(area > 0))
            throw std::logic_error(std::string(who) +
                                   ": a cell would be inverted; the geometry is too tight");
        }
      serial.create_triangulation(vertices, cells, SubCellData());
    }

    /// Boundary ids of a serial mesh from the centres of its boundary faces.
    void set_boundary_ids(Triangulation<2>                                          &serial,
                          const std::function<types::boundary_id(const Point<2> &)> &id)
    {
      for (auto &c : serial.active_cell_iterators())
        for (const unsigned int f : c->face_indices())
          if (c->face(f)->at_boundary())
            c->face(f)->set_boundary_id(id(c->face(f)->center()));
    }
  } // namespace

  void quarter_opening(parallel::distributed::Triangulation<2> &mesh, double a, double outer,
                       unsigned int n_radial, unsigned int n_hoop)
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
      throw std::invalid_argument(
          "slope: height, crest and cell size must be > 0, run, foundation and toe >= 0");
    if (foundation == 0 && toe > 0)
      throw std::invalid_argument(
          "slope: level ground in front of the toe needs a foundation layer under it");
    const double right = run + crest;
    const auto   count = [cell](double length) {
      return std::max(1u, unsigned(std::ceil(length / cell - 1e-9)));
    };
    const unsigned int nx = count(right), nt = toe > 0 ? count(toe) : 0, ny = count(height),
                       nf = foundation > 0 ? count(foundation) : 0;
    // Columns of vertices: nt + nx + 1 in the foundation, nx + 1 above it.
    std::vector<Point<2>>                  vertices;
    std::vector<CellData<2>>               cells;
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
        add(foundation_index[j][i], foundation_index[j][i + 1], foundation_index[j + 1][i],
            foundation_index[j + 1][i + 1]);
    for (unsigned int j = 0; j < ny; ++j)
      for (unsigned int i = 0; i < nx; ++i)
        add(slope_index[j][i], slope_index[j][i + 1], slope_index[j + 1][i], slope_index[j + 1][i + 1]);

    Triangulation<2> serial;
    serial.create_triangulation(vertices, cells, SubCellData());
    const double tol = 1e-9 * (right + toe + height + foundation);
    set_boundary_ids(serial, [&](const Point<2> &m) -> types::boundary_id {
      if (std::abs(m[0] - right) < tol)
        return 1;
      if (std::abs(m[1] + foundation) < tol)
        return 2;
      if (toe > 0 && std::abs(m[0] + toe) < tol)
        return 0;
      return 3;
    });
    distribute_coarse_mesh(serial, mesh);
  }

  void shallow_opening(parallel::distributed::Triangulation<2> &mesh, double a, double depth, double width,
                       double bottom, unsigned int n_hoop, bool interior, double growth)
  {
    if (!(a > 0) || !(depth > a))
      throw std::invalid_argument(
          "shallow_opening: needs a radius > 0 and the centre deeper than the radius");
    if (n_hoop < 4 || n_hoop % 4 != 0)
      throw std::invalid_argument(
          "shallow_opening: the cells around the half circle must be a multiple of 4");
    if (!(growth >= 1))
      throw std::invalid_argument("shallow_opening: cell growth must be at least 1");
    const double b = a + std::min(a, 0.5 * (depth - a)); // half side of the block
    if (!(width > b) || !(bottom > depth + b))
      throw std::invalid_argument(
          "shallow_opening: the model must reach beyond the block around the opening (" + std::to_string(b) +
          " m from the centre)");
    const unsigned int K  = n_hoop / 4; // levels inside the circle
    const unsigned int M  = std::max(1u, unsigned(std::lround((b - a) / (M_PI * a / n_hoop))));
    const unsigned int N  = K + M; // cells per half side of the block
    const double       h0 = b / N;
    const double       yc = -depth;

    // Grid lines of the rectangles outside the block.
    std::vector<double> X, Y;
    for (unsigned int i = 0; i <= N; ++i)
      X.push_back(b * double(i) / N);
    for (const double d : graded_offsets(h0, width - b, growth))
      X.push_back(b + d);
    const std::vector<double> below = graded_offsets(h0, bottom - depth - b, growth);
    for (auto it = below.rbegin(); it != below.rend(); ++it)
      Y.push_back(yc - b - *it);
    Y.front()                  = -bottom;  // the deepest row first, up to the block's bottom edge
    const unsigned int j_block = Y.size(); // row of the block's bottom edge
    for (unsigned int j = 0; j <= 2 * N; ++j)
      Y.push_back(yc - b + b * double(j) / N);
    for (const double d : graded_offsets(h0, depth - b, growth))
      Y.push_back(yc + b + d);
    Y.back() = 0;

    const unsigned int nx = X.size(), ny = Y.size();
    auto               block_point = [&](int i, int j) {
      // O-grid: level k = max(|i|, |j|); direction d on the unit square.
      const int k = std::max(std::abs(i), std::abs(j));
      if (k == 0)
        return Point<2>(0, yc);
      const double dx = double(i) / k, dy = double(j) / k, dn = std::hypot(dx, dy);
      double       px, py;
      if (k <= int(K))
        {
          const double rho = double(k) / K, w = rho, inner = 0.7 * a;
          px = rho * ((1 - w) * inner * dx + w * a * dx / dn);
          py = rho * ((1 - w) * inner * dy + w * a * dy / dn);
        }
      else
        {
          const double s = double(k - K) / M;
          px             = (1 - s) * a * dx / dn + s * b * dx;
          py             = (1 - s) * a * dy / dn + s * b * dy;
        }
      return Point<2>(px, yc + py);
    };
    std::vector<Point<2>>     vertices;
    std::vector<unsigned int> index(nx * ny, numbers::invalid_unsigned_int);
    auto id            = [&](unsigned int I, unsigned int J) -> unsigned int            &{ return index[J * nx + I]; };
    auto inside_circle = [&](unsigned int I, unsigned int J) { // the cell (I, J) lies in the tunnel
      if (I >= N || J < j_block || J >= j_block + 2 * N)
        return false;
      const int i1 = int(I) + 1, j0 = int(J - j_block) - int(N), j1 = j0 + 1;
      return std::max({i1, std::abs(j0), std::abs(j1)}) <= int(K);
    };
    std::vector<CellData<2>> cells;
    for (unsigned int J = 0; J + 1 < ny; ++J)
      for (unsigned int I = 0; I + 1 < nx; ++I)
        {
          const bool tunnel = inside_circle(I, J);
          if (tunnel && !interior)
            continue;
          CellData<2>  c;
          unsigned int corner = 0;
          for (unsigned int dj = 0; dj < 2; ++dj)
            for (unsigned int di = 0; di < 2; ++di)
              {
                const unsigned int vi = I + di, vj = J + dj;
                if (id(vi, vj) == numbers::invalid_unsigned_int)
                  {
                    id(vi, vj)   = vertices.size();
                    const int  i = int(vi), j = int(vj) - int(j_block) - int(N);
                    const bool in_block = vi < N && vj > j_block && vj < j_block + 2 * N;
                    vertices.push_back(in_block ? block_point(i, j) : Point<2>(X[vi], Y[vj]));
                  }
                c.vertices[corner++] = id(vi, vj);
              }
          c.material_id = tunnel ? 1 : 0;
          cells.push_back(c);
        }
    Triangulation<2> serial;
    create_checked(serial, vertices, cells, "shallow_opening");
    const double tol = 1e-9 * (width + bottom);
    set_boundary_ids(serial, [&](const Point<2> &m) -> types::boundary_id {
      if (std::abs(m[0]) < tol)
        return 0;
      if (std::abs(m[0] - width) < tol)
        return 1;
      if (std::abs(m[1] + bottom) < tol)
        return 2;
      return std::abs(m[1]) < tol ? 3 : 4;
    });
    distribute_coarse_mesh(serial, mesh);
  }

  void layered_ground(parallel::distributed::Triangulation<2> &mesh, double half_width,
                      const std::vector<double> &layers, double cell, double height, double crest, double run)
  {
    if (layers.empty() || !(half_width > 0) || !(cell > 0))
      throw std::invalid_argument("layered_ground: needs at least one layer, a width and a cell size > 0");
    for (const double t : layers)
      if (!(t > 0))
        throw std::invalid_argument("layered_ground: every layer needs a thickness > 0");
    const bool   embankment = height > 0;
    const double base       = crest / 2 + run; // half width of the embankment's base
    if (embankment && (!(crest > 0) || !(run >= 0) || !(base < half_width)))
      throw std::invalid_argument(
          "layered_ground: the embankment needs a crest > 0 and must fit on the ground");
    const auto count = [cell](double length) {
      return std::max(1u, unsigned(std::ceil(length / cell - 1e-9)));
    };
    // Columns of vertices: the footprint [-base, base] is a segment of its own.
    std::vector<double> X;
    auto                segment = [&](double from, double to) {
      const unsigned int n = count(to - from);
      for (unsigned int i = X.empty() ? 0 : 1; i <= n; ++i)
        X.push_back(from + (to - from) * double(i) / n);
    };
    unsigned int foot_begin = 0, foot_end = 0; // vertex columns of the footprint
    if (embankment)
      {
        segment(-half_width, -base);
        foot_begin = X.size() - 1;
        segment(-base, base);
        foot_end = X.size() - 1;
        segment(base, half_width);
      }
    else
      segment(-half_width, half_width);
    // Rows of the foundation from the base up, with each layer's boundary.
    std::vector<double>       Y;
    std::vector<unsigned int> layer_of_row; // layer of the cells above row j
    double                    depth = 0;
    for (const double t : layers)
      depth += t;
    Y.push_back(-depth);
    double top = -depth;
    for (std::size_t l = layers.size(); l-- > 0;)
      {
        const unsigned int n = count(layers[l]);
        for (unsigned int j = 1; j <= n; ++j)
          {
            Y.push_back(top + layers[l] * double(j) / n);
            layer_of_row.push_back(unsigned(l));
          }
        top += layers[l];
      }
    Y.back() = 0;
    std::vector<Point<2>>                  vertices;
    std::vector<std::vector<unsigned int>> rows;
    for (const double y : Y)
      {
        rows.emplace_back();
        for (const double x : X)
          {
            rows.back().push_back(vertices.size());
            vertices.emplace_back(x, y);
          }
      }
    std::vector<CellData<2>> cells;
    auto                     add = [&](unsigned int v0, unsigned int v1, unsigned int v2, unsigned int v3,
                   unsigned int material) {
      CellData<2> c;
      c.vertices    = {v0, v1, v2, v3};
      c.material_id = material;
      cells.push_back(c);
    };
    for (std::size_t j = 0; j + 1 < rows.size(); ++j)
      for (std::size_t i = 0; i + 1 < X.size(); ++i)
        add(rows[j][i], rows[j][i + 1], rows[j + 1][i], rows[j + 1][i + 1], layer_of_row[j]);
    if (embankment)
      {
        const unsigned int        nh = count(height), nb = foot_end - foot_begin;
        std::vector<unsigned int> below(rows.back().begin() + foot_begin, rows.back().begin() + foot_end + 1);
        for (unsigned int j = 1; j <= nh; ++j)
          {
            const double              y = height * double(j) / nh, half = base - run * y / height;
            std::vector<unsigned int> row;
            for (unsigned int i = 0; i <= nb; ++i)
              {
                row.push_back(vertices.size());
                vertices.emplace_back(-half + 2 * half * double(i) / nb, y);
              }
            for (unsigned int i = 0; i < nb; ++i)
              add(below[i], below[i + 1], row[i], row[i + 1], unsigned(layers.size()));
            below = row;
          }
      }
    Triangulation<2> serial;
    create_checked(serial, vertices, cells, "layered_ground");
    const double tol = 1e-9 * (half_width + depth);
    set_boundary_ids(serial, [&](const Point<2> &m) -> types::boundary_id {
      if (std::abs(m[0] + half_width) < tol)
        return 0;
      if (std::abs(m[0] - half_width) < tol)
        return 1;
      return std::abs(m[1] + depth) < tol ? 2 : 3;
    });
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
        throw std::invalid_argument("mesh file '" + file +
                                    "' is not a Gmsh mesh of quadrilaterals/hexahedra: " + e.what());
      }
    distribute_coarse_mesh(serial, mesh);
  }

  template void distribute_coarse_mesh(const Triangulation<2> &, parallel::distributed::Triangulation<2> &);
  template void distribute_coarse_mesh(const Triangulation<3> &, parallel::distributed::Triangulation<3> &);
  template void box(parallel::distributed::Triangulation<2> &, const Point<2> &,
                    const std::vector<unsigned int> &, double);
  template void box(parallel::distributed::Triangulation<3> &, const Point<3> &,
                    const std::vector<unsigned int> &, double);
  template void read_gmsh(parallel::distributed::Triangulation<2> &, const std::string &);
  template void read_gmsh(parallel::distributed::Triangulation<3> &, const std::string &);
} // namespace fem
