#include <dem/io/atomic_file.h>
#include <dem/io/snapshot_writer.h>

#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace dem::io
{
  namespace
  {
    [[noreturn]] void fail(const std::string &what, const std::string &path)
    {
      throw std::runtime_error("demfem io: " + what + " failed for '" + path + "'");
    }

    /// Throw if an HDF5 call returned a negative status.
    void check(const herr_t status, const std::string &what, const std::string &path)
    {
      if (status < 0)
        fail(what, path);
    }

    /// Owns an HDF5 identifier and closes it with the matching H5?close.
    class H5Handle
    {
    public:
      using Closer = herr_t (*)(hid_t);

      /// Take ownership of `id`; throw naming `what` and `path` if it is invalid.
      H5Handle(const hid_t handle, const Closer close_function, const std::string &what,
               const std::string &path)
          : id(handle), closer(close_function)
      {
        if (id < 0)
          fail(what, path);
      }

      H5Handle(const H5Handle &)            = delete;
      H5Handle &operator=(const H5Handle &) = delete;

      H5Handle(H5Handle &&other) noexcept : id(other.id), closer(other.closer) { other.id = H5I_INVALID_HID; }

      ~H5Handle()
      {
        if (id >= 0)
          (void)closer(id);
      }

      hid_t get() const { return id; }

      /// Close now and report a failure (a file close is where data is flushed).
      void close(const std::string &what, const std::string &path)
      {
        const herr_t status = closer(id);
        id                  = H5I_INVALID_HID;
        check(status, what, path);
      }

    private:
      hid_t  id;
      Closer closer;
    };

    /// Write an array of `dims` elements of `mem_type` as dataset `name`.
    void write_dataset(const hid_t file, const std::string &name, const hid_t mem_type, const hid_t file_type,
                       const std::vector<hsize_t> &dims, const void *data, const std::string &path)
    {
      const std::string what = "writing dataset '" + name + "'";
      H5Handle          space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
                              what + " (H5Screate_simple)", path);
      H5Handle          set(H5Dcreate2(file, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                                       H5P_DEFAULT),
                            H5Dclose, what + " (H5Dcreate2)", path);
      hsize_t           n = 1;
      for (const auto d : dims)
        n *= d;
      if (n > 0)
        check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what + " (H5Dwrite)", path);
      set.close(what + " (H5Dclose)", path);
      space.close(what + " (H5Sclose)", path);
    }

    /// Write a scalar attribute `name` on the object `owner`.
    void write_attribute(const hid_t owner, const std::string &name, const hid_t mem_type,
                         const hid_t file_type, const void *value, const std::string &path)
    {
      const std::string what = "writing attribute '" + name + "'";
      H5Handle          space(H5Screate(H5S_SCALAR), H5Sclose, what + " (H5Screate)", path);
      H5Handle attribute(H5Acreate2(owner, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                         H5Aclose, what + " (H5Acreate2)", path);
      check(H5Awrite(attribute.get(), mem_type, value), what + " (H5Awrite)", path);
      attribute.close(what + " (H5Aclose)", path);
      space.close(what + " (H5Sclose)", path);
    }

    /// Read the scalar attribute `name` of the object `owner`.
    void read_attribute(const hid_t owner, const std::string &name, const hid_t mem_type, void *value,
                        const std::string &path)
    {
      const std::string what   = "reading attribute '" + name + "'";
      const htri_t      exists = H5Aexists(owner, name.c_str());
      check(exists, what + " (H5Aexists)", path);
      if (exists == 0)
        fail(what + " (no such attribute)", path);
      H5Handle attribute(H5Aopen(owner, name.c_str(), H5P_DEFAULT), H5Aclose, what + " (H5Aopen)", path);
      H5Handle space(H5Aget_space(attribute.get()), H5Sclose, what + " (H5Aget_space)", path);
      const hssize_t n = H5Sget_simple_extent_npoints(space.get());
      if (n != 1)
        fail(what + " (not a scalar)", path);
      check(H5Aread(attribute.get(), mem_type, value), what + " (H5Aread)", path);
    }

    /// Open dataset `name` of `file` and check that it has exactly the extents
    /// `dims`.
    H5Handle open_dataset(const hid_t file, const std::string &name, const std::vector<hsize_t> &dims,
                          const std::string &path)
    {
      const std::string what   = "reading dataset '" + name + "'";
      const htri_t      exists = H5Lexists(file, name.c_str(), H5P_DEFAULT);
      check(exists, what + " (H5Lexists)", path);
      if (exists == 0)
        fail(what + " (no such dataset)", path);
      H5Handle  set(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose, what + " (H5Dopen2)", path);
      H5Handle  space(H5Dget_space(set.get()), H5Sclose, what + " (H5Dget_space)", path);
      const int rank = H5Sget_simple_extent_ndims(space.get());
      check(rank, what + " (H5Sget_simple_extent_ndims)", path);
      std::vector<hsize_t> actual(static_cast<std::size_t>(rank));
      if (rank > 0)
        check(H5Sget_simple_extent_dims(space.get(), actual.data(), nullptr),
              what + " (H5Sget_simple_extent_dims)", path);
      if (actual != dims)
        {
          std::ostringstream expected;
          for (std::size_t d = 0; d < dims.size(); ++d)
            expected << (d ? " x " : "") << dims[d];
          fail(what + " (shape differs from the expected " + expected.str() + ")", path);
        }
      return set;
    }

    /// Read the whole dataset `name` (of extents `dims`) as `mem_type` into `out`,
    /// which must hold the product of `dims` elements.
    void read_dataset(const hid_t file, const std::string &name, const hid_t mem_type,
                      const std::vector<hsize_t> &dims, void *out, const std::string &path)
    {
      H5Handle set = open_dataset(file, name, dims, path);
      hsize_t  n   = 1;
      for (const auto d : dims)
        n *= d;
      if (n > 0)
        check(H5Dread(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out),
              "reading dataset '" + name + "' (H5Dread)", path);
    }

    /// Pack vectors of `dim` (or spins of n_rotations) components into N x 3
    /// doubles: a 2D vector gets z = 0, a 2D spin becomes (0, 0, w).
    template <typename Array>
    std::vector<double> pack3(const Array &values)
    {
      std::vector<double> out(3 * values.size(), 0.0);
      for (std::size_t i = 0; i < values.size(); ++i)
        {
          const auto &v = values[i];
          if (v.size() == 1)
            out[3 * i + 2] = v[0];
          else
            for (Eigen::Index d = 0; d < v.size(); ++d)
              out[3 * i + static_cast<std::size_t>(d)] = v[d];
        }
      return out;
    }

    /// Inverse of pack3.
    template <typename Array>
    void unpack3(const std::vector<double> &in, Array &values)
    {
      for (std::size_t i = 0; i < values.size(); ++i)
        {
          auto &v = values[i];
          if (v.size() == 1)
            v[0] = in[3 * i + 2];
          else
            for (Eigen::Index d = 0; d < v.size(); ++d)
              v[d] = in[3 * i + static_cast<std::size_t>(d)];
        }
    }

    /// Escape the five XML special characters.
    std::string xml_escape(const std::string &s)
    {
      std::string out;
      out.reserve(s.size());
      for (const char c : s)
        switch (c)
          {
          case '&': out += "&amp;"; break;
          case '<': out += "&lt;"; break;
          case '>': out += "&gt;"; break;
          case '"': out += "&quot;"; break;
          case '\'': out += "&apos;"; break;
          default: out += c;
          }
      return out;
    }

    /// A double with 17 significant digits (reads back exactly).
    std::string exact(const double x)
    {
      char buffer[32];
      std::snprintf(buffer, sizeof(buffer), "%.17g", x);
      return buffer;
    }

    /// One HDF5 DataItem element.
    std::string data_item(const std::string &dimensions, const std::string &number_type, const int precision,
                          const std::string &file_name, const std::string &dataset, const std::string &indent)
    {
      return indent + "<DataItem Dimensions=\"" + dimensions + "\" NumberType=\"" + number_type +
             "\" Precision=\"" + std::to_string(precision) + "\" Format=\"HDF\">" + xml_escape(file_name) +
             ":/" + dataset + "</DataItem>\n";
    }

    /// Create `path` through a temporary file: `fill(file)` writes the datasets,
    /// then time and step attributes are added, the file is closed and renamed.
    /// On failure the temporary is removed and `path` is left as it was.
    template <typename Fill>
    void write_hdf5_atomically(const std::string &path, const double time, const std::uint64_t step,
                               Fill &&fill)
    {
      const std::string tmp = temporary_path_for(path);
      try
        {
          H5Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                        "creating HDF5 temporary '" + tmp + "' (H5Fcreate)", path);
          fill(file.get());
          write_attribute(file.get(), "time", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &time, path);
          write_attribute(file.get(), "step", H5T_NATIVE_UINT64, H5T_STD_U64LE, &step, path);
          file.close("closing HDF5 temporary '" + tmp + "' (H5Fclose)", path);
        }
      catch (...)
        {
          std::error_code ec;
          std::filesystem::remove(tmp, ec);
          throw;
        }
      commit_temporary(tmp, path);
    }
  } // namespace

  template <int dim>
  SnapshotWriter<dim>::SnapshotWriter(const std::string &output_directory, const std::string &file_basename)
      : directory(output_directory), basename(file_basename)
  {
    if (basename.empty() || basename.find_first_of("/:\\") != std::string::npos)
      throw std::invalid_argument("demfem io: SnapshotWriter basename '" + basename +
                                  "' must be a non-empty file name without '/', '\\' or ':'");
    std::error_code ec;
    std::filesystem::create_directories(directory.empty() ? "." : directory, ec);
    if (ec)
      throw std::runtime_error("demfem io: creating snapshot directory failed for '" + directory +
                               "': " + ec.message());
  }

  template <int dim>
  std::string SnapshotWriter<dim>::xdmf_path() const
  {
    return (std::filesystem::path(directory) / (basename + ".xdmf")).string();
  }

  template <int dim>
  std::string SnapshotWriter<dim>::snapshot_path(const std::size_t index) const
  {
    char number[32];
    std::snprintf(number, sizeof(number), "%06zu", index);
    return (std::filesystem::path(directory) / (basename + "_" + number + ".h5")).string();
  }

  template <int dim>
  void SnapshotWriter<dim>::write(const ParticleStore<dim> &p, const double time, const std::uint64_t step)
  {
    const std::size_t n = p.size();
    // A second snapshot at the same time replaces the first: a time series with
    // two grids at one time shows nothing at that time in ParaView.
    const bool        again = !entries.empty() && entries.back().time == time;
    const std::string path  = snapshot_path(entries.size() - (again ? 1 : 0));
    if (p.position.size() != n || p.velocity.size() != n || p.spin.size() != n || p.force.size() != n ||
        p.id.size() != n || p.material.size() != n)
      throw std::runtime_error("demfem io: writing snapshot failed for '" + path +
                               "': the particle arrays have different sizes");

    const std::vector<double>       position = pack3(p.position);
    const std::vector<double>       velocity = pack3(p.velocity);
    const std::vector<double>       spin     = pack3(p.spin);
    const std::vector<double>       force    = pack3(p.force);
    const std::vector<std::int32_t> material(p.material.begin(), p.material.end());
    std::vector<std::int64_t>       connectivity(n);
    for (std::size_t i = 0; i < n; ++i)
      connectivity[i] = static_cast<std::int64_t>(i);
    // The clump of each pebble (ParaView colours by it), -1 for a free particle.
    std::vector<std::int64_t> clump(n, -1);
    if (p.clump.size() == n)
      for (std::size_t i = 0; i < n; ++i)
        if (p.in_clump(i))
          clump[i] = static_cast<std::int64_t>(p.clump[i]);

    write_hdf5_atomically(path, time, step, [&](const hid_t f) {
      const hsize_t nn = n;
      write_dataset(f, "position", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {nn, 3}, position.data(), path);
      write_dataset(f, "radius", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {nn}, p.radius.data(), path);
      write_dataset(f, "velocity", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {nn, 3}, velocity.data(), path);
      write_dataset(f, "spin", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {nn, 3}, spin.data(), path);
      write_dataset(f, "force", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {nn, 3}, force.data(), path);
      write_dataset(f, "id", H5T_NATIVE_UINT64, H5T_STD_U64LE, {nn}, p.id.data(), path);
      write_dataset(f, "material", H5T_NATIVE_INT32, H5T_STD_I32LE, {nn}, material.data(), path);
      write_dataset(f, "connectivity", H5T_NATIVE_INT64, H5T_STD_I64LE, {nn}, connectivity.data(), path);
      write_dataset(f, "clump", H5T_NATIVE_INT64, H5T_STD_I64LE, {nn}, clump.data(), path);

      const std::int32_t dimension = dim;
      write_attribute(f, "dimension", H5T_NATIVE_INT32, H5T_STD_I32LE, &dimension, path);
    });

    if (again)
      entries.pop_back();
    entries.push_back({std::filesystem::path(path).filename().string(), time, step, n});
    write_file_atomically(xdmf_path(), xdmf_text());
  }

  template <int dim>
  std::string SnapshotWriter<dim>::xdmf_text() const
  {
    std::ostringstream x;
    x << "<?xml version=\"1.0\" ?>\n"
      << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"3.0\">\n"
      << "  <Domain>\n"
      << "    <Grid Name=\"" << xml_escape(basename)
      << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    const std::string in = "          ";
    for (const Entry &e : entries)
      {
        const std::string n    = std::to_string(e.n_particles);
        const std::string n3   = n + " 3";
        const std::string stem = std::filesystem::path(e.file_name).stem().string(); // without ".h5"
        x << "      <Grid Name=\"" << xml_escape(stem) << "\" GridType=\"Uniform\">\n"
          << "        <Time Value=\"" << exact(e.time) << "\"/>\n"
          << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
          << "\" NodesPerElement=\"1\">\n"
          << data_item(n, "Int", 8, e.file_name, "connectivity", in) << "        </Topology>\n"
          << "        <Geometry GeometryType=\"XYZ\">\n"
          << data_item(n3, "Float", 8, e.file_name, "position", in) << "        </Geometry>\n";
        struct Field
        {
          const char *name;
          const char *type;
          const char *number_type;
          int         precision;
          bool        vector;
        };
        static const Field fields[] = {{"radius", "Scalar", "Float", 8, false},
                                       {"velocity", "Vector", "Float", 8, true},
                                       {"spin", "Vector", "Float", 8, true},
                                       {"force", "Vector", "Float", 8, true},
                                       {"id", "Scalar", "Int", 8, false},
                                       {"material", "Scalar", "Int", 4, false},
                                       {"clump", "Scalar", "Int", 8, false}};
        for (const Field &f : fields)
          x << "        <Attribute Name=\"" << f.name << "\" AttributeType=\"" << f.type
            << "\" Center=\"Node\">\n"
            << data_item(f.vector ? n3 : n, f.number_type, f.precision, e.file_name, f.name, in)
            << "        </Attribute>\n";
        x << "      </Grid>\n";
      }
    x << "    </Grid>\n"
      << "  </Domain>\n"
      << "</Xdmf>\n";
    return x.str();
  }

  SnapshotHeader read_snapshot_header(const std::string &h5_path)
  {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(h5_path, ec))
      fail("opening snapshot (no such file)", h5_path);
    H5Handle       file(H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                        "opening snapshot (H5Fopen)", h5_path);
    SnapshotHeader header;
    std::int32_t   dimension = 0;
    read_attribute(file.get(), "time", H5T_NATIVE_DOUBLE, &header.time, h5_path);
    read_attribute(file.get(), "step", H5T_NATIVE_UINT64, &header.step, h5_path);
    read_attribute(file.get(), "dimension", H5T_NATIVE_INT32, &dimension, h5_path);
    header.dimension = dimension;

    const htri_t exists = H5Lexists(file.get(), "radius", H5P_DEFAULT);
    check(exists, "reading dataset 'radius' (H5Lexists)", h5_path);
    if (exists == 0)
      fail("reading dataset 'radius' (no such dataset)", h5_path);
    H5Handle set(H5Dopen2(file.get(), "radius", H5P_DEFAULT), H5Dclose, "reading dataset 'radius' (H5Dopen2)",
                 h5_path);
    H5Handle space(H5Dget_space(set.get()), H5Sclose, "reading dataset 'radius' (H5Dget_space)", h5_path);
    if (H5Sget_simple_extent_ndims(space.get()) != 1)
      fail("reading dataset 'radius' (not one-dimensional)", h5_path);
    hsize_t n = 0;
    check(H5Sget_simple_extent_dims(space.get(), &n, nullptr),
          "reading dataset 'radius' (H5Sget_simple_extent_dims)", h5_path);
    header.n_particles = static_cast<std::size_t>(n);
    return header;
  }

  template <int dim>
  void read_snapshot(const std::string &h5_path, ParticleStore<dim> &p)
  {
    const SnapshotHeader header = read_snapshot_header(h5_path);
    if (header.dimension != dim)
      fail("reading snapshot (its dimension " + std::to_string(header.dimension) + " differs from " +
               std::to_string(dim) + ")",
           h5_path);
    const std::size_t n  = header.n_particles;
    const hsize_t     nn = n;

    H5Handle    file(H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                     "opening snapshot (H5Fopen)", h5_path);
    const hid_t f = file.get();

    std::vector<double>        position(3 * n), velocity(3 * n), spin(3 * n), force(3 * n);
    std::vector<double>        radius(n);
    std::vector<std::uint64_t> id(n);
    std::vector<std::int32_t>  material(n);
    read_dataset(f, "position", H5T_NATIVE_DOUBLE, {nn, 3}, position.data(), h5_path);
    read_dataset(f, "radius", H5T_NATIVE_DOUBLE, {nn}, radius.data(), h5_path);
    read_dataset(f, "velocity", H5T_NATIVE_DOUBLE, {nn, 3}, velocity.data(), h5_path);
    read_dataset(f, "spin", H5T_NATIVE_DOUBLE, {nn, 3}, spin.data(), h5_path);
    read_dataset(f, "force", H5T_NATIVE_DOUBLE, {nn, 3}, force.data(), h5_path);
    read_dataset(f, "id", H5T_NATIVE_UINT64, {nn}, id.data(), h5_path);
    read_dataset(f, "material", H5T_NATIVE_INT32, {nn}, material.data(), h5_path);
    file.close("closing snapshot (H5Fclose)", h5_path);

    for (const auto m : material)
      if (m < 0 || m > std::numeric_limits<std::uint16_t>::max())
        fail("reading dataset 'material' (index " + std::to_string(m) + " outside 0..65535)", h5_path);

    using V = typename ParticleStore<dim>::VectorType;
    using R = typename ParticleStore<dim>::RotationType;
    p.position.assign(n, V::Zero());
    p.velocity.assign(n, V::Zero());
    p.spin.assign(n, R::Zero());
    p.force.assign(n, V::Zero());
    p.moment.assign(n, R::Zero());
    unpack3(position, p.position);
    unpack3(velocity, p.velocity);
    unpack3(spin, p.spin);
    unpack3(force, p.force);
    p.radius = std::move(radius);
    p.mass.assign(n, 0.0);
    p.inverse_mass.assign(n, 0.0);
    p.inertia.assign(n, 0.0);
    p.inverse_inertia.assign(n, 0.0);
    p.material.assign(material.begin(), material.end());
    p.fixity.assign(n, fixity::none);
    p.groups.assign(n, 0u);
    p.clump.assign(n, 0xffffffffu);
    p.id = std::move(id);
  }

  template <int dim>
  ContactSnapshotWriter<dim>::ContactSnapshotWriter(const std::string &output_directory,
                                                    const std::string &name)
      : directory(output_directory), basename(name)
  {
    if (basename.empty() || basename.find_first_of("/:\\") != std::string::npos)
      throw std::invalid_argument("demfem io: bad contact snapshot basename '" + basename + "'");
    std::filesystem::create_directories(directory.empty() ? "." : directory);
  }

  template <int dim>
  void ContactSnapshotWriter<dim>::write(const ContactChains<dim> &c, const double time,
                                         const std::uint64_t step)
  {
    const std::size_t m     = c.size();
    const bool        again = !entries.empty() && entries.back().time == time; // replaces
    char              number[16];
    std::snprintf(number, sizeof(number), "%06zu", entries.size() - (again ? 1 : 0));
    const std::string path = (std::filesystem::path(directory) / (basename + "_" + number + ".h5")).string();
    // Two points per contact; the line cells join points 2k and 2k+1.
    std::vector<Vector<dim>> points;
    points.reserve(2 * m);
    for (std::size_t k = 0; k < m; ++k)
      {
        points.push_back(c.from[k]);
        points.push_back(c.to[k]);
      }
    const std::vector<double> position = pack3(points);
    const std::vector<double> force    = pack3(c.force);
    std::vector<std::int64_t> connectivity(2 * m);
    for (std::size_t k = 0; k < 2 * m; ++k)
      connectivity[k] = static_cast<std::int64_t>(k);
    write_hdf5_atomically(path, time, step, [&](const hid_t f) {
      const hsize_t mm = m;
      write_dataset(f, "position", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {2 * mm, 3}, position.data(), path);
      write_dataset(f, "connectivity", H5T_NATIVE_INT64, H5T_STD_I64LE, {mm, 2}, connectivity.data(), path);
      write_dataset(f, "force", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {mm, 3}, force.data(), path);
      write_dataset(f, "normal force", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {mm}, c.normal_force.data(), path);
    });
    if (again)
      entries.pop_back();
    entries.push_back({std::filesystem::path(path).filename().string(), time, m});

    std::ostringstream x;
    x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"3.0\">\n  <Domain>\n    <Grid Name=\"" << xml_escape(basename)
      << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    const std::string in = "          ";
    for (const Entry &e : entries)
      {
        const std::string n = std::to_string(e.n_contacts);
        x << "      <Grid Name=\"" << xml_escape(std::filesystem::path(e.file_name).stem().string())
          << "\" GridType=\"Uniform\">\n"
          << "        <Time Value=\"" << exact(e.time) << "\"/>\n"
          << "        <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << n
          << "\" NodesPerElement=\"2\">\n"
          << data_item(n + " 2", "Int", 8, e.file_name, "connectivity", in)
          << "        </Topology>\n        <Geometry GeometryType=\"XYZ\">\n"
          << data_item(std::to_string(2 * e.n_contacts) + " 3", "Float", 8, e.file_name, "position", in)
          << "        </Geometry>\n"
          << "        <Attribute Name=\"force\" AttributeType=\"Vector\" Center=\"Cell\">\n"
          << data_item(n + " 3", "Float", 8, e.file_name, "force", in) << "        </Attribute>\n"
          << "        <Attribute Name=\"normal force\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
          << data_item(n, "Float", 8, e.file_name, "normal force", in)
          << "        </Attribute>\n      </Grid>\n";
      }
    x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
    write_file_atomically((std::filesystem::path(directory) / (basename + ".xdmf")).string(), x.str());
  }

  template class ContactSnapshotWriter<2>;
  template class ContactSnapshotWriter<3>;
  template class SnapshotWriter<2>;
  template class SnapshotWriter<3>;
  template void read_snapshot<2>(const std::string &, ParticleStore<2> &);
  template void read_snapshot<3>(const std::string &, ParticleStore<3> &);
} // namespace dem::io
