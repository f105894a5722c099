#include <dem/io/atomic_file.h>
#include <dem/io/particle_vtu.h>

#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace dem::io
{
  namespace
  {
    /// A point-data array of `components` per particle from `value(i, c)`.
    template <typename F>
    void data_array(std::ostringstream &s, const char *type, const char *name, const unsigned int components,
                    const std::size_t n, F value)
    {
      s << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\""
        << components << "\" format=\"ascii\">\n";
      for (std::size_t i = 0; i < n; ++i)
        {
          s << "         ";
          for (unsigned int c = 0; c < components; ++c)
            s << ' ' << value(i, c);
          s << '\n';
        }
      s << "        </DataArray>\n";
    }
  } // namespace

  template <int dim>
  void write_particle_vtu(const std::string &path, const ParticleStore<dim> &p,
                          const std::vector<Vector<dim>> &reference)
  {
    const std::size_t n = p.size();
    if (!reference.empty() && reference.size() != n)
      throw std::invalid_argument(path + ": " + std::to_string(reference.size()) +
                                  " reference positions for " + std::to_string(n) + " particles");
    const auto component = [](const Vector<dim> &v, const unsigned int c) { return c < dim ? v[c] : 0.0; };
    std::ostringstream s;
    s << std::setprecision(10);
    s << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
      << "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
    data_array(s, "Float64", "radius", 1, n, [&](std::size_t i, unsigned int) { return p.radius[i]; });
    data_array(s, "Float64", "velocity", 3, n,
               [&](std::size_t i, unsigned int c) { return component(p.velocity[i], c); });
    if (!reference.empty())
      data_array(s, "Float64", "displacement", 3, n, [&](std::size_t i, unsigned int c) {
        return component(p.position[i], c) - component(reference[i], c);
      });
    data_array(s, "Float64", "share", 1, n, [&](std::size_t i, unsigned int) { return p.share[i]; });
    data_array(s, "UInt64", "id", 1, n, [&](std::size_t i, unsigned int) { return p.id[i]; });
    data_array(s, "Int32", "material", 1, n, [&](std::size_t i, unsigned int) { return int(p.material[i]); });
    s << "      </PointData>\n      <Points>\n";
    data_array(s, "Float64", "position", 3, n,
               [&](std::size_t i, unsigned int c) { return component(p.position[i], c); });
    s << "      </Points>\n      <Cells>\n";
    data_array(s, "Int64", "connectivity", 1, n, [](std::size_t i, unsigned int) { return i; });
    data_array(s, "Int64", "offsets", 1, n, [](std::size_t i, unsigned int) { return i + 1; });
    data_array(s, "UInt8", "types", 1, n, [](std::size_t, unsigned int) { return 1; }); // VTK_VERTEX
    s << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    write_file_atomically(path, s.str());
  }

  template void write_particle_vtu<2>(const std::string &, const ParticleStore<2> &,
                                      const std::vector<Vector<2>> &);
  template void write_particle_vtu<3>(const std::string &, const ParticleStore<3> &,
                                      const std::vector<Vector<3>> &);
} // namespace dem::io
