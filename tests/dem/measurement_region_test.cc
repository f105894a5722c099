// Measurement circles and spheres against closed forms.
#include <dem/measure/force_chains.h>
#include <dem/measure/measurement_region.h>

#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

using namespace dem;
using namespace dem::testing;

namespace
{
  /// A square lattice of n x n discs of radius r at spacing 2r - delta, inside a
  /// box of four walls each overlapping the outer discs by delta: every contact
  /// (disc-disc and disc-wall) carries f = k delta with k the series stiffness.
  struct Lattice
  {
    Simulation<2> sim;
    double        r, delta, spacing, k, side;
  };

  Lattice square_lattice(const int n, const double r, const double delta)
  {
    SimulationSettings<2> s;
    s.gravity   = Vector<2>::Zero();
    s.time_step = 1e-9;
    Lattice l{Simulation<2>(s), r, delta, 2 * r - delta, 5e5, 0};
    l.sim.materials.push_back(linear_material(1e6, 1e6, 0.5));
    std::uint64_t id = 1;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        l.sim.particles.add(Vector<2>(a * l.spacing, b * l.spacing), r, 2630, 0, id++);
    const double lo = -(r - delta), hi = (n - 1) * l.spacing + (r - delta);
    l.side        = hi - lo;
    using Segment = WallShape<2>::Segment;
    const Vector<2> c(0.5 * (lo + hi), 0.5 * (lo + hi));
    l.sim.walls.emplace_back("left", Segment{Vector<2>(lo, lo - r), Vector<2>(lo, hi + r)}, c, 0);
    l.sim.walls.emplace_back("right", Segment{Vector<2>(hi, lo - r), Vector<2>(hi, hi + r)}, c, 0);
    l.sim.walls.emplace_back("bottom", Segment{Vector<2>(lo - r, lo), Vector<2>(hi + r, lo)}, c, 0);
    l.sim.walls.emplace_back("top", Segment{Vector<2>(lo - r, hi), Vector<2>(hi + r, hi)}, c, 0);
    l.sim.initialize();
    l.sim.step(); // forces at rest
    return l;
  }
} // namespace

// A particle wholly inside the region: porosity 1 - V_p / V_region exactly; a
// particle cut by the boundary: the cut volume agrees with a fine grid count.
TEST(MeasurementRegion, PorosityOfCutParticlesIsExact)
{
  {
    const MeasurementRegion<2> region("c", Vector<2>::Zero(), 1.0);
    EXPECT_NEAR(region.volume_inside(Vector<2>(0.2, 0.1), 0.3), pi * 0.09, 1e-14);
    // Grid count of the part of a disc (centre (0.9, 0), radius 0.3) inside the unit circle.
    const int    n     = 4000;
    double       count = 0;
    const double h     = 0.6 / n;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        {
          const double x = 0.6 + (a + 0.5) * h, y = -0.3 + (b + 0.5) * h;
          if ((x - 0.9) * (x - 0.9) + y * y <= 0.09 && x * x + y * y <= 1)
            count += h * h;
        }
    EXPECT_NEAR(region.volume_inside(Vector<2>(0.9, 0), 0.3), count, 1e-5);
  }
  {
    const MeasurementRegion<3> region("s", Vector<3>::Zero(), 1.0);
    EXPECT_NEAR(region.volume_inside(Vector<3>(0.1, 0.2, 0.1), 0.3), 4.0 / 3.0 * pi * 0.027, 1e-14);
    // A sphere of radius 0.5 centred on the boundary of a unit sphere: two caps,
    // V = pi h1^2 (3 R - h1)/3 + pi h2^2 (3 r - h2)/3 with the plane of the circle
    // of intersection at x = (d^2 - r^2 + R^2)/(2 d).
    const double d = 1.0, rr = 0.5, big = 1.0;
    const double xi = (d * d - rr * rr + big * big) / (2 * d);
    const double h1 = big - xi, h2 = rr - (d - xi);
    const double v = pi * h1 * h1 * (3 * big - h1) / 3 + pi * h2 * h2 * (3 * rr - h2) / 3;
    EXPECT_NEAR(region.volume_inside(Vector<3>(d, 0, 0), rr), v, 1e-14);
  }
}

