// Tests of dem/io: atomic files, HDF5/XDMF snapshots, CSV histories.
#include <dem/io/atomic_file.h>
#include <dem/io/history_writer.h>
#include <dem/io/particle_vtu.h>
#include <dem/io/snapshot_writer.h>

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
  namespace fs = std::filesystem;
  using namespace dem;

  /// A fresh, empty directory under the system temporary directory, removed at
  /// the end of the test.
  class IoTest : public ::testing::Test
  {
  protected:
    void SetUp() override
    {
      const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
      dir = fs::temp_directory_path() / ("demfem_io_test_" + std::to_string(::getpid()) + "_" + info->name());
      fs::remove_all(dir);
      fs::create_directories(dir);
    }

    void TearDown() override
    {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }

    /// Path of `name` in the test directory.
    std::string at(const std::string &name) const { return (dir / name).string(); }

    /// Names of the files in the test directory that contain ".tmp".
    std::vector<std::string> temporaries() const
    {
      std::vector<std::string> out;
      for (const auto &entry : fs::recursive_directory_iterator(dir))
        if (entry.path().filename().string().find(".tmp") != std::string::npos)
          out.push_back(entry.path().string());
      return out;
    }

    fs::path dir;
  };

  std::string read_text(const std::string &path)
  {
    std::ifstream     in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::vector<std::string> read_lines(const std::string &path)
  {
    std::ifstream            in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);)
      lines.push_back(line);
    return lines;
  }

  std::vector<std::string> split(const std::string &s, const char separator)
  {
    std::vector<std::string> out;
    std::string              cell;
    std::istringstream       in(s);
    while (std::getline(in, cell, separator))
      out.push_back(cell);
    return out;
  }

  std::size_t count(const std::string &haystack, const std::string &needle)
  {
    std::size_t n = 0;
    for (auto pos = haystack.find(needle); pos != std::string::npos;
         pos      = haystack.find(needle, pos + needle.size()))
      ++n;
    return n;
  }

  /// Read a dataset of doubles straight from a file (no dem::io code involved).
  std::vector<double> raw_doubles(const std::string &path, const std::string &name)
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    EXPECT_GE(file, 0);
    const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    EXPECT_GE(set, 0);
    const hid_t         space = H5Dget_space(set);
    const hssize_t      n     = H5Sget_simple_extent_npoints(space);
    std::vector<double> out(static_cast<std::size_t>(n));
    if (n > 0)
      {
        EXPECT_GE(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), 0);
      }
    H5Sclose(space);
    H5Dclose(set);
    H5Fclose(file);
    return out;
  }

  /// A few 2D particles with awkward values in every field.
  ParticleStore<2> make_store_2d()
  {
    ParticleStore<2> p;
    p.add(Vector<2>(0.1, -1.0 / 3.0), 1e-3, 2500.0, 0, 0);
    p.add(Vector<2>(1e-300, 7.25), 2.5e-4, 2500.0, 3, 42);
    p.add(Vector<2>(-123.456, 1e12), 0.1, 7800.0, 65535, (std::uint64_t(1) << 62) + 7);
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const double s = double(i) + 1.0 / 7.0;
        p.velocity[i]  = Vector<2>(s, -2.0 * s);
        p.spin[i]      = Rotation<2>(-s * 1e3);
        p.force[i]     = Vector<2>(3.0 * s, 1e-200 * s);
      }
    return p;
  }

  /// A few 3D particles with awkward values in every field.
  ParticleStore<3> make_store_3d()
  {
    ParticleStore<3> p;
    p.add(Vector<3>(0.1, 0.2, 0.3), 1e-3, 2500.0, 1, 5);
    p.add(Vector<3>(-1e-310, 1.0 / 3.0, 9e99), 3e-3, 2500.0, 2, 6);
    p.add(Vector<3>(4.0, -5.0, 6.0), 5e-2, 1000.0, 0, std::numeric_limits<std::uint64_t>::max() / 2);
    p.add(Vector<3>(0.0, 0.0, -0.0), 2e-2, 1000.0, 7, 1);
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const double s = double(i) + 1.0 / 11.0;
        p.velocity[i]  = Vector<3>(s, -s, 0.5 * s);
        p.spin[i]      = Rotation<3>(s * 10.0, -s / 3.0, s * 1e-8);
        p.force[i]     = Vector<3>(1.0 / s, 2.0 / s, -3.0 / s);
      }
    return p;
  }

  template <int dim>
  void expect_same_particles(const ParticleStore<dim> &a, const ParticleStore<dim> &b)
  {
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(b.position.size(), b.size());
    ASSERT_EQ(b.velocity.size(), b.size());
    ASSERT_EQ(b.spin.size(), b.size());
    ASSERT_EQ(b.force.size(), b.size());
    ASSERT_EQ(b.moment.size(), b.size());
    ASSERT_EQ(b.mass.size(), b.size());
    ASSERT_EQ(b.fixity.size(), b.size());
    ASSERT_EQ(b.groups.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
      {
        for (int d = 0; d < dim; ++d)
          {
            EXPECT_EQ(a.position[i][d], b.position[i][d]) << "particle " << i;
            EXPECT_EQ(a.velocity[i][d], b.velocity[i][d]) << "particle " << i;
            EXPECT_EQ(a.force[i][d], b.force[i][d]) << "particle " << i;
          }
        for (int r = 0; r < n_rotations<dim>; ++r)
          EXPECT_EQ(a.spin[i][r], b.spin[i][r]) << "particle " << i;
        EXPECT_EQ(a.radius[i], b.radius[i]);
        EXPECT_EQ(a.id[i], b.id[i]);
        EXPECT_EQ(a.material[i], b.material[i]);
        EXPECT_EQ(b.mass[i], 0.0);
        EXPECT_EQ(b.inertia[i], 0.0);
      }
  }

  // ---------------------------------------------------------------- atomic_file

  TEST_F(IoTest, AtomicWriteReplacesExistingContentCompletely)
  {
    const std::string path = at("sub/dir/file.txt"); // parents do not exist yet
    io::write_file_atomically(path, std::string(10000, 'x') + "\nold tail\n");
    ASSERT_TRUE(fs::exists(path));
    io::write_file_atomically(path, "new");
    EXPECT_EQ(read_text(path), "new");
    EXPECT_EQ(fs::file_size(path), 3u);
    io::write_file_atomically(path, "");
    EXPECT_EQ(fs::file_size(path), 0u);
    EXPECT_TRUE(temporaries().empty());
  }

  TEST_F(IoTest, TemporaryPathAndCommit)
  {
    const std::string path = at("target.bin");
    const std::string tmp  = io::temporary_path_for(path);
    EXPECT_EQ(tmp.rfind(path + ".tmp.", 0), 0u) << tmp;
    EXPECT_EQ(fs::path(tmp).parent_path(), fs::path(path).parent_path());

    std::ofstream(tmp) << "payload";
    io::commit_temporary(tmp, path);
    EXPECT_FALSE(fs::exists(tmp));
    EXPECT_EQ(read_text(path), "payload");

    // Committing a temporary that does not exist fails and names the target.
    try
      {
        io::commit_temporary(at("missing.tmp"), at("never.bin"));
        FAIL() << "commit_temporary of a missing file did not throw";
      }
    catch (const std::runtime_error &e)
      {
        EXPECT_NE(std::string(e.what()).find("never.bin"), std::string::npos) << e.what();
      }
  }

  TEST_F(IoTest, AtomicWriteIntoUnwritablePlaceThrows)
  {
    // A regular file where a parent directory should be.
    io::write_file_atomically(at("plain"), "x");
    EXPECT_THROW(io::write_file_atomically(at("plain/child.txt"), "y"), std::runtime_error);
    EXPECT_EQ(read_text(at("plain")), "x");
  }

  // ----------------------------------------------------------- snapshot_writer

  TEST_F(IoTest, SnapshotRoundTrip2D)
  {
    const ParticleStore<2> original = make_store_2d();
    io::SnapshotWriter<2>  writer(at("out2d"));
    writer.write(original, 0.125, 17);
    EXPECT_EQ(writer.n_snapshots(), 1u);

    const std::string h5 = at("out2d/particles_000000.h5");
    ASSERT_TRUE(fs::exists(h5));
    EXPECT_EQ(writer.snapshot_path(0), h5);

    ParticleStore<2> back;
    back.add(Vector<2>(9.0, 9.0), 1.0, 1.0, 1, 999); // must be replaced, not kept
    io::read_snapshot(h5, back);
    expect_same_particles(original, back);

    const io::SnapshotHeader header = io::read_snapshot_header(h5);
    EXPECT_EQ(header.time, 0.125);
    EXPECT_EQ(header.step, 17u);
    EXPECT_EQ(header.dimension, 2);
    EXPECT_EQ(header.n_particles, original.size());

    // In the file, 2D vectors get z = 0 and the spin is (0, 0, w).
    const std::vector<double> position = raw_doubles(h5, "position");
    const std::vector<double> spin     = raw_doubles(h5, "spin");
    ASSERT_EQ(position.size(), 3 * original.size());
    ASSERT_EQ(spin.size(), 3 * original.size());
    for (std::size_t i = 0; i < original.size(); ++i)
      {
        EXPECT_EQ(position[3 * i + 0], original.position[i][0]);
        EXPECT_EQ(position[3 * i + 1], original.position[i][1]);
        EXPECT_EQ(position[3 * i + 2], 0.0);
        EXPECT_EQ(spin[3 * i + 0], 0.0);
        EXPECT_EQ(spin[3 * i + 1], 0.0);
        EXPECT_EQ(spin[3 * i + 2], original.spin[i][0]);
      }
    EXPECT_TRUE(temporaries().empty());
  }

  TEST_F(IoTest, SnapshotRoundTrip3D)
  {
    ParticleStore<3>      p = make_store_3d();
    io::SnapshotWriter<3> writer(at("out3d"), "grains");
    writer.write(p, 0.0, 0);
    const ParticleStore<3> first = p;

    // Reorder and change the store, then write a second snapshot.
    p.permute({3, 1, 0, 2});
    for (auto &x : p.position)
      x *= 2.0;
    writer.write(p, 1e-3, 1000);
    EXPECT_EQ(writer.n_snapshots(), 2u);

    ParticleStore<3> back;
    io::read_snapshot(at("out3d/grains_000000.h5"), back);
    expect_same_particles(first, back);
    io::read_snapshot(at("out3d/grains_000001.h5"), back);
    expect_same_particles(p, back);

    const io::SnapshotHeader header = io::read_snapshot_header(at("out3d/grains_000001.h5"));
    EXPECT_EQ(header.time, 1e-3);
    EXPECT_EQ(header.step, 1000u);
    EXPECT_EQ(header.dimension, 3);
    EXPECT_TRUE(temporaries().empty());
  }

  TEST_F(IoTest, XdmfIndexesEverySnapshot)
  {
    ParticleStore<2>      p = make_store_2d();
    io::SnapshotWriter<2> writer(at("series"));
    const double          times[] = {0.0, 0.1, 0.30000000000000004};
    for (std::size_t k = 0; k < 3; ++k)
      {
        if (k == 2)
          p.add(Vector<2>(5.0, 5.0), 1e-3, 2500.0, 0, 77); // N changes between snapshots
        writer.write(p, times[k], 10 * k);
      }

    const std::string xdmf_path = at("series/particles.xdmf");
    ASSERT_TRUE(fs::exists(xdmf_path));
    EXPECT_EQ(writer.xdmf_path(), xdmf_path);
    const std::string xdmf = read_text(xdmf_path);

    EXPECT_NE(xdmf.find("<Xdmf"), std::string::npos);
    EXPECT_NE(xdmf.find("</Xdmf>"), std::string::npos);
    EXPECT_EQ(count(xdmf, "GridType=\"Collection\" CollectionType=\"Temporal\""), 1u);
    EXPECT_EQ(count(xdmf, "GridType=\"Uniform\""), 3u);
    EXPECT_EQ(count(xdmf, "<Time Value="), 3u);
    EXPECT_EQ(count(xdmf, "TopologyType=\"Polyvertex\""), 3u);
    EXPECT_EQ(count(xdmf, "<Time Value=\"0.10000000000000001\"/>"), 1u);
    EXPECT_EQ(count(xdmf, "<Time Value=\"0.30000000000000004\"/>"), 1u);
    EXPECT_EQ(count(xdmf, "NumberOfElements=\"3\""), 2u);
    EXPECT_EQ(count(xdmf, "NumberOfElements=\"4\""), 1u);
    for (const char *name : {"particles_000000.h5", "particles_000001.h5", "particles_000002.h5"})
      {
        ASSERT_TRUE(fs::exists(dir / "series" / name)) << name;
        // Referenced by bare file name (relative), once per dataset.
        EXPECT_EQ(count(xdmf, std::string(">") + name + ":/position<"), 1u) << name;
        for (const char *field : {"radius", "velocity", "spin", "force", "id", "material", "clump"})
          EXPECT_EQ(count(xdmf, std::string(name) + ":/" + field + "<"), 1u) << name << " " << field;
      }
    EXPECT_EQ(xdmf.find(dir.string()), std::string::npos) << "absolute path in the XDMF";
    EXPECT_EQ(count(xdmf, "Center=\"Node\""), 3u * 7u);
    EXPECT_EQ(count(xdmf, "AttributeType=\"Vector\""), 3u * 3u);
    EXPECT_EQ(count(xdmf, "<DataItem Dimensions=\"4 3\""), 4u); // position + 3 vectors
    EXPECT_TRUE(temporaries().empty());
  }

  TEST_F(IoTest, SnapshotOfEmptyStore)
  {
    const ParticleStore<3> empty;
    io::SnapshotWriter<3>  writer(at("empty"));
    writer.write(empty, 2.0, 3);
    writer.write(empty, 3.0, 4);

    ParticleStore<3> back = make_store_3d();
    io::read_snapshot(at("empty/particles_000001.h5"), back);
    EXPECT_EQ(back.size(), 0u);
    EXPECT_TRUE(back.position.empty());
    EXPECT_TRUE(back.id.empty());
    EXPECT_EQ(io::read_snapshot_header(at("empty/particles_000001.h5")).time, 3.0);

    const std::string xdmf = read_text(at("empty/particles.xdmf"));
    EXPECT_EQ(count(xdmf, "NumberOfElements=\"0\""), 2u);
    EXPECT_TRUE(temporaries().empty());
  }

  TEST_F(IoTest, ReadSnapshotErrorsNameTheFile)
  {
    io::SnapshotWriter<3> writer(at("dims"));
    writer.write(make_store_3d(), 0.0, 0);
    const std::string h5 = at("dims/particles_000000.h5");

    ParticleStore<2> wrong;
    try
      {
        io::read_snapshot(h5, wrong);
        FAIL() << "reading a 3D snapshot into a 2D store did not throw";
      }
    catch (const std::runtime_error &e)
      {
        EXPECT_NE(std::string(e.what()).find(h5), std::string::npos) << e.what();
      }

    const std::string missing = at("dims/nothing.h5");
    try
      {
        io::read_snapshot(missing, wrong);
        FAIL() << "reading a missing file did not throw";
      }
    catch (const std::runtime_error &e)
      {
        EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
      }
  }

  TEST_F(IoTest, SnapshotWriterRejectsBadBasename)
  {
    EXPECT_THROW(io::SnapshotWriter<2>(at("x"), "a/b"), std::invalid_argument);
    EXPECT_THROW(io::SnapshotWriter<2>(at("x"), ""), std::invalid_argument);
  }

  // ------------------------------------------------------------ history_writer

  TEST_F(IoTest, HistoryHeaderFormat)
  {
    const std::string path = at("history.csv");
    {
      io::HistoryWriter h(path, {{"time", "s"}, {"stress_yy", "Pa"}, {"count", ""}},
                          {"compression is positive", "two\nlines"});
      EXPECT_EQ(h.n_columns(), 3u);
      EXPECT_EQ(h.n_rows(), 0u);
    }
    const std::vector<std::string> lines = read_lines(path);
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[0], "# compression is positive");
    EXPECT_EQ(lines[1], "# two");
    EXPECT_EQ(lines[2], "# lines");
    EXPECT_EQ(lines[3], "time [s],stress_yy [Pa],count");
  }

  TEST_F(IoTest, HistoryValuesReadBackExactly)
  {
    const std::string                                path   = at("exact.csv");
    const std::vector<double>                        values = {0.1,
                                                               1e-300,
                                                               1.0 / 3.0,
                                                               -2.5e300,
                                                               std::numeric_limits<double>::max(),
                                                               std::numeric_limits<double>::denorm_min(),
                                                               -0.0,
                                                               123456789012345678.0};
    std::vector<std::pair<std::string, std::string>> columns;
    for (std::size_t c = 0; c < values.size(); ++c)
      columns.emplace_back("c" + std::to_string(c), "m");
    {
      io::HistoryWriter h(path, columns);
      h.add_row(values);
      h.add_row(std::vector<double>(values.rbegin(), values.rend()));
      EXPECT_EQ(h.n_rows(), 2u);
      h.flush();
    }
    const std::vector<std::string> lines = read_lines(path);
    ASSERT_EQ(lines.size(), 3u);
    for (std::size_t r = 0; r < 2; ++r)
      {
        const std::vector<std::string> cells = split(lines[1 + r], ',');
        ASSERT_EQ(cells.size(), values.size());
        for (std::size_t c = 0; c < values.size(); ++c)
          {
            const double expected = r == 0 ? values[c] : values[values.size() - 1 - c];
            char        *end      = nullptr;
            const double parsed   = std::strtod(cells[c].c_str(), &end);
            EXPECT_EQ(*end, '\0') << cells[c];
            EXPECT_EQ(parsed, expected) << cells[c];
            EXPECT_EQ(std::signbit(parsed), std::signbit(expected)) << cells[c];
          }
      }
  }

  TEST_F(IoTest, HistoryWrongRowSizeThrows)
  {
    io::HistoryWriter h(at("rows.csv"), {{"a", "m"}, {"b", "m"}});
    EXPECT_THROW(h.add_row({1.0}), std::invalid_argument);
    EXPECT_THROW(h.add_row({1.0, 2.0, 3.0}), std::invalid_argument);
    EXPECT_THROW(h.add_row({}), std::invalid_argument);
    EXPECT_EQ(h.n_rows(), 0u);
    h.add_row({1.0, 2.0});
    EXPECT_EQ(h.n_rows(), 1u);
    EXPECT_THROW(io::HistoryWriter(at("bad.csv"), {{"a,b", "m"}}), std::invalid_argument);
    EXPECT_THROW(io::HistoryWriter(at("none.csv"), {}), std::invalid_argument);
  }

  TEST_F(IoTest, HistoryFlushIntervalAndDestructor)
  {
    const std::string path = at("deep/flush.csv");
    {
      io::HistoryWriter h(path, {{"t", "s"}}, {}, 3600.0);
      ASSERT_TRUE(fs::exists(path)); // header written at construction
      h.add_row({1.0});
      h.add_row({2.0});
      EXPECT_EQ(read_lines(path).size(), 1u); // not yet: interval not reached
      h.set_flush_interval(0.0);
      h.add_row({3.0});
      EXPECT_EQ(read_lines(path).size(), 4u); // interval 0: flushed by add_row
      h.set_flush_interval(3600.0);
      h.add_row({4.0});
      EXPECT_EQ(read_lines(path).size(), 4u);
    } // destructor flushes
    const std::vector<std::string> lines = read_lines(path);
    ASSERT_EQ(lines.size(), 5u);
    EXPECT_EQ(lines[0], "t [s]");
    EXPECT_EQ(lines[4], "4");
    EXPECT_TRUE(temporaries().empty());
  }

  TEST_F(IoTest, TrajectoryFollowsIdsThroughReordering2D)
  {
    ParticleStore<2> p;
    p.add(Vector<2>(1.0, 2.0), 1e-3, 2500.0, 0, 3);
    p.add(Vector<2>(3.0, 4.0), 1e-3, 2500.0, 0, 5);
    p.add(Vector<2>(5.0, 6.0), 1e-3, 2500.0, 0, 7);
    p.velocity[2] = Vector<2>(0.5, -0.5);
    p.spin[2]     = Rotation<2>(9.0);

    const std::string path = at("trajectory2d.csv");
    {
      io::TrajectoryWriter<2> t(path, {7, 99, 3, 7});
      EXPECT_EQ(t.ids(), (std::vector<std::uint64_t>{7, 99, 3}));
      t.write(p, 0.0);
      p.permute({2, 0, 1}); // id 7 now first, id 3 second
      p.position[0] = Vector<2>(-5.0, 0.1);
      t.write(p, 0.25);
      t.write(p, 0.25); // the same time again: no rows
      EXPECT_EQ(t.n_rows(), 4u);
    }
    const std::vector<std::string> lines = read_lines(path);
    ASSERT_EQ(lines.size(), 5u);
    EXPECT_EQ(lines[0], "time [s],id,x [m],y [m],vx [m/s],vy [m/s],w [rad/s],radius [m]");
    EXPECT_EQ(lines[1], "0,7,5,6,0.5,-0.5,9,0.001");
    EXPECT_EQ(lines[2], "0,3,1,2,0,0,0,0.001");
    EXPECT_EQ(lines[3], "0.25,7,-5,0.10000000000000001,0.5,-0.5,9,0.001");
    EXPECT_EQ(lines[4], "0.25,3,1,2,0,0,0,0.001");
  }

  TEST_F(IoTest, TrajectoryColumns3D)
  {
    ParticleStore<3>  p    = make_store_3d();
    const std::string path = at("trajectory3d.csv");
    {
      io::TrajectoryWriter<3> t(path, {6}, {"followed: one grain"});
      t.write(p, 1.5);
    }
    const std::vector<std::string> lines = read_lines(path);
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0], "# followed: one grain");
    EXPECT_EQ(lines[1], "time [s],id,x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],"
                        "wx [rad/s],wy [rad/s],wz [rad/s],radius [m]");
    const std::vector<std::string> cells = split(lines[2], ',');
    ASSERT_EQ(cells.size(), 12u);
    EXPECT_EQ(std::strtod(cells[0].c_str(), nullptr), 1.5);
    EXPECT_EQ(std::strtod(cells[1].c_str(), nullptr), 6.0);
    EXPECT_EQ(std::strtod(cells[3].c_str(), nullptr), p.position[1][1]);
    EXPECT_EQ(std::strtod(cells[4].c_str(), nullptr), p.position[1][2]);
    EXPECT_EQ(std::strtod(cells[10].c_str(), nullptr), p.spin[1][2]);
    EXPECT_EQ(std::strtod(cells[11].c_str(), nullptr), p.radius[1]);
  }
  TEST_F(IoTest, ParticleVtuHoldsEveryParticleAndItsDisplacement)
  {
    ParticleStore<2> p;
    p.add(Vector<2>(0.5, 1.0), 0.1, 2650, 0, 7);
    p.add(Vector<2>(0.25, -2.0), 0.2, 2650, 1, 9);
    p.velocity[1] = Vector<2>(3.0, -4.0);
    const std::vector<Vector<2>> reference{Vector<2>(0.5, 1.0), Vector<2>(0.0, -2.5)};
    const std::string            path = at("particles_0000.vtu");
    io::write_particle_vtu(path, p, reference);
    const std::string text = read_text(path);
    EXPECT_NE(text.find("NumberOfPoints=\"2\" NumberOfCells=\"2\""), std::string::npos) << text;
    EXPECT_NE(text.find("Name=\"displacement\""), std::string::npos);
    EXPECT_NE(text.find("          0.25 0.5 0\n"), std::string::npos) << text; // the second's displacement
    EXPECT_NE(text.find("          3 -4 0\n"), std::string::npos) << text;     // its velocity
    EXPECT_NE(text.find("          0.25 -2 0\n"), std::string::npos) << text;  // its position
    EXPECT_NE(text.find("          9\n"), std::string::npos) << text;          // its id
    // Vertex cells: connectivity 0, 1; offsets 1, 2; types VTK_VERTEX (1).
    const auto array = [&](const std::string &name) {
      const std::size_t begin = text.find('>', text.find("Name=\"" + name + "\"")) + 1;
      return text.substr(begin, text.find("</DataArray>", begin) - begin);
    };
    EXPECT_EQ(array("connectivity"), "\n          0\n          1\n        ");
    EXPECT_EQ(array("offsets"), "\n          1\n          2\n        ");
    EXPECT_EQ(array("types"), "\n          1\n          1\n        ");
    EXPECT_NE(text.find("<DataArray type=\"UInt8\" Name=\"types\""), std::string::npos);
    EXPECT_TRUE(temporaries().empty());
    EXPECT_THROW(io::write_particle_vtu(path, p, std::vector<Vector<2>>(3)), std::invalid_argument);
  }
} // namespace
