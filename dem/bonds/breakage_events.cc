#include <dem/bonds/breakage_events.h>
#include <dem/core/dimension.h>
#include <dem/io/atomic_file.h>

#include <Eigen/Geometry>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace dem
{
  const char *breakage_mode_name(const BreakageMode mode)
  {
    switch (mode)
      {
      case BreakageMode::tension: return "tension";
      case BreakageMode::shear: return "shear";
      default: return "none";
      }
  }

  const char *bond_kind_name(const BondKind kind)
  {
    return kind == BondKind::parallel ? "parallel" : "contact";
  }

  namespace io
  {
    template <int dim>
    void write_breakage_events(const std::string &path, const std::vector<BreakageEvent<dim>> &events)
    {
      std::ostringstream out;
      out << "# bond breakage events, one row per broken bond\n"
          << "# x" << (dim == 3 ? ", y, z" : ", y")
          << ": the bond's centre at breakage; mode: tension|shear; kind: parallel|contact;"
             " id_1, id_2: particle ids; bond: index in the bond list\n";
      out << "# n: the bond's axis (unit, from particle 1 to 2); radius: half the crack's width\n";
      out << "time [s],x [m],y [m]" << (dim == 3 ? ",z [m]" : "") << ",mode,kind,id_1,id_2,bond,"
          << (dim == 3 ? "n_x,n_y,n_z" : "n_x,n_y") << ",radius [m]\n";
      out << std::setprecision(17);
      for (const auto &e : events)
        {
          out << e.time;
          for (int d = 0; d < dim; ++d)
            out << ',' << e.position[d];
          out << ',' << breakage_mode_name(e.mode) << ',' << bond_kind_name(e.kind) << ',' << e.id_i << ','
              << e.id_j << ',' << e.bond;
          for (int d = 0; d < dim; ++d)
            out << ',' << e.normal[d];
          out << ',' << e.radius << '\n';
        }
      write_file_atomically(path, out.str());
    }

    template <int dim>
    void write_crack_glyphs(const std::string &path, const std::vector<BreakageEvent<dim>> &events)
    {
      constexpr int sides = 16; // of a 3D crack's polygon
      // The points of each glyph: across the axis n at distance `radius`.
      std::vector<Eigen::Vector3d> points;
      for (const auto &e : events)
        {
          Eigen::Vector3d c = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
          for (int d = 0; d < dim; ++d)
            {
              c[d] = e.position[d];
              n[d] = e.normal[d];
            }
          if constexpr (dim == 2)
            {
              const Eigen::Vector3d t(-n[1], n[0], 0);
              points.push_back(c - e.radius * t);
              points.push_back(c + e.radius * t);
            }
          else
            {
              // Two unit vectors across n: a the one of the coordinate axis
              // least along n, crossed with n, then b = n x a.
              Eigen::Index least = 0;
              n.cwiseAbs().minCoeff(&least);
              const Eigen::Vector3d a = n.cross(Eigen::Vector3d::Unit(least)).normalized();
              const Eigen::Vector3d b = n.cross(a);
              for (int k = 0; k < sides; ++k)
                {
                  const double phi = 2 * pi * k / sides;
                  points.push_back(c + e.radius * (std::cos(phi) * a + std::sin(phi) * b));
                }
            }
        }
      const std::size_t  per   = dim == 2 ? 2 : sides;
      const char        *cells = dim == 2 ? "Lines" : "Polys";
      std::ostringstream out;
      out << std::setprecision(17);
      out << "<?xml version=\"1.0\"?>\n"
          << "<!-- demfem crack glyphs: one " << (dim == 2 ? "segment" : "polygon")
          << " per broken bond, across the bond's axis -->\n"
          << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
          << "<PolyData>\n"
          << "<Piece NumberOfPoints=\"" << points.size() << "\" NumberOfVerts=\"0\" NumberOfLines=\""
          << (dim == 2 ? events.size() : 0) << "\" NumberOfStrips=\"0\" NumberOfPolys=\""
          << (dim == 3 ? events.size() : 0) << "\">\n"
          << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
      for (const auto &x : points)
        out << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
      out << "</DataArray>\n</Points>\n<" << cells << ">\n"
          << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
      for (std::size_t k = 0; k < points.size(); ++k)
        out << k << ((k + 1) % per == 0 ? '\n' : ' ');
      out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
      for (std::size_t k = 1; k <= events.size(); ++k)
        out << k * per << '\n';
      out << "</DataArray>\n</" << cells << ">\n<CellData Scalars=\"mode\">\n"
          << "<DataArray type=\"Int32\" Name=\"mode\" format=\"ascii\">\n";
      for (const auto &e : events)
        out << (e.mode == BreakageMode::tension ? 1 : e.mode == BreakageMode::shear ? 2 : 0) << '\n';
      out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"kind\" format=\"ascii\">\n";
      for (const auto &e : events)
        out << (e.kind == BondKind::parallel ? 0 : 1) << '\n';
      out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"time\" format=\"ascii\">\n";
      for (const auto &e : events)
        out << e.time << '\n';
      out << "</DataArray>\n</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
      write_file_atomically(path, out.str());
    }

    template <int dim>
    void write_crack_files(const std::string &dir, const std::vector<BreakageEvent<dim>> &events)
    {
      write_breakage_events(dir + "/cracks.csv", events);
      write_crack_glyphs(dir + "/cracks.vtp", events);
    }

    template void write_crack_files<2>(const std::string &, const std::vector<BreakageEvent<2>> &);
    template void write_crack_files<3>(const std::string &, const std::vector<BreakageEvent<3>> &);
    template void write_crack_glyphs<2>(const std::string &, const std::vector<BreakageEvent<2>> &);
    template void write_crack_glyphs<3>(const std::string &, const std::vector<BreakageEvent<3>> &);
    template void write_breakage_events<2>(const std::string &, const std::vector<BreakageEvent<2>> &);
    template void write_breakage_events<3>(const std::string &, const std::vector<BreakageEvent<3>> &);
  } // namespace io
} // namespace dem