// In a square lattice every contact carries f = k delta; the stress is f per
// cell width s = 2r - delta in both directions, which is also the wall load
// per wall length; the fabric of a square lattice is I/2 and Cn = 4.
TEST(MeasurementRegion, StressFabricAndCoordinationOfSquareLattice)
{
  const double               r = 1e-3, delta = 1e-6;
  auto                       l      = square_lattice(21, r, delta);
  const double               f      = l.k * delta;
  const double               centre = 10 * l.spacing;
  const MeasurementRegion<2> region("c", Vector<2>(centre, centre), 6 * l.spacing);
  const auto                 m     = region.measure(l.sim);
  const double               sigma = f / l.spacing;
  EXPECT_NEAR(m.stress(0, 0), sigma, 0.02 * sigma);
  EXPECT_NEAR(m.stress(1, 1), sigma, 0.02 * sigma);
  EXPECT_NEAR(m.stress(0, 1), 0.0, 1e-9 * sigma);
  EXPECT_NEAR(m.fabric(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(m.fabric(1, 1), 0.5, 1e-12);
  EXPECT_NEAR(m.coordination_number, 4.0, 1e-12);
  // The walls: 21 contacts of f over the side length.
  const double wall_stress = -l.sim.walls[2].force[1] / l.side;
  EXPECT_NEAR(wall_stress, sigma, 0.01 * sigma);
  // Porosity of the square lattice: 1 - pi r^2 / s^2, to the cut of the region.
  EXPECT_NEAR(m.porosity, 1 - pi * r * r / (l.spacing * l.spacing), 0.01);
}

// Particles moving with an affine velocity field v = L x: the fit returns
// -sym(L) (compression positive).
TEST(MeasurementRegion, StrainRateOfAffineMotion)
{
  SimulationSettings<3> s;
  s.time_step = 1e-9;
  s.gravity   = Vector<3>::Zero();
  Simulation<3> sim(s);
  sim.materials.push_back(linear_material(1e6, 1e6, 0.5));
  Eigen::Matrix3d l;
  l << 0.1, 0.02, 0.0, -0.03, -0.2, 0.01, 0.0, 0.05, 0.04;
  std::uint64_t id = 1;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      for (int c = 0; c < 6; ++c)
        {
          const Vector<3> x(a * 3e-3, b * 3e-3, c * 3e-3);
          const auto      i         = sim.particles.add(x, 1e-3, 2630, 0, id++);
          sim.particles.velocity[i] = l * x + Vector<3>(0.5, 0, 0);
        }
  sim.initialize();
  const MeasurementRegion<3> region("s", Vector<3>::Constant(7.5e-3), 0.02);
  const auto                 m        = region.measure(sim);
  const Eigen::Matrix3d      expected = -0.5 * (l + l.transpose());
  EXPECT_LT((m.strain_rate - expected).norm(), 1e-12);
  EXPECT_EQ(m.n_particles, 216u);
}

// The region's velocity is the momentum of the particles with their centre in
// it over their mass: particles of two sizes (masses 1 : 8), half of them at
// (1, -2, 3) m/s and the large half at (-1, 0, 1): (-7/9, -2/9, 11/9) m/s; those outside
// (at 10 m/s) do not count.
TEST(MeasurementRegion, VelocityIsTheMassWeightedMeanOfTheParticlesInside)
{
  SimulationSettings<3> s;
  s.time_step = 1e-9;
  s.gravity   = Vector<3>::Zero();
  Simulation<3> sim(s);
  sim.materials.push_back(linear_material(1e6, 1e6, 0.5));
  std::uint64_t id = 1;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      {
        const bool      large = (a + b) % 2 == 1;
        const Vector<3> x(a * 5e-3, b * 5e-3, 0);
        const auto      i         = sim.particles.add(x, large ? 2e-3 : 1e-3, 2630, 0, id++);
        sim.particles.velocity[i] = large ? Vector<3>(-1, 0, 1) : Vector<3>(1, -2, 3);
      }
  const auto far              = sim.particles.add(Vector<3>(0.5, 0, 0), 1e-3, 2630, 0, id++);
  sim.particles.velocity[far] = Vector<3>::Constant(10);
  sim.initialize();
  const MeasurementRegion<3> region("s", Vector<3>(7.5e-3, 7.5e-3, 0), 0.02);
  const auto                 m = region.measure(sim);
  EXPECT_EQ(m.n_particles, 16u);
  EXPECT_LT((m.velocity - Vector<3>(-7.0 / 9, -2.0 / 9, 11.0 / 9)).norm(), 1e-14);
}

// Force chains of the square lattice: every contact (disc-disc and disc-wall)
// carries the normal force k delta; written and read back from the HDF5 file,
// with one line cell per contact in the XDMF index.
TEST(ForceChains, SquareLatticeChainsAreWrittenForParaView)
{
  const double r = 1e-3, delta = 1e-6;
  auto         l      = square_lattice(21, r, delta);
  const auto   chains = force_chains(l.sim);
  // 2 x 21 x 20 disc-disc contacts and 4 x 21 disc-wall contacts.
  ASSERT_EQ(chains.size(), 2u * 21 * 20 + 4u * 21);
  for (const double f : chains.normal_force)
    EXPECT_NEAR(f, l.k * delta, 1e-9 * l.k * delta);

  const auto dir = std::filesystem::temp_directory_path() / "demfem_force_chains";
  std::filesystem::remove_all(dir);
  io::ContactSnapshotWriter<2> writer(dir.string());
  writer.write(chains, 0.5, 7);
  writer.write(chains, 0.5, 7); // the same time again replaces the snapshot
  EXPECT_EQ(writer.n_snapshots(), 1u);
  EXPECT_FALSE(std::filesystem::exists(dir / "contacts_000001.h5"));
  const auto  file = (dir / "contacts_000000.h5").string();
  const hid_t h    = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(h, 0);
  const hid_t         set = H5Dopen2(h, "normal force", H5P_DEFAULT);
  std::vector<double> back(chains.size());
  ASSERT_GE(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data()), 0);
  H5Dclose(set);
  H5Fclose(h);
  EXPECT_EQ(back, chains.normal_force);
  std::ifstream      in(dir / "contacts.xdmf");
  std::ostringstream xdmf;
  xdmf << in.rdbuf();
  EXPECT_NE(xdmf.str().find("TopologyType=\"Polyline\" NumberOfElements=\"924\" NodesPerElement=\"2\""),
            std::string::npos)
      << xdmf.str();
}
